/* Tests of the CAN bus timing model (sim/drive/bus_timing.c): frame lengths
 * with bit stuffing against an explicit stuffer, the CRC-15 against a long
 * division, arbitration and back-to-back timing, and the bus load of the
 * default layout, in the worst case and with four emulated drives and a
 * master on the model. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "canopen/co_defs.h"
#include "drive/bus_timing.h"
#include "drive/drive402.h"
#include "robot/robot_params.h"
#include "../harness/test_util.h"


/* The drives on the modelled bus carry the quattro's actuator. */
static const lindy_actuator_params_t *act(void) { return &lindy_params_quattro.leg[0].act; }

//---------------------------------------------------------------- bus timing

/* The frame's bits from SOF to the end of the data field, one bit a byte, into
 * b (room for 19 + 64); returns their count. */
static int sof_to_data_bits(const lindy_co_frame_t *f, uint8_t *b)
{
    int n = 0;
    b[n++] = 0;
    for (int i = 10; i >= 0; i--) b[n++] = (f->cob_id >> i) & 1;
    b[n++] = 0; /* RTR */
    b[n++] = 0; /* IDE */
    b[n++] = 0; /* r0 */
    for (int i = 3; i >= 0; i--) b[n++] = (f->dlc >> i) & 1;
    for (int k = 0; k < f->dlc; k++)
        for (int i = 7; i >= 0; i--) b[n++] = (f->data[k] >> i) & 1;
    return n;
}

/* x^15 + x^14 + x^10 + x^8 + x^7 + x^4 + x^3 + 1 divides SOF..data
 * followed by 15 zero bits; the remainder is the CRC. */
static uint16_t crc15_long_division(const lindy_co_frame_t *f)
{
    uint8_t b[19 + 64 + 15];
    int n = sof_to_data_bits(f, b);
    for (int i = 0; i < 15; i++) b[n++] = 0;
    static const uint8_t poly[16] = { 1, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1 };
    for (int i = 0; i + 15 < n; i++)
        if (b[i])
            for (int k = 0; k < 16; k++) b[i + k] ^= poly[k];
    uint16_t crc = 0;
    for (int i = n - 15; i < n; i++) crc = (uint16_t)((crc << 1) | b[i]);
    return crc;
}

/* Stuffs the frame's SOF..CRC explicitly, checks the result has no run of
 * six equal bits, and returns the length from SOF to the end of EOF. */
static int stuffed_bits_ref(const lindy_co_frame_t *f)
{
    uint8_t raw[19 + 64 + 15], out[2 * (19 + 64 + 15)];
    int n = sof_to_data_bits(f, raw), m = 0;
    uint16_t crc = crc15_long_division(f);
    for (int i = 14; i >= 0; i--) raw[n++] = (crc >> i) & 1;
    int run = 0;
    uint8_t last = 2;
    for (int i = 0; i < n; i++) {
        out[m++] = raw[i];
        if (raw[i] == last) run++;
        else {
            last = raw[i];
            run = 1;
        }
        if (run == 5) { /* the stuff bit, which starts the next run */
            last = (uint8_t)!last;
            out[m++] = last;
            run = 1;
        }
    }
    for (int i = 5; i < m; i++)
        if (out[i] == out[i - 1] && out[i] == out[i - 2] && out[i] == out[i - 3] && out[i] == out[i - 4] &&
            out[i] == out[i - 5])
            fail_msg("six equal bits after stuffing at %d", i);
    return m + 10;
}

static void test_frame_bits(void **state)
{
    (void)state;
    /* worst case: 8 n + 44 + floor((33 + 8 n) / 4), without the intermission */
    assert_int_equal(lindy_bus_frame_bits_worst(0), 52);
    assert_int_equal(lindy_bus_frame_bits_worst(4), 92);
    assert_int_equal(lindy_bus_frame_bits_worst(6), 112);
    assert_int_equal(lindy_bus_frame_bits_worst(8), 132);
    assert_int_equal(lindy_bus_frame_bits_worst(9), 0);
    /* the CRC divides the message: appending it leaves remainder 0 */
    test_rng_t r;
    test_rng_seed(&r, 7);
    for (int t = 0; t < 200; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        for (int k = 0; k < 8; k++) f.data[k] = (uint8_t)test_rng_u64(&r);
        int bits = lindy_bus_frame_bits(&f);
        assert_true(bits >= 44 + 8 * f.dlc);
        assert_true(bits <= lindy_bus_frame_bits_worst(f.dlc));
    }
    /* SYNC 0x080, dlc 0: 0 00010000000 000 0000 then CRC; the runs of zeros
     * need stuff bits, an alternating payload needs fewer than zeros */
    lindy_co_frame_t z = { 0x000, 8, { 0 } }, alt = { 0x555, 8, { 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55, 0x55 } };
    assert_true(lindy_bus_frame_bits(&z) > lindy_bus_frame_bits(&alt));
    assert_true(lindy_bus_frame_bits(&z) >= 44 + 64 + 64 / 5);
    assert_int_equal(lindy_bus_bits_ns(135, 1000000), 135000);
    assert_int_equal(lindy_bus_bits_ns(135, 800000), 168750);
    /* stuffing against an explicit stuffer */
    for (int t = 0; t < 300; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        int zeros = t % 3 == 0; /* long runs need the most stuff bits */
        for (int k = 0; k < 8; k++) f.data[k] = zeros ? 0 : (uint8_t)test_rng_u64(&r);
        assert_int_equal(lindy_bus_frame_bits(&f), stuffed_bits_ref(&f));
    }
    /* CRC-15 against a plain polynomial long division of the bit string */
    for (int t = 0; t < 100; t++) {
        lindy_co_frame_t f = { (uint16_t)(test_rng_u64(&r) & 0x7FF), (uint8_t)(test_rng_u64(&r) % 9), { 0 } };
        for (int k = 0; k < 8; k++) f.data[k] = (uint8_t)test_rng_u64(&r);
        assert_int_equal(lindy_bus_crc15(&f), crc15_long_division(&f));
    }
}

static void test_bus_model(void **state)
{
    (void)state;
    lindy_bus_t bus;
    assert_int_equal(lindy_bus_init(&bus, 1000000, 1), 0);
    lindy_co_frame_t a = { 0x202, 4, { 0 } }, b = { 0x080, 0, { 0 } }, c = { 0x181, 6, { 0 } };
    lindy_bus_submit(&bus, &a, 1, 100);
    lindy_bus_submit(&bus, &b, 0, 100);
    lindy_bus_submit(&bus, &c, 2, 100);
    lindy_bus_slot_t out[8];
    int n = 0;
    assert_int_equal(lindy_bus_poll(&bus, 100, out, 8, &n), 0);
    assert_int_equal(n, 0);
    assert_int_equal(lindy_bus_next_event_us(&bus), 100 + 52);
    assert_int_equal(lindy_bus_poll(&bus, 10000, out, 8, &n), 0);
    assert_int_equal(n, 3);
    /* arbitration order and back-to-back timing with the 3-bit intermission */
    assert_int_equal(out[0].f.cob_id, 0x080);
    assert_int_equal(out[0].arrive_ns, (100 + 52) * 1000);
    assert_int_equal(out[1].f.cob_id, 0x181);
    assert_int_equal(out[1].arrive_ns, (100 + 55 + 112) * 1000);
    assert_int_equal(out[2].f.cob_id, 0x202);
    assert_int_equal(out[2].arrive_ns, (100 + 55 + 115 + 92) * 1000);
    /* a frame queued while the bus is busy waits; a lower id queued later
     * still wins the next arbitration */
    lindy_bus_submit(&bus, &a, 1, 20000);
    assert_int_equal(lindy_bus_poll(&bus, 20010, out, 8, &n), 0);
    lindy_bus_submit(&bus, &c, 2, 20010);
    lindy_bus_submit(&bus, &b, 0, 20050);
    assert_int_equal(lindy_bus_poll(&bus, 30000, out, 8, &n), 0);
    assert_int_equal(n, 3);
    assert_int_equal(out[0].f.cob_id, 0x202);
    assert_int_equal(out[1].f.cob_id, 0x080);
    assert_int_equal(out[1].start_ns, (20000 + 95) * 1000);
    assert_int_equal(out[2].f.cob_id, 0x181);
    /* a frame that becomes ready during another's transmission cannot
     * pre-empt it, whatever its identifier */
    lindy_co_frame_t low = { 0x700, 1, { 0 } };
    lindy_bus_submit(&bus, &low, 3, 25000);
    lindy_bus_submit(&bus, &b, 0, 25020);
    lindy_bus_slot_t two[2];
    assert_int_equal(lindy_bus_poll(&bus, 26000, two, 2, &n), 0);
    assert_int_equal(n, 2);
    assert_int_equal(two[0].f.cob_id, 0x700);
    assert_int_equal(two[0].start_ns, 25000 * 1000);
    assert_int_equal(two[1].start_ns, two[0].arrive_ns + 3000);
    double load = lindy_bus_load_take(&bus, 30000);
    assert_true(load > 0 && load < 0.1);
    /* bad input */
    lindy_co_frame_t badf = { 0x900, 0, { 0 } };
    assert_int_equal(lindy_bus_submit(&bus, &badf, 0, 30000), -1);
    assert_int_equal(lindy_bus_init(&bus, 5000000, 0), -1);
}

static void test_bus_load_default_layout(void **state)
{
    (void)state;
    const int64_t period_ns = LINDY_PERIOD_US * 1000;
    /* worst-case stuffing, staggered TPDO2: the same load every cycle */
    for (int cyc = 1; cyc <= 4; cyc++) {
        int64_t t = lindy_bus_default_cycle_ns(4, cyc, 1, 1000000);
        assert_int_equal(t, 1010000);
        assert_true(t <= period_ns * 6 / 10);
    }
    /* all TPDO2s on one SYNC would exceed 60 % in that cycle */
    int64_t peak = 0, sum = 0;
    for (int cyc = 1; cyc <= 4; cyc++) {
        int64_t t = lindy_bus_default_cycle_ns(4, cyc, 0, 1000000);
        sum += t;
        if (t > peak) peak = t;
    }
    assert_int_equal(peak, 1355000);
    assert_int_equal(sum / 4, 1010000);
    /* six drives (a Gough-Stewart's): SYNC 55 + 6 x 95 + 6 x 115 = 1315 us a cycle plus the TPDO2s.
     * Staggered by node id every 4th SYNC, two of them meet on one SYNC in two cycles of four
     * (nodes 1 and 5, 2 and 6): 1545 us, 77 %. Unstaggered, all six on one SYNC take 2005 us,
     * more than the 2 ms period: six nodes at 1 Mbit/s need the staggering. */
    int64_t six_peak = 0, six_min = INT64_MAX;
    for (int cyc = 1; cyc <= 4; cyc++) {
        const int64_t t = lindy_bus_default_cycle_ns(6, cyc, 1, 1000000);
        if (t > six_peak) six_peak = t;
        if (t < six_min) six_min = t;
    }
    assert_int_equal(six_peak, 1545000);
    assert_int_equal(six_min, 1430000);
    assert_true(six_peak < period_ns * 8 / 10);
    int64_t six_unstaggered = 0;
    for (int cyc = 1; cyc <= 4; cyc++) {
        const int64_t t = lindy_bus_default_cycle_ns(6, cyc, 0, 1000000);
        if (t > six_unstaggered) six_unstaggered = t;
    }
    assert_int_equal(six_unstaggered, 2005000);
    assert_true(six_unstaggered > period_ns);
    /* thirteen 8-byte frames: the "about 1.7 ms" */
    int64_t thirteen = lindy_bus_bits_ns(lindy_bus_frame_bits_worst(0) + 3 + 12 * (lindy_bus_frame_bits_worst(8) + 3),
                                         1000000);
    assert_int_equal(thirteen, 1675000);

    /* the real thing: four drives and a master on the bus model, actual stuffing */
    static lindy_drive402_t drv[4];
    lindy_bus_t bus;
    assert_int_equal(lindy_bus_init(&bus, 1000000, 0), 0);
    for (int i = 0; i < 4; i++) assert_int_equal(lindy_drive402_init(&drv[i], (uint8_t)(i + 1), act(), NULL), 0);
    int64_t now = 0;
    lindy_co_frame_t out[LINDY_DRIVE402_MAX_TX];
    int nout;
    for (int i = 0; i < 4; i++) lindy_drive402_process(&drv[i], now, 0, 0, out, LINDY_DRIVE402_MAX_TX, &nout);
    lindy_co_frame_t start = { LINDY_CO_COB_NMT, 2, { LINDY_CO_NMT_CMD_START, 0 } };
    for (int i = 0; i < 4; i++) lindy_drive402_rx(&drv[i], &start, now);
    double max_load = 0, max_busy_us = 0;
    int tpdo2_seen = 0;
    lindy_bus_load_take(&bus, 0);
    for (int cyc = 0; cyc < 40; cyc++) {
        int64_t t0 = (int64_t)(cyc + 1) * LINDY_PERIOD_US;
        lindy_co_frame_t sync = { LINDY_CO_COB_SYNC, 0, { 0 } };
        lindy_bus_submit(&bus, &sync, -1, t0);
        int64_t t = t0, busy0 = bus.busy_ns_total;
        /* step the bus event by event through the cycle */
        for (int guard = 0; guard < 200; guard++) {
            lindy_bus_slot_t got[16];
            int n = 0;
            lindy_bus_poll(&bus, t, got, 16, &n);
            for (int k = 0; k < n; k++) {
                int64_t at = (got[k].arrive_ns + 999) / 1000;
                tpdo2_seen += (got[k].f.cob_id & 0x780) == LINDY_CO_COB_TPDO2;
                for (int i = 0; i < 4; i++) {
                    if (got[k].sender == i) continue; /* no self-receive */
                    lindy_drive402_rx(&drv[i], &got[k].f, at);
                    lindy_drive402_process(&drv[i], at, 0.1 * i, 0.5, out, LINDY_DRIVE402_MAX_TX, &nout);
                    for (int j = 0; j < nout; j++) lindy_bus_submit(&bus, &out[j], i, at);
                }
                if (got[k].f.cob_id == LINDY_CO_COB_SYNC) /* the master's RPDOs follow its SYNC */
                    for (int i = 0; i < 4; i++) {
                        lindy_co_frame_t rp = { (uint16_t)(LINDY_CO_COB_RPDO1 + i + 1), 4, { 0x06, 0, 0x10, 0 } };
                        lindy_bus_submit(&bus, &rp, -1, at);
                    }
            }
            int64_t next = lindy_bus_next_event_us(&bus);
            if (next >= t0 + LINDY_PERIOD_US) break;
            t = next > t ? next : t + 1;
        }
        double busy_us = (double)(bus.busy_ns_total - busy0) * 1e-3;
        if (busy_us > max_busy_us) max_busy_us = busy_us;
        double load = lindy_bus_load_take(&bus, t0 + LINDY_PERIOD_US);
        if (cyc > 2 && load > max_load) max_load = load;
    }
    print_message("bus load, 4 drives at 2 ms, 1 Mbit/s, actual stuffing: peak %.1f %% (%.0f us per cycle); "
                  "worst-case stuffing %.1f %%\n",
                  100.0 * max_load, max_busy_us, 100.0 * 1010000.0 / (double)period_ns);
    assert_true(tpdo2_seen >= 4 * 9);
    assert_true(max_load > 0.3);
    assert_true(max_load <= 0.6);
    for (int i = 0; i < 4; i++) assert_int_equal(drv[i].state, LINDY_CO_402_READY_TO_SWITCH_ON);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_frame_bits),
        cmocka_unit_test(test_bus_model),
        cmocka_unit_test(test_bus_load_default_layout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
