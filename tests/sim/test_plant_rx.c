/* Tests of sim/plant_rx: the plant's checks of what it takes from LCM, each
 * reason on its own, and its record line. */
#define _GNU_SOURCE
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lindy_types.h"
#include "plant_rx.h"

static lindy_sim_ack_t ack(int64_t seq)
{
    lindy_sim_ack_t a;
    memset(&a, 0, sizeof a);
    a.seq = seq;
    a.timestamp_us = seq * LINDY_PERIOD_US;
    a.tau_valid = 1;
    for (int i = 0; i < 4; i++) a.tau_cmd[i] = 1.5 * i;
    return a;
}

static void test_ack(void **state)
{
    (void)state;
    lindy_sim_ack_t a = ack(7);
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 4), LINDY_LCM_REJ_NONE);
    assert_int_equal(lindy_plant_rx_check_ack(&a, 8, 0, 4), LINDY_LCM_REJ_SEQ);
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 1, 4), LINDY_LCM_REJ_DUPLICATE);
    a.timestamp_us += 1;
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 4), LINDY_LCM_REJ_TIMESTAMP);
    a = ack(7);
    a.tau_valid = 2;
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 4), LINDY_LCM_REJ_RANGE);
    a = ack(7);
    a.tau_cmd[2] = NAN;
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 4), LINDY_LCM_REJ_NONFINITE);
    a = ack(7);
    a.tau_cmd[1] = 2 * PLANT_RX_TAU_MAX_NM;
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 4), LINDY_LCM_REJ_RANGE);
    a = ack(7); /* a torque for a motor the Delta does not have */
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 3), LINDY_LCM_REJ_RANGE);
    a.tau_cmd[3] = 0;
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 3), LINDY_LCM_REJ_NONE);
    a.tau_valid = 0; /* no torque: the fields are zeros */
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 3), LINDY_LCM_REJ_RANGE);
    memset(a.tau_cmd, 0, sizeof a.tau_cmd);
    assert_int_equal(lindy_plant_rx_check_ack(&a, 7, 0, 3), LINDY_LCM_REJ_NONE);
}

static void test_roi_request(void **state)
{
    (void)state;
    lindy_roi_request_t q;
    memset(&q, 0, sizeof q);
    q.seq = 1;
    q.timestamp_us = 4000;
    q.w = q.h = 48;
    q.exposure_us = 500;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 0, -1, 6000), LINDY_LCM_REJ_NONE);
    q.seq = (int64_t)1 << 62; /* the forged seq */
    assert_int_equal(lindy_plant_rx_check_roi(&q, 0, -1, 6000), LINDY_LCM_REJ_SEQ);
    q.seq = PLANT_RX_ROI_SEQ_WINDOW + 11;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_SEQ);
    q.seq = PLANT_RX_ROI_SEQ_WINDOW + 10;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_NONE);
    q.seq = 0;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 0, -1, 6000), LINDY_LCM_REJ_SEQ);
    q.seq = 10;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_DUPLICATE);
    q.seq = 11;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, 6000, 6000), LINDY_LCM_REJ_TIMESTAMP); /* older than the last */
    q.timestamp_us = 4000 + 3 * LINDY_PERIOD_US; /* ahead of the plant */
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 4000), LINDY_LCM_REJ_TIMESTAMP);
    q.timestamp_us = 4001; /* not a cycle's time */
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_TIMESTAMP);
    q.timestamp_us = -2000;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_TIMESTAMP);
    /* the window is the camera's to judge: it answers a bad one with an error frame */
    q.timestamp_us = 4000;
    q.w = 0;
    assert_int_equal(lindy_plant_rx_check_roi(&q, 10, -1, 6000), LINDY_LCM_REJ_NONE);
}

static void test_record(void **state)
{
    (void)state;
    lindy_lcm_rx_stats_t roi;
    memset(&roi, 0, sizeof roi);
    roi.rejected[LINDY_LCM_REJ_SEQ] = 3;
    char buf[512];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    assert_non_null(f);
    lindy_plant_rx_record(f, 854, NULL, &roi);
    fclose(f);
    assert_string_equal(buf, PLANT_RX_RECORD_PREFIX "{\"periods\": 854, \"rejected\": {\"LINDY_ROI_REQUEST\": {\"seq\": 3}}}\n");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ack),
        cmocka_unit_test(test_roi_request),
        cmocka_unit_test(test_record),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
