/* Tests of the emulated drive's power drive system
 * (sim/drive/drive402_state.c): the DS402 transitions from the controlword,
 * the torque lag, limits and scaling, the quick stop and its option codes, and
 * the encoder quantization of the actual values. */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>

#include "canopen/co_defs.h"
#include "drive/drive402.h"
#include "drive402_test_util.h"

#define TWO_PI 6.283185307179586

/* The position actual the drive reported in its TPDO1 of the last SYNC. */
static int32_t tpdo1_pos(void)
{
    const lindy_co_frame_t *f = find(LINDY_CO_COB_TPDO1 + NODE);
    assert_non_null(f);
    return (int32_t)((uint32_t)f->data[2] | ((uint32_t)f->data[3] << 8) | ((uint32_t)f->data[4] << 16) |
                     ((uint32_t)f->data[5] << 24));
}

//---------------------------------------------------------------- DS402 transitions

static void test_enable_sequence(void **state)
{
    (void)state;
    master_start(NULL, 0);
    cycle(0, 0);
    uint16_t sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED));
    assert_true(sw & LINDY_CO_SW_REMOTE);

    /* shutdown (2): the RPDO sent after SYNC k acts at SYNC k + 1 */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED));
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_READY_TO_SWITCH_ON));
    assert_true(sw & LINDY_CO_SW_VOLTAGE_ENABLED);
    /* switch on (3) */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_SWITCHED_ON));
    /* enable operation (4) */
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 0);
    sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_OPERATION_ENABLED));
    assert_true(sw & LINDY_CO_SW_CST_FOLLOWING);
    /* disable operation (5) */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_SWITCHED_ON));
    /* 4 again, then shutdown from operation enabled (8) */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    /* switch on + enable operation from ready to switch on (3 + 4) */
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* disable voltage from operation enabled (9) */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* 2, 3, then disable voltage from switched on (10) */
    cycle(LINDY_CO_CW_CMD_SWITCH_ON, 0);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCHED_ON);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* quick stop command from ready to switch on (7) */
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* enable operation is not accepted from switch on disabled */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    /* a controlword by SDO acts at once */
    assert_int_equal(sdo_write(LINDY_CO_OD_6040_CONTROLWORD, 0, LINDY_CO_CW_CMD_SHUTDOWN, 2), 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_READY_TO_SWITCH_ON);
    assert_true(sw_is((uint16_t)sdo_read_v(LINDY_CO_OD_6041_STATUSWORD, 0), LINDY_CO_SW_STATE_MASK_LONG,
                      LINDY_CO_SW_STATE_READY_TO_SWITCH_ON));
}

static void test_torque_lag_limit_scaling(void **state)
{
    (void)state;
    master_start(NULL, 1);
    const double tau_us = 200.0;
    double t500 = 0.5 * rated_nm() * gear(); /* 500 per mille, joint side */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    /* one SYNC of transport delay: nothing until the next SYNC */
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us + 1000)) < 1e-12);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    int64_t ts = g_m.last_sync_us;
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts)) < 1e-12);
    double at_tau = lindy_drive402_torque_nm(&g_m.d, ts + (int64_t)tau_us);
    assert_true(fabs(at_tau - t500 * (1.0 - exp(-1.0))) < 1e-9);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 1900) - t500 * (1.0 - exp(-9.5))) < 1e-9);
    /* processed late, after both the SYNC and the RPDO that followed it: the
     * RPDO still belongs to the next SYNC */
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    lindy_co_frame_t sy = { LINDY_CO_COB_SYNC, 0, { 0 } };
    send(&sy);
    ts = g_m.now_us;
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    run();
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 1900) - t500) < 1e-3);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1900)) < 1e-3);
    /* TPDO2 torque actual, in per mille */
    for (int i = 0; i < 4; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_false(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    assert_int_equal((int16_t)sdo_read_v(LINDY_CO_OD_6077_TORQUE_ACTUAL, 0), 500);
    /* negative */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -250);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -250);
    ts = g_m.last_sync_us;
    double a = exp(-100.0 / tau_us);
    double want = -0.25 * rated_nm() * gear() + (t500 + 0.25 * rated_nm() * gear()) * a;
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 100) - want) < 1e-6);

    /* the limit: peak torque 3000 per mille */
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 5000);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 5000);
    assert_true(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    double peak = act()->peak_torque_nm * gear();
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1999) - peak) < 1e-3 * peak);
    /* 0x6072 max torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 1000, 2), 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, -1500);
    assert_true(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) + rated_nm() * gear()) < 1e-9);
    /* a larger 0x6072 does not lift the peak torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 10000, 2), 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 6000);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) - peak) < 1e-9);
    assert_int_equal(sdo_write(LINDY_CO_OD_6072_MAX_TORQUE, 0, 3000, 2), 0);
    /* 0x6076 sets the scale of the per mille */
    assert_int_equal(sdo_write(LINDY_CO_OD_6076_RATED_TORQUE, 0, 2600, 4), 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) - 1.3 * gear()) < 1e-9);
    assert_int_equal((int16_t)sdo_read_v(LINDY_CO_OD_6077_TORQUE_ACTUAL, 0), 500);
    assert_int_equal(sdo_write(LINDY_CO_OD_6076_RATED_TORQUE, 0, 1300, 4), 0);

    /* mode 0: operation enabled without a mode gives no torque */
    assert_int_equal(sdo_write(LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, 0, 1), 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);
    assert_false(tpdo1_sw() & LINDY_CO_SW_CST_FOLLOWING);
    assert_int_equal(sdo_write(LINDY_CO_OD_6060_MODES_OF_OPERATION, 0, LINDY_CO_MODE_CST, 1), 0);

    /* disable operation: torque off at once */
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 500);
    assert_true(lindy_drive402_torque_nm(&g_m.d, g_m.now_us) > 0.9 * t500);
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 500);
    cycle(LINDY_CO_CW_CMD_DISABLE_OPERATION, 500);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCHED_ON);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us)) < 1e-12);
}

static void test_no_lag_config(void **state)
{
    (void)state;
    lindy_drive402_cfg_t cfg;
    lindy_drive402_cfg_default(&cfg);
    cfg.torque_tau_s = 0.0;
    master_start(&cfg, 1);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 1000);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 1000);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1) - rated_nm() * gear()) < 1e-12);
}

/* The quick stop ramp's torque, joint side, t_us after it began from tau0 with slope pm/s. */
static double ramp_nm(double tau0, double slope_pm_s, double t_us)
{
    double mag = fabs(tau0) - slope_pm_s * 1e-3 * rated_nm() * gear() * t_us * 1e-6;
    return mag > 0 ? copysign(mag, tau0) : 0.0;
}

static void test_quick_stop(void **state)
{
    (void)state;
    master_start(NULL, 1);
    hold_torque(1000);
    double before = lindy_drive402_torque_nm(&g_m.d, g_m.now_us);
    assert_true(fabs(before - rated_nm() * gear()) < 1e-6);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only(); /* quick stop (11) takes effect here */
    int64_t ts = g_m.last_sync_us;
    uint16_t sw = tpdo1_sw();
    assert_true(sw_is(sw, LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE));
    assert_false(sw & LINDY_CO_SW_QUICK_STOP);
    /* the torque is continuous and ramps linearly to zero with 0x6087 (default: the peak in 1.5 ms) */
    const double slope = sdo_read_v(LINDY_CO_OD_6087_TORQUE_SLOPE, 0);
    assert_true(slope == 2000000.0);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts) - before) < 1e-6);
    for (int dt = 100; dt <= 600; dt += 100)
        assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + dt) - ramp_nm(before, slope, dt)) < 1e-9);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, ts + 200) - 0.6 * before) < 1e-9);
    assert_true(lindy_drive402_torque_nm(&g_m.d, ts + 500) == 0.0);
    /* option 2: then switch on disabled (12), torque 0 */
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    run();
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE); /* 0.1 ms into a 0.5 ms ramp */
    g_m.now_us += 500;
    run();
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    for (int i = 0; i < 3; i++) cycle(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);

    /* from zero torque the ramp has no length, yet the TPDO1 of the SYNC that
     * latched the command reports quick stop active (what a CANopen tool
     * waits for), and the drive leaves it by the next SYNC */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(0);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE));
    g_m.now_us += RPDO_DELAY_US;
    rpdo(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_true(sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_SHORT, LINDY_CO_SW_STATE_SWITCH_ON_DISABLED));

    /* a slower slope keeps quick stop active for the ramp's length, visible SYNC after SYNC */
    assert_int_equal(sdo_write(LINDY_CO_OD_6087_TORQUE_SLOPE, 0, 100000, 4), 0); /* 1000 per mille in 10 ms */
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(1000);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    int qsa_syncs = 0, last_pm = 1001;
    for (int i = 0; i < 10; i++) {
        g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
        sync_only();
        if (!sw_is(tpdo1_sw(), LINDY_CO_SW_STATE_MASK_LONG, LINDY_CO_SW_STATE_QUICK_STOP_ACTIVE)) break;
        qsa_syncs++;
        const int pm = (int16_t)sdo_read_v(LINDY_CO_OD_6077_TORQUE_ACTUAL, 0);
        assert_true(pm < last_pm); /* the torque actual falls SYNC after SYNC */
        last_pm = pm;
        g_m.now_us += RPDO_DELAY_US;
        rpdo(LINDY_CO_CW_CMD_QUICK_STOP, 1000);
    }
    assert_int_equal(qsa_syncs, 5); /* SYNCs at 0, 2, 4, 6, 8 ms of the 10 ms ramp */
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_int_equal(sdo_write(LINDY_CO_OD_6087_TORQUE_SLOPE, 0, 2000000, 4), 0);

    /* option 6: stay in quick stop active, enable operation returns (16) */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, LINDY_CO_QS_OPT_RAMP_STAY, 2), 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(800);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    for (int i = 0; i < 5; i++) cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-3 * rated_nm() * gear());
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 800);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 800);
    assert_int_equal(g_m.d.state, LINDY_CO_402_OPERATION_ENABLED);
    /* disable voltage from quick stop active (12) */
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_QUICK_STOP_ACTIVE);
    cycle(LINDY_CO_CW_CMD_DISABLE_VOLTAGE, 0);
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);

    /* option 0: disable at once */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, LINDY_CO_QS_OPT_DISABLE, 2), 0);
    cycle(LINDY_CO_CW_CMD_SHUTDOWN, 0);
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    hold_torque(800);
    cycle(LINDY_CO_CW_CMD_QUICK_STOP, 0);
    g_m.now_us += LINDY_PERIOD_US - RPDO_DELAY_US;
    sync_only();
    assert_int_equal(g_m.d.state, LINDY_CO_402_SWITCH_ON_DISABLED);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.now_us)) < 1e-12);
    /* unsupported option codes are refused */
    assert_int_equal(sdo_write(LINDY_CO_OD_605A_QUICK_STOP_OPTION, 0, 3, 2), LINDY_CO_SDO_ABORT_VALUE_RANGE);
}

//---------------------------------------------------------------- encoder

static void test_encoder_quantization(void **state)
{
    (void)state;
    master_start(NULL, 0);
    const double cpr = act()->encoder_counts, inc = TWO_PI / (gear() * cpr); /* joint rad per increment */
    const struct { double q; int32_t counts; } cases[] = {
        { 0.0, 0 },       { 0.5 * inc, 0 },     { 0.999 * inc, 0 }, { 1000.5 * inc, 1000 },
        { -0.5 * inc, -1 }, { -1.0001 * inc, -2 }, { (cpr + 0.5) * inc, (int32_t)cpr },
        { 1.0, (int32_t)floor(gear() * cpr / TWO_PI) },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        g_m.q = cases[i].q;
        cycle(0, 0);
        assert_int_equal(tpdo1_pos(), cases[i].counts);
        assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_6064_POSITION_ACTUAL, 0), cases[i].counts);
    }
    /* 2^32 increments later the counter has wrapped to the same value */
    g_m.q = 1000.5 * inc + 4294967296.0 * inc;
    cycle(0, 0);
    assert_int_equal(tpdo1_pos(), 1000);
    g_m.q = (-3.0e9 + 0.5) * inc; /* -3e9 increments: below INT32_MIN */
    cycle(0, 0);
    assert_int_equal(tpdo1_pos(), (int32_t)(4294967296.0 - 3.0e9));
    /* velocity in increments per second, rounded */
    g_m.qd = 1.0;
    cycle(0, 0);
    assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0), (int32_t)lround(gear() * cpr / TWO_PI));
    g_m.qd = -2.4 * inc;
    cycle(0, 0);
    assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0), -2);
}

/* A linear actuator in CST (issue: CiA 402 for rotary and linear actuators): the Gough-Stewart's
 * leg, a 400 W servo on a ball screw of 10 mm lead, gear 2 pi / 0.01 rad per metre. The joint-side
 * effort is a force in N, the position actual counts the slide's metres, and the same limits hold. */
static void test_linear_actuator(void **state)
{
    (void)state;
    g_act = &lindy_params_gough_stewart.leg[0].act;
    master_start(NULL, 1);
    const double g = gear(), cpr = act()->encoder_counts;
    assert_true(fabs(g - TWO_PI / 0.01) < 1e-9);
    /* 500 per mille of the 1.27 Nm rated: 0.635 Nm at the motor, 399 N on the leg */
    hold_torque(500);
    const double f = lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1999);
    assert_true(fabs(f - 0.5 * rated_nm() * g) < 1e-3);
    assert_true(fabs(f - 399.0) < 0.1);
    /* the peak, 3.8 Nm: 2388 N, whatever is asked */
    hold_torque(5000);
    assert_true(tpdo1_sw() & LINDY_CO_SW_INTERNAL_LIMIT);
    assert_true(fabs(lindy_drive402_torque_nm(&g_m.d, g_m.last_sync_us + 1999) - act()->peak_torque_nm * g) < 1.0);
    /* the leg at its home length, 0.566 m: floor(q N counts / 2 pi) = 0.566 m in 1e-8 m steps */
    g_m.q = 0.566;
    g_m.qd = 0.5;
    cycle(LINDY_CO_CW_CMD_ENABLE_OPERATION, 0);
    const int32_t want = (int32_t)floor(0.566 * g * cpr / TWO_PI);
    assert_int_equal(tpdo1_pos(), want);
    assert_true(fabs(want / (g * cpr / TWO_PI) - 0.566) < 1e-8);
    assert_int_equal((int32_t)sdo_read_v(LINDY_CO_OD_606C_VELOCITY_ACTUAL, 0), (int32_t)lround(0.5 * g * cpr / TWO_PI));
    g_act = NULL;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_enable_sequence),
        cmocka_unit_test(test_torque_lag_limit_scaling),
        cmocka_unit_test(test_no_lag_config),
        cmocka_unit_test(test_quick_stop),
        cmocka_unit_test(test_encoder_quantization),
        cmocka_unit_test(test_linear_actuator),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
