/* Tests of core/ctrl/safety: transitions, watchdogs, limits and the bounded
 * reaction of the controller's safety state machine. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "ctrl/safety.h"
#include "../harness/alloc_count.h"

#define CYCLE_US 2000

static lindy_sm_t g_sm;

static void ok_input(lindy_sm_input_t *in, int64_t t_us)
{
    memset(in, 0, sizeof *in);
    in->t_us = t_us;
    in->drives_enabled = 1;
    in->camera_ok = 1;
    in->have_pose = 1;
    in->pose[2] = (lindy_real_t)-0.89;
    in->sync_gap_us = in->setpoint_age_us = CYCLE_US;
}

/* BOOT -> INIT -> READY -> RUN with healthy inputs; returns the time reached. */
static int64_t to_run(const lindy_sm_opts_t *o)
{
    assert_int_equal(lindy_sm_init(&g_sm, o), LINDY_OK);
    assert_int_equal(g_sm.state, LINDY_SM_BOOT);
    lindy_sm_input_t in;
    ok_input(&in, 0);
    assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_NONE);
    assert_int_equal(lindy_sm_start(&g_sm, 0), LINDY_ERR_ARG); /* not READY yet */
    assert_int_equal(lindy_sm_booted(&g_sm, 0), LINDY_OK);
    in.drives_enabled = 0;
    assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_NONE);
    assert_int_equal(g_sm.state, LINDY_SM_INIT);
    in.drives_enabled = 1;
    assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_HOLD);
    assert_int_equal(g_sm.state, LINDY_SM_READY);
    assert_int_equal(lindy_sm_start(&g_sm, CYCLE_US), LINDY_OK);
    ok_input(&in, CYCLE_US);
    assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_TRACK);
    return CYCLE_US;
}

/* Runs cycles from t with the input built by `mod` until SAFE/FAULT or n cycles;
 * returns the number of cycles run. */
typedef void (*mod_fn)(lindy_sm_input_t *in, int k);

static int run_until_off(int64_t t, mod_fn mod, int n, int drives_off_after_request)
{
    int k;
    for (k = 0; k < n && g_sm.state != LINDY_SM_SAFE && g_sm.state != LINDY_SM_FAULT; k++) {
        lindy_sm_input_t in;
        ok_input(&in, t + (int64_t)(k + 1) * CYCLE_US);
        if (mod) mod(&in, k);
        in.drives_off = drives_off_after_request && g_sm.off_requested_us >= 0;
        lindy_sm_action_t a;
        LINDY_ASSERT_NO_ALLOC(a = lindy_sm_step(&g_sm, &in));
        if (g_sm.state == LINDY_SM_STOPPING)
            assert_true(a == LINDY_ACT_BRAKE || a == LINDY_ACT_TORQUE_OFF);
    }
    return k;
}

static void nan_from_3(lindy_sm_input_t *in, int k) { in->nonfinite = k >= 3; }
static void no_frames(lindy_sm_input_t *in, int k) { (void)k; in->camera_ok = 0; }
static void late(lindy_sm_input_t *in, int k) { if (k >= 2) in->sync_gap_us = in->setpoint_age_us = 4000; }
static void stall_at_5(lindy_sm_input_t *in, int k) { if (k == 5) in->sync_gap_us = in->setpoint_age_us = 8000; }
static void spike_every_25(lindy_sm_input_t *in, int k) { if (k % 25 == 0) in->sync_gap_us = in->setpoint_age_us = 7900; }
static void late_every_other(lindy_sm_input_t *in, int k) { if (k % 2) in->sync_gap_us = in->setpoint_age_us = 5000; }
static void big_torque_2(lindy_sm_input_t *in, int k) { if (k == 5) in->tau_meas_nm[1] = (lindy_real_t)200; }
static void drive_fault_3(lindy_sm_input_t *in, int k) { if (k == 4) { in->drive_fault = 1; in->drive_node = 3; } }
static void far_away(lindy_sm_input_t *in, int k) { if (k >= 1) in->pose[0] = (lindy_real_t)0.3; }
static void tracking(lindy_sm_input_t *in, int k) { if (k >= 2) in->track_err_m = (lindy_real_t)0.05; }
static void frames_back(lindy_sm_input_t *in, int k) { in->camera_ok = (k % 20) >= 10; }

static void test_normal_run_and_finish(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    int64_t t = to_run(&o);
    assert_int_equal(run_until_off(t, NULL, 500, 1), 500);
    assert_int_equal(g_sm.state, LINDY_SM_RUN);
    assert_int_equal(lindy_sm_finish(&g_sm, t), LINDY_OK);
    assert_int_equal(g_sm.state, LINDY_SM_READY);
    assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_NONE);
    assert_int_equal(lindy_sm_reset(&g_sm), LINDY_ERR_ARG); /* only from SAFE or FAULT */
}

/* Every cause that brakes first: the stop lasts stop_s, then torque off, and
 * SAFE is reached within 10 ms of detection. */
static void test_controlled_stops_are_bounded(void **state)
{
    (void)state;
    const struct { mod_fn mod; lindy_sm_cause_t cause; } cases[] = {
        { nan_from_3, LINDY_CAUSE_NONFINITE }, { late, LINDY_CAUSE_LATENESS }, { late_every_other, LINDY_CAUSE_LATENESS },
        { big_torque_2, LINDY_CAUSE_TORQUE }, { far_away, LINDY_CAUSE_WORKSPACE },
        { tracking, LINDY_CAUSE_TRACKING }, { no_frames, LINDY_CAUSE_CAMERA },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        lindy_sm_opts_t o;
        lindy_sm_defaults(&o);
        int64_t t = to_run(&o);
        run_until_off(t, cases[i].mod, 1000, 1);
        assert_int_equal(g_sm.state, LINDY_SM_SAFE);
        assert_int_equal(g_sm.fault.cause, cases[i].cause);
        assert_true(g_sm.fault.reaction_us >= (int64_t)(o.stop_s * 1e6));
        assert_true(g_sm.fault.reaction_us <= 10000);
        if (cases[i].cause == LINDY_CAUSE_TORQUE) assert_int_equal(g_sm.fault.detail, 2);
    }
}

/* A drive fault, and a set-point held as long as the drives' RPDO timer (they have stopped
 * by it): torque off at once, without braking. */
static void test_drive_fault_and_stall_cut_torque_at_once(void **state)
{
    (void)state;
    const struct { mod_fn mod; lindy_sm_cause_t cause; int detail; } cases[] = {
        { stall_at_5, LINDY_CAUSE_DEADLINE, 8 }, { drive_fault_3, LINDY_CAUSE_DRIVE, 3 },
    };
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        int64_t t = to_run(&o);
        run_until_off(t, cases[i].mod, 50, 1);
        assert_int_equal(g_sm.state, LINDY_SM_SAFE);
        assert_int_equal(g_sm.fault.cause, cases[i].cause);
        assert_int_equal(g_sm.fault.detail, cases[i].detail);
        assert_true(g_sm.fault.reaction_us <= CYCLE_US);
    }
    /* Latched: SAFE stays SAFE and says torque off, until reset. */
    lindy_sm_input_t in;
    ok_input(&in, 1000000);
    assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_TORQUE_OFF);
    assert_int_equal(lindy_sm_start(&g_sm, 0), LINDY_ERR_ARG);
    assert_int_equal(lindy_sm_reset(&g_sm), LINDY_OK);
    assert_int_equal(g_sm.state, LINDY_SM_BOOT);
    assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_NONE);
}

/* Isolated misses are ridden through; the camera degrades to encoder-only and
 * recovers when frames come back. */
static void test_isolated_misses_do_not_stop(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    int64_t t = to_run(&o);
    /* a host spike of almost the drives' RPDO timer every 50 ms, for 10 s: counted, not a stop */
    assert_int_equal(run_until_off(t, spike_every_25, 5000, 1), 5000);
    assert_int_equal(g_sm.state, LINDY_SM_RUN);
    assert_int_equal(g_sm.late_cycles, 200);
    assert_true(g_sm.sync_gap_max_us == 7900 && g_sm.setpoint_age_max_us == 7900);
    t += 5000 * CYCLE_US;
    /* 10 misses, 10 frames, repeated: degraded, never for longer than 0.2 s */
    int was_degraded = 0;
    for (int k = 0; k < 200; k++) {
        lindy_sm_input_t in;
        ok_input(&in, t + (int64_t)(k + 1) * CYCLE_US);
        frames_back(&in, k);
        assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_TRACK);
        was_degraded |= g_sm.degraded;
    }
    assert_true(was_degraded);
    assert_int_equal(g_sm.state, LINDY_SM_RUN);
    assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_NONE);
}

/* Cycles 1 ms later than the allowance fill the budget of 25 ms in 25 cycles: ridden through,
 * one more stops; none stops in INIT. */
static void test_lateness_burst_and_idle(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    for (int extra = 0; extra <= 1; extra++) {
        int64_t t = to_run(&o);
        for (int k = 0; k < 200 && g_sm.state == LINDY_SM_RUN; k++) {
            lindy_sm_input_t in;
            ok_input(&in, t + (int64_t)(k + 1) * CYCLE_US);
            if (k < 25 + extra) in.sync_gap_us = 4000;
            lindy_sm_step(&g_sm, &in);
        }
        if (extra) run_until_off(t + 200 * CYCLE_US, NULL, 50, 1);
        assert_int_equal(g_sm.state, extra ? LINDY_SM_SAFE : LINDY_SM_RUN);
        if (extra) assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_LATENESS);
    }
    /* INIT, drives not enabled: a second of late cycles and a stall are counted only */
    assert_int_equal(lindy_sm_init(&g_sm, &o), LINDY_OK);
    assert_int_equal(lindy_sm_booted(&g_sm, 0), LINDY_OK);
    for (int k = 0; k < 500; k++) {
        lindy_sm_input_t in;
        ok_input(&in, (int64_t)(k + 1) * CYCLE_US);
        in.drives_enabled = 0;
        in.sync_gap_us = in.setpoint_age_us = k == 100 ? 50000 : 3000;
        assert_int_equal(lindy_sm_step(&g_sm, &in), LINDY_ACT_NONE);
    }
    assert_int_equal(g_sm.state, LINDY_SM_INIT);
    assert_int_equal(g_sm.late_cycles, 500);
    assert_true(g_sm.setpoint_age_max_us == 50000);
}

/* Drives that never confirm torque off end in FAULT, with the first cause kept. */
static void test_unconfirmed_stop_is_fault(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    int64_t t = to_run(&o);
    run_until_off(t, nan_from_3, 100, 0);
    assert_int_equal(g_sm.state, LINDY_SM_FAULT);
    assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_NONFINITE);
    assert_true(g_sm.causes[LINDY_CAUSE_STOP_TIMEOUT] >= 1);
    assert_true(g_sm.fault.reaction_us < 0);
}

static void test_boot_fault_and_bad_options(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    assert_int_equal(lindy_sm_init(&g_sm, &o), LINDY_OK);
    lindy_sm_raise(&g_sm, LINDY_CAUSE_BOOT, 4, 5000);
    assert_int_equal(g_sm.state, LINDY_SM_SAFE);
    assert_int_equal(g_sm.fault.detail, 4);
    assert_int_equal(g_sm.fault.reaction_us, 0);
    o.stop_s = (lindy_real_t)0.5;
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    lindy_sm_defaults(&o);
    o.torque_limit_nm[2] = (lindy_real_t)NAN;
    assert_int_equal(lindy_sm_init(&g_sm, &o), LINDY_ERR_ARG);
    lindy_sm_defaults(&o);
    o.work_min[1] = o.work_max[1];
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    lindy_sm_defaults(&o);
    o.setpoint_age_max_s = o.late_gap_s;
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    lindy_sm_defaults(&o);
    o.lateness_allow_s = (lindy_real_t)0.003;
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    assert_int_equal(lindy_sm_init(NULL, &o), LINDY_ERR_ARG);
    assert_string_equal(lindy_sm_state_name(LINDY_SM_STOPPING), "STOPPING");
    assert_string_equal(lindy_sm_cause_name(LINDY_CAUSE_CAMERA), "camera");
}

#if LINDY_NQ_MAX > 4
static void big_torque_6(lindy_sm_input_t *in, int k) { if (k == 5) in->tau_meas_nm[5] = (lindy_real_t)2600; }

/* Past the four-axis robots' four motors: a limit of 0 is no motor (its torque never checked), a
 * positive one is checked as the first four are (a six-legged robot's legs, cycle_se3.c), a
 * negative or non-finite one refused. */
static void test_motors_past_four(void **state)
{
    (void)state;
    lindy_sm_opts_t o;
    lindy_sm_defaults(&o);
    assert_true(o.torque_limit_nm[5] == 0);
    int64_t t = to_run(&o);
    run_until_off(t, big_torque_6, 20, 1);
    assert_int_equal(g_sm.state, LINDY_SM_RUN); /* no motor 6: its reading is not a fault */
    for (int i = 0; i < LINDY_NQ_MAX; i++) o.torque_limit_nm[i] = (lindy_real_t)2400;
    t = to_run(&o);
    run_until_off(t, big_torque_6, 40, 1);
    assert_int_equal(g_sm.fault.cause, LINDY_CAUSE_TORQUE);
    assert_int_equal(g_sm.fault.detail, 6);
    assert_int_equal(g_sm.state, LINDY_SM_SAFE);
    o.torque_limit_nm[4] = (lindy_real_t)-1;
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    o.torque_limit_nm[4] = (lindy_real_t)INFINITY;
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
    lindy_sm_defaults(&o);
    o.torque_limit_nm[3] = 0; /* one of the four: a limit is needed */
    assert_int_equal(lindy_sm_check_opts(&o), LINDY_ERR_ARG);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
#if LINDY_NQ_MAX > 4
        cmocka_unit_test(test_motors_past_four),
#endif
        cmocka_unit_test(test_normal_run_and_finish),
        cmocka_unit_test(test_controlled_stops_are_bounded),
        cmocka_unit_test(test_drive_fault_and_stall_cut_torque_at_once),
        cmocka_unit_test(test_isolated_misses_do_not_stop),
        cmocka_unit_test(test_lateness_burst_and_idle),
        cmocka_unit_test(test_unconfirmed_stop_is_fault),
        cmocka_unit_test(test_boot_fault_and_bad_options),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
