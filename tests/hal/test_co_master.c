/* Tests of hal/canopen/co_master.c: cycle data, set-points, received frames and EMCY, events, options and names. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <string.h>

#include "co_master_fixture.h"

//---------------------------------------------------------------- tests: cycle data

static void test_torque_setpoints_both_ways(void **state)
{
    (void)state;
    boot4();
    const double tau[4] = { 2.0, -1.5, 0.7, 3.3 };
    for (int k = 0; k < 8; k++) cycle(&g_x, tau); /* two TPDO2 periods */
    for (int i = 0; i < 4; i++) {
        double g = g_x.act[i].gear_ratio, rated = k_rated_nm[i];
        long pm = lround(1000.0 * tau[i] / (g * rated));
        assert_int_equal(g_x.d[i].od_6071_target_torque, pm);
        assert_int_equal(g_x.m.node[i].target_pm, pm);
        double applied = lindy_drive402_torque_nm(&g_x.d[i], g_x.now);
        assert_true(fabs(applied - tau[i]) <= 0.5e-3 * rated * g + 1e-9);
        /* back through TPDO2: torque actual in per mille, to joint Nm */
        assert_int_equal(g_x.m.node[i].torque_pm, pm);
        assert_true(fabs(g_x.m.node[i].tau_nm - (double)pm * 1e-3 * rated * g) < 1e-9);
    }
    /* 2.0 Nm at gear 20 on 1.3 Nm rated: 76.9 per mille, by hand */
    assert_int_equal(g_x.d[0].od_6071_target_torque, 77);

    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 0, 1e4), LINDY_CO_MASTER_CLAMPED);
    assert_int_equal(g_x.m.node[0].target_pm, 32767);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 1, -1e4), LINDY_CO_MASTER_CLAMPED);
    assert_int_equal(g_x.m.node[1].target_pm, -32768);
    assert_int_equal(g_x.m.node[0].clamped, 1);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 4, 1.0), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, -1, 1.0), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_set_torque(&g_x.m, 2, NAN), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(g_x.m.node[2].target_pm, 0);
    cycle(&g_x, NULL);
    cycle(&g_x, NULL);
    assert_int_equal(g_x.d[0].od_6071_target_torque, 32767);
    assert_true(lindy_drive402_statusword(&g_x.d[0]) & LINDY_CO_SW_INTERNAL_LIMIT); /* the drive clips at 0x6072 */
    assert_int_equal(g_x.d[2].od_6071_target_torque, 0);
}

static void test_positions_in_radians(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    setup(4, &o);
    const double q[4] = { 0.3, -0.2, 1.1, -2.5 }, qd[4] = { 1.0, -0.5, 0.0, 2.0 };
    memcpy(g_x.q, q, sizeof q); /* where the joints are when the drives first answer */
    memcpy(g_x.qd, qd, sizeof qd);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    for (int k = 0; k < 5; k++) cycle(&g_x, NULL);
    double inc_per_rad = g_x.act[0].gear_ratio * g_x.act[0].encoder_counts / TWO_PI;
    for (int i = 0; i < 4; i++) {
        const lindy_co_node_t *nd = &g_x.m.node[i];
        assert_int_equal(nd->pos_inc, (int64_t)floor(q[i] * inc_per_rad));
        assert_true(fabs(nd->q_rad - q[i]) <= 1.0 / inc_per_rad);
        assert_true(fabs(nd->qd_radps - qd[i]) <= 1.0 / inc_per_rad);
    }
    /* a joint that moves 1 rad (20 motor rad, 3.2 turns) in one 2 ms period is
     * beyond max_speed_rps (200 turns/s): the sample is refused, the node stale */
    const lindy_co_master_stats_t st0 = g_x.m.stat;
    g_x.q[2] += 1.0;
    cycle(&g_x, NULL);
    const lindy_co_node_t *nd = &g_x.m.node[2];
    assert_true(nd->tpdo1_stale);
    assert_true(fabs(nd->q_rad - q[2]) <= 1.0 / inc_per_rad);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE] - st0.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE], 1);
    /* a velocity beyond it in TPDO2, the same */
    g_x.q[2] -= 1.0;
    g_x.qd[3] = 100.0; /* 2000 motor rad/s, 318 turns/s */
    for (int k = 0; k < 4; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE] - st0.rx_bad[LINDY_CO_REJ_IMPLAUSIBLE], 2);
    assert_true(fabs(g_x.m.node[3].qd_radps - qd[3]) <= 1.0 / inc_per_rad);
    /* a step within the bound over the longer time since the last accepted sample is taken */
    g_x.qd[3] = qd[3];
    g_x.q[1] += 0.15; /* 3 motor rad: 0.48 turn, within 2 x 200 turns/s x 2 ms = 0.8 */
    cycle(&g_x, NULL);
    assert_true(g_x.m.node[1].tpdo1_fresh);
}

static void test_lost_tpdos_stale_then_fault(void **state)
{
    (void)state;
    boot4();
    test_rng_t rng;
    test_rng_seed(&rng, 7);
    int run[4] = { 0 }, drops[4] = { 0 }, total = 0;
    double prev_q[4];
    for (int k = 0; k < 300; k++) {
        for (int j = 0; j < 4; j++) {
            g_x.q[j] = 0.2 * sin(0.03 * k + j);
            prev_q[j] = g_x.m.node[j].q_rad;
            int drop = run[j] < 2 && test_rng_uniform(&rng, 0, 1) < 0.15; /* never 3 in a row */
            g_x.drop_tpdo1[j] = drop;
            run[j] = drop ? run[j] + 1 : 0;
            drops[j] += drop;
        }
        cycle(&g_x, NULL);
        for (int j = 0; j < 4; j++) {
            const lindy_co_node_t *nd = &g_x.m.node[j];
            assert_int_equal(nd->tpdo1_stale, run[j] > 0);
            assert_int_equal(nd->tpdo1_fresh, run[j] == 0);
            if (run[j] > 0) assert_true(nd->q_rad == prev_q[j]); /* last value kept */
            else assert_true(fabs(nd->q_rad - g_x.q[j]) < 1e-5);
        }
    }
    for (int j = 0; j < 4; j++) {
        assert_int_equal(g_x.m.node[j].tpdo1_stale_count, drops[j]);
        total += drops[j];
    }
    assert_true(total > 100);
    assert_int_equal(events_total(&g_x.m), 0);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);

    /* three in a row for node 2 only */
    g_x.drop_tpdo1[1] = 3;
    cycle(&g_x, NULL);
    cycle(&g_x, NULL);
    assert_int_equal(events_total(&g_x.m), 0);
    cycle(&g_x, NULL);
    assert_int_equal(events_total(&g_x.m), 1);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_STALE_TPDO);
    assert_int_equal(ev.node_id, 2);
    assert_int_equal(ev.code, 1);
    assert_int_equal(ev.t_us, g_x.now - LINDY_PERIOD_US + 500);
    for (int k = 0; k < 5; k++) cycle(&g_x, NULL); /* latched: raised once */
    assert_int_equal(events_total(&g_x.m), 1);
    assert_int_equal(g_x.m.node[1].faults, 1u << LINDY_CO_FAULT_STALE_TPDO);
    assert_int_equal(g_x.m.node[0].faults | g_x.m.node[2].faults | g_x.m.node[3].faults, 0);
    /* a stale TPDO1 leaves its node's RPDO unconfirmed: sent twice the cycle after */
    for (int j = 0; j < 4; j++) assert_int_equal(g_x.m.node[j].rpdo_repeats, drops[j] + (j == 1 ? 3 : 0));
    assert_int_equal(g_x.m.stat.rpdo_repeats, total + 3);

    /* TPDO2 (every 4th SYNC) of node 4: 3 missed periods = 12 cycles */
    g_x.drop_tpdo2[3] = 1;
    for (int k = 0; k < 8; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_STALE_TPDO], 1);
    assert_true(g_x.m.node[3].tpdo2_stale);
    for (int k = 0; k < 4; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_STALE_TPDO], 2);
    ev = pop_one();
    assert_int_equal(ev.node_id, 4);
    assert_int_equal(ev.code, 2);
    assert_int_equal(g_x.m.node[3].tpdo2_stale_count, 3);
}

/* A TPDO2 after cycle_end answered the SYNC just closed: its cycle stays
 * stale, its values are taken, and the next period counts from it. */
static void test_late_tpdo2(void **state)
{
    (void)state;
    boot4();
    for (int k = 0; k < 8; k++) cycle(&g_x, NULL);
    g_x.hold_tpdo2[0] = 1;
    int k = 0;
    while (g_x.m.node[0].rx_late == 0 && k++ < 8) {
        g_x.qd[0] = 0.1 * k; /* every TPDO2 carries another velocity */
        cycle(&g_x, NULL);
    }
    g_x.hold_tpdo2[0] = 0;
    const lindy_co_node_t *nd = &g_x.m.node[0];
    assert_int_equal(nd->rx_late, 1);
    assert_int_equal(g_x.m.stat.rx_late, 1);
    assert_int_equal(nd->tpdo2_stale_count, 1);
    assert_true(nd->tpdo2_stale); /* the verdict of the closed cycle stands */
    const uint8_t *b = g_x.held.data; /* its values are taken all the same */
    assert_int_equal(nd->vel_inc_s, (int32_t)((uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
                                              (uint32_t)b[3] << 24));
    assert_true(nd->vel_inc_s > 0);
    for (k = 0; k < 6; k++) {
        cycle(&g_x, NULL);
        assert_false(nd->tpdo2_stale);
    }
    assert_int_equal(nd->tpdo2_stale_count, 1);
    assert_int_equal(events_total(&g_x.m), 0);
}

/* Lost RPDOs as the drive reports them (statusword bit 7): counted, the next
 * RPDO sent twice, a loss made up by the copy; a drive that gets none for 3
 * SYNCs raises rpdo_lost before its own event timer (20 ms here) faults. */
static void test_lost_rpdos_repeated_then_named(void **state)
{
    (void)state;
    boot4();
    lindy_co_node_t *nd = &g_x.m.node[1];
    const int frames0 = g_x.rpdo_frames[1];
    g_x.drop_rpdo[1] = 1;
    cycle(&g_x, NULL); /* its RPDO is lost */
    assert_int_equal(g_x.rpdo_frames[1] - frames0, 1);
    cycle(&g_x, NULL); /* the drive reports it: this cycle's goes out twice */
    assert_int_equal(nd->rpdo_missed, 1);
    assert_int_equal(nd->rpdo_miss_count, 1);
    assert_int_equal(nd->rpdo_repeats, 1);
    assert_int_equal(g_x.rpdo_frames[1] - frames0, 3);
    assert_int_equal(g_x.d[1].stat.rx_repeated, 1); /* the drive took the copy as one RPDO */
    cycle(&g_x, NULL);
    assert_int_equal(nd->rpdo_missed, 0);
    assert_int_equal(nd->rpdo_repeats, 1);
    assert_int_equal(g_x.rpdo_frames[1] - frames0, 4);
    /* the original and its copy lost after a loss: still two in a row only */
    g_x.drop_rpdo[1] = 3;
    for (int k = 0; k < 4; k++) cycle(&g_x, NULL);
    assert_int_equal(nd->rpdo_miss_count, 3);
    assert_int_equal(nd->rpdo_missed, 0);
    assert_int_equal(events_total(&g_x.m), 0);
    for (int j = 0; j < 4; j++)
        if (j != 1) assert_int_equal(g_x.m.node[j].rpdo_repeats, 0);

    /* none at all: rpdo_lost at the third report, then the drive's own timeout */
    g_x.deaf_rpdo[1] = 1;
    int k_lost = -1;
    for (int k = 0; k < 14; k++) {
        cycle(&g_x, NULL);
        if (k_lost < 0 && (nd->faults & (1u << LINDY_CO_FAULT_RPDO_LOST))) {
            k_lost = k;
            assert_int_equal(nd->emcy_count, 0); /* named before the drive faults */
            assert_int_equal(nd->rpdo_missed, 3);
        }
    }
    assert_int_equal(k_lost, 3); /* the RPDO of cycle 0 is reported missing in cycle 1 */
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_RPDO_LOST);
    assert_int_equal(ev.node_id, 2);
    assert_int_equal(ev.code, 3);
    assert_int_equal(nd->emcy.code, 0x8250);
    assert_int_equal(nd->emcy.error_register, 0x11); /* generic | communication */
    assert_int_equal(nd->emcy_count, 1);
    assert_true(nd->faults & (1u << LINDY_CO_FAULT_EMCY));
    assert_true(nd->faults & (1u << LINDY_CO_FAULT_DRIVE_FAULT));
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_EMCY);
    assert_int_equal(ev.node_id, 2);
    assert_int_equal(ev.code, 0x8250);
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_DRIVE_FAULT);
    assert_int_equal(ev.node_id, 2);
    assert_true(ev.code & LINDY_CO_SW_FAULT);
    /* without repeats the master sends each RPDO once, lost or not */
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    o.rpdo_repeat = 0;
    setup(4, &o);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    const int f0 = g_x.rpdo_frames[0];
    g_x.drop_rpdo[0] = 1;
    for (int k = 0; k < 3; k++) cycle(&g_x, NULL);
    assert_int_equal(g_x.rpdo_frames[0] - f0, 3);
    assert_int_equal(g_x.m.node[0].rpdo_miss_count, 1);
    assert_int_equal(g_x.m.node[0].rpdo_repeats, 0);
}

static void test_emcy_by_hand(void **state)
{
    (void)state;
    boot4();
    const lindy_co_node_t *nd;
    lindy_co_event_t ev;
    const lindy_co_frame_t e = { 0x083, 8, { 0x10, 0x23, 0x05, 0xA1, 0xB2, 0xC3, 0xD4, 0xE5 } };
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &e, g_x.now), 1));
    nd = &g_x.m.node[2];
    assert_int_equal(nd->emcy.code, 0x2310);
    assert_int_equal(nd->emcy.error_register, 0x05);
    const uint8_t mfr[5] = { 0xA1, 0xB2, 0xC3, 0xD4, 0xE5 };
    assert_memory_equal(nd->emcy.mfr, mfr, 5);
    assert_int_equal(nd->emcy.t_us, g_x.now);
    ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_EMCY);
    assert_int_equal(ev.node_id, 3);
    assert_int_equal(ev.code, 0x2310);
    const lindy_co_frame_t reset = { 0x083, 8, { 0 } }; /* error reset: recorded, no fault */
    lindy_co_master_clear_faults(&g_x.m);
    assert_int_equal(lindy_co_master_rx(&g_x.m, &reset, g_x.now), 1);
    assert_int_equal(nd->emcy_count, 2);
    assert_int_equal(nd->emcy.code, 0);
    assert_int_equal(nd->faults, 0);
    assert_int_equal(lindy_co_master_event_pop(&g_x.m, &ev), 0);
}

//---------------------------------------------------------------- tests: frames

static void test_malformed_and_rejected_frames(void **state)
{
    (void)state;
    boot4();
    lindy_co_node_t before = g_x.m.node[0];
    lindy_co_master_stats_t st0 = g_x.m.stat;
    /* a position within the bound of node 1's last one, to show the bound is the step's */
    const uint32_t near = (uint32_t)before.pos_raw + 1000u, far = (uint32_t)before.pos_raw + 2000000u;
    const lindy_co_frame_t bad[] = {
        { 0x181, 5, { 0x37, 0x02, 1, 2, 3 } },  /* TPDO1 too short: dlc */
        { 0x181, 8, { 0 } },                    /* TPDO1 too long: dlc */
        { 0x281, 4, { 0 } },                    /* TPDO2 too short: dlc */
        { 0x701, 2, { 0x05, 0 } },              /* heartbeat dlc 2: dlc */
        { 0x701, 1, { 0x33 } },                 /* no NMT state: content */
        { 0x081, 4, { 0x10, 0x23, 0 } },        /* EMCY short: dlc */
        { 0x081, 8, { 0x10, 0x23, 0x02 } },     /* EMCY code without the generic bit: content */
        { 0x181, 6, { 0x01, 0x02, (uint8_t)near, (uint8_t)(near >> 8), (uint8_t)(near >> 16), (uint8_t)(near >> 24) } },
                                                /* statusword 0x0201 codes no state: content */
        { 0x181, 6, { 0x37, 0x02, (uint8_t)far, (uint8_t)(far >> 8), (uint8_t)(far >> 16), (uint8_t)(far >> 24) } },
                                                /* 1.9 motor turns in no time: implausible */
        { 0x281, 6, { 0x00, 0x00, 0x00, 0x10, 0, 0 } }, /* 2^28 inc/s = 256 turns/s: implausible */
        { 0x800, 0, { 0 } },                    /* COB-ID beyond 11 bits: frame */
        { 0x181, 9, { 0 } },                    /* dlc > 8: frame */
    };
    const lindy_co_frame_t rej[] = {
        { 0x185, 6, { 0x37, 0x02, 0, 0, 0, 0 } }, /* node 5 not configured: unknown */
        { 0x100, 6, { 0 } },                      /* TIME: unknown */
        { 0x581, 8, { 0x43, 0x76, 0x60, 0 } },    /* SDO response, none pending: unexpected */
        { 0x381, 6, { 0 } },                      /* TPDO3, not used: unknown */
        { 0x7E5, 8, { 0 } },                      /* LSS: unknown */
    };
    int nb = (int)(sizeof bad / sizeof bad[0]), nr = (int)(sizeof rej / sizeof rej[0]);
    for (int k = 0; k < nb; k++)
        LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &bad[k], g_x.now), LINDY_CO_MASTER_ERR_FRAME));
    for (int k = 0; k < nr; k++) LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &rej[k], g_x.now), 0));
    assert_int_equal(g_x.m.stat.rx_malformed - st0.rx_malformed, nb);
    assert_int_equal(g_x.m.stat.rx_rejected - st0.rx_rejected, nr);
    const int want[LINDY_CO_REJ_REASONS] = { [LINDY_CO_REJ_FRAME] = 2, [LINDY_CO_REJ_DLC] = 5,
                                             [LINDY_CO_REJ_CONTENT] = 3, [LINDY_CO_REJ_IMPLAUSIBLE] = 2,
                                             [LINDY_CO_REJ_UNKNOWN] = 4, [LINDY_CO_REJ_UNEXPECTED] = 1 };
    for (int r = 0; r < LINDY_CO_REJ_REASONS; r++)
        if ((int)(g_x.m.stat.rx_bad[r] - st0.rx_bad[r]) != want[r])
            fail_msg("reason %s: %u refused, expected %d", lindy_co_rx_reason_name((lindy_co_rx_reason_t)r),
                     g_x.m.stat.rx_bad[r] - st0.rx_bad[r], want[r]);
    const lindy_co_node_t *nd = &g_x.m.node[0];
    assert_int_equal(nd->statusword, before.statusword);
    assert_int_equal(nd->pos_inc, before.pos_inc);
    assert_int_equal(nd->vel_inc_s, before.vel_inc_s);
    assert_int_equal(nd->emcy_count, before.emcy_count);
    assert_int_equal(nd->heartbeats, before.heartbeats);
    assert_int_equal(events_total(&g_x.m), 0);
    assert_int_equal(lindy_co_master_rx(&g_x.m, NULL, g_x.now), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_rx(&g_x.m, &rej[0], g_x.now - 1), LINDY_CO_MASTER_ERR_TIME);
    assert_int_equal(g_x.m.stat.time_errors, 1);
    cycle(&g_x, NULL);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);
    assert_int_equal(events_total(&g_x.m), 0);
    /* PDOs outside the cyclic phases: phase */
    lindy_co_master_t idle;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    assert_int_equal(lindy_co_master_init(&idle, &o), 0);
    const lindy_co_frame_t t1 = { 0x181, 6, { 0x37, 0x02, 0, 0, 0, 0 } };
    assert_int_equal(lindy_co_master_rx(&idle, &t1, 0), 0);
    assert_int_equal(idle.stat.rx_bad[LINDY_CO_REJ_PHASE], 1);
    /* what the transport refused (an extended frame) counts with the rest */
    assert_int_equal(lindy_co_master_rx_refused(&idle, LINDY_CO_REJ_FRAME), 0);
    assert_int_equal(idle.stat.rx_bad[LINDY_CO_REJ_FRAME], 1);
    assert_int_equal(idle.stat.rx_malformed, 1);
    assert_int_equal(idle.stat.rx_frames, 2);
    assert_int_equal(lindy_co_master_rx_refused(&idle, LINDY_CO_REJ_REASONS), LINDY_CO_MASTER_ERR_ARG);
    assert_int_equal(lindy_co_master_rx_refused(NULL, LINDY_CO_REJ_FRAME), LINDY_CO_MASTER_ERR_ARG);
}

/* Frames only a master sends, from another device: counted, and once the
 * drives may produce torque raised as foreign_frame on the nodes they
 * address; the master keeps running (stopping is the supervisor's call). */
static void test_foreign_frames(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    opts_for(&o, 4);
    setup(4, &o);
    /* during the boot: counted, not raised */
    const lindy_co_frame_t sync = { 0x080, 0, { 0 } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &sync, g_x.now), 0);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_FOREIGN], 1);
    assert_int_equal(events_total(&g_x.m), 0);
    run_until(&g_x, LINDY_CO_PHASE_RUN, 50);
    const lindy_co_frame_t rpdo = { 0x203, 4, { 0x0F, 0x00, 0xFF, 0x7F } }; /* full torque to node 3 */
    LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_co_master_rx(&g_x.m, &rpdo, g_x.now), 0));
    assert_int_equal(events_total(&g_x.m), 1);
    lindy_co_event_t ev = pop_one();
    assert_int_equal(ev.kind, LINDY_CO_FAULT_FOREIGN_FRAME);
    assert_int_equal(ev.node_id, 3);
    assert_int_equal(ev.code, 0x203);
    assert_int_equal(g_x.m.node[2].rx_foreign, 2); /* the boot's SYNC and this */
    assert_int_equal(g_x.m.node[0].rx_foreign, 1);
    /* SYNC and NMT to all: every node; NMT to one node, an SDO request, RPDO2: that node */
    const lindy_co_frame_t others[] = {
        { 0x080, 0, { 0 } }, { 0x000, 2, { 0x80, 0x00 } }, { 0x000, 2, { 0x02, 0x02 } },
        { 0x601, 8, { 0x40, 0x41, 0x60, 0 } }, { 0x304, 4, { 0 } },
    };
    for (size_t k = 0; k < sizeof others / sizeof others[0]; k++)
        assert_int_equal(lindy_co_master_rx(&g_x.m, &others[k], g_x.now), 0);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_FOREIGN], 2 + 5);
    assert_int_equal(g_x.m.node[0].rx_foreign, 1 + 2 + 1);
    assert_int_equal(g_x.m.node[1].rx_foreign, 1 + 2 + 1);
    assert_int_equal(g_x.m.node[2].rx_foreign, 2 + 2);
    assert_int_equal(g_x.m.node[3].rx_foreign, 1 + 2 + 1);
    assert_int_equal(g_x.m.event_count[LINDY_CO_FAULT_FOREIGN_FRAME], 4); /* latched: once per node */
    for (int i = 0; i < 4; i++) assert_true(g_x.m.node[i].faults & (1u << LINDY_CO_FAULT_FOREIGN_FRAME));
    /* an NMT command malformed, or for a node not configured */
    const lindy_co_frame_t nmt_bad = { 0x000, 1, { 0x01 } }, nmt_other = { 0x000, 2, { 0x01, 0x09 } };
    assert_int_equal(lindy_co_master_rx(&g_x.m, &nmt_bad, g_x.now), LINDY_CO_MASTER_ERR_FRAME);
    assert_int_equal(lindy_co_master_rx(&g_x.m, &nmt_other, g_x.now), 0);
    assert_int_equal(g_x.m.stat.rx_bad[LINDY_CO_REJ_FOREIGN], 7);
    cycle(&g_x, NULL);
    assert_int_equal(g_x.m.phase, LINDY_CO_PHASE_RUN);
}

//---------------------------------------------------------------- tests: small parts

/* Default options with field k broken; want[k] names it. */
static void opts_broken(lindy_co_master_opts_t *o, int k)
{
    lindy_co_master_opts_default(o);
    switch (k) {
    case 0: o->n_nodes = 0; break;
    case 1: o->n_nodes = 9; break;
    case 2: o->node[2].id = 1; break;
    case 3: o->node[0].id = 128; break;
    case 4: o->node[1].gear_ratio = 0; break;
    case 5: o->node[3].counts_per_rev = -1; break;
    case 6: o->hb_timeout_factor = 0.5; break;
    case 7: o->sdo_timeout_us = 0; break;
    case 8: o->enable_timeout_us = -5; break;
    case 9: o->stale_limit = 0; break;
    case 10: o->rpdo_repeat = 2; break;
    case 11: o->rpdo_miss_limit = -1; break;
    case 12: o->master_id = 0; break;
    case 13: o->master_id = 3; break;
    case 14: o->hb_consumer_ms = o->master_hb_ms; break;
    case 15: o->abort_option = 4; break;
    default: o->max_speed_rps = NAN; break;
    }
}

static void test_opts_and_names(void **state)
{
    (void)state;
    lindy_co_master_opts_t o;
    const char *what = NULL;
    lindy_co_master_opts_default(&o);
    assert_int_equal(lindy_co_master_opts_check(&o, &what), 0);
    assert_null(what);
    const char *want[] = { "n_nodes", "n_nodes", "node.id (duplicate)", "node.id", "node.gear_ratio",
                           "node.counts_per_rev", "hb_timeout_factor", "sdo_timeout_us", "enable_timeout_us",
                           "stale_limit", "rpdo_repeat", "rpdo_miss_limit", "master_id", "master_id (a drive's)",
                           "hb_consumer_ms", "abort_option", "max_speed_rps" };
    for (int k = 0; k < (int)(sizeof want / sizeof want[0]); k++) {
        opts_broken(&o, k);
        assert_int_equal(lindy_co_master_opts_check(&o, &what), LINDY_CO_MASTER_ERR_OPTS);
        assert_string_equal(what, want[k]);
    }
    lindy_co_master_t m;
    assert_int_equal(lindy_co_master_init(&m, &o), LINDY_CO_MASTER_ERR_OPTS);
    assert_int_equal(lindy_co_master_init(NULL, &o), LINDY_CO_MASTER_ERR_ARG);
    lindy_co_master_opts_default(&o);
    assert_int_equal(lindy_co_master_init(&m, &o), 0);
    assert_int_equal(lindy_co_master_set_torque(&m, 0, 1.0), LINDY_CO_MASTER_ERR_STATE); /* no rated torque yet */
    assert_int_equal(lindy_co_master_cycle_begin(&m, 0), 0);                              /* idle: no SYNC */

    const char *names[] = { "stale_tpdo", "heartbeat_lost", "emcy", "drive_fault", "boot_timeout",
                            "sdo_abort", "sdo_timeout", "enable_timeout", "shutdown_timeout",
                            "rpdo_lost", "foreign_frame", "nmt_left" };
    assert_int_equal(sizeof names / sizeof names[0], LINDY_CO_FAULT_KINDS);
    for (int k = 0; k < LINDY_CO_FAULT_KINDS; k++) assert_string_equal(lindy_co_fault_name((lindy_co_fault_kind_t)k), names[k]);
    assert_string_equal(lindy_co_fault_name(LINDY_CO_FAULT_KINDS), "?");
    const char *reasons[] = { "frame", "dlc", "content", "implausible", "foreign", "unknown", "phase", "unexpected" };
    assert_int_equal(sizeof reasons / sizeof reasons[0], LINDY_CO_REJ_REASONS);
    for (int k = 0; k < LINDY_CO_REJ_REASONS; k++)
        assert_string_equal(lindy_co_rx_reason_name((lindy_co_rx_reason_t)k), reasons[k]);
    assert_string_equal(lindy_co_rx_reason_name(LINDY_CO_REJ_REASONS), "?");
    assert_string_equal(lindy_co_phase_name(LINDY_CO_PHASE_RUN), "run");

    /* statusword decoding, patterns from the CiA 402 state coding table */
    const struct { uint16_t sw; lindy_co_402_state_t s; } sw[] = {
        { 0x0000, LINDY_CO_402_NOT_READY },          { 0x0250, LINDY_CO_402_SWITCH_ON_DISABLED },
        { 0x0231, LINDY_CO_402_READY_TO_SWITCH_ON }, { 0x0233, LINDY_CO_402_SWITCHED_ON },
        { 0x1237, LINDY_CO_402_OPERATION_ENABLED },  { 0x0217, LINDY_CO_402_QUICK_STOP_ACTIVE },
        { 0x021F, LINDY_CO_402_FAULT_REACTION_ACTIVE }, { 0x0208, LINDY_CO_402_FAULT },
    };
    for (int k = 0; k < (int)(sizeof sw / sizeof sw[0]); k++) assert_int_equal(lindy_co_402_state(sw[k].sw), sw[k].s);
    uint16_t cw = 0;
    assert_int_equal(lindy_co_402_enable_cw(LINDY_CO_402_FAULT, 0x0000, &cw), LINDY_CO_STEP_FAULT_RESET);
    assert_int_equal(cw, 0x0080);
    assert_int_equal(lindy_co_402_enable_cw(LINDY_CO_402_FAULT, 0x0080, &cw), LINDY_CO_STEP_FAULT_RESET);
    assert_int_equal(cw, 0x0000);
    assert_int_equal(lindy_co_402_disable_cw(LINDY_CO_402_QUICK_STOP_ACTIVE, 1, 0, &cw), LINDY_CO_STEP_QUICK_STOP);
    assert_int_equal(cw, 0x0000);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_torque_setpoints_both_ways),
        cmocka_unit_test(test_positions_in_radians),
        cmocka_unit_test(test_lost_tpdos_stale_then_fault),
        cmocka_unit_test(test_late_tpdo2),
        cmocka_unit_test(test_lost_rpdos_repeated_then_named),
        cmocka_unit_test(test_emcy_by_hand),
        cmocka_unit_test(test_foreign_frames),
        cmocka_unit_test(test_malformed_and_rejected_frames),
        cmocka_unit_test(test_opts_and_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
