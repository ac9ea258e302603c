/* Tests of the PIL wire protocol (tools/pil/pil_wire.h) on the host, where
 * the target's decoder is the same code: every message type survives a
 * round trip field for field (re-encoding the decoded message gives the same
 * bytes), every single-bit error of a frame is caught, and truncated,
 * overlong and out-of-range payloads are refused with the offending field. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>
#include <string.h>

#include "../../tools/pil/pil_wire.h"

static uint8_t g_buf[PIL_WIRE_MAX_MSG], g_buf2[PIL_WIRE_MAX_MSG];

static void model_example(pil_wire_model_t *m)
{
    memset(m, 0, sizeof *m);
    snprintf(m->robot, sizeof m->robot, "%s", lindy_params_quattro.name);
    m->params_digest = pil_wire_params_digest(&lindy_params_quattro);
    m->cam = lindy_params_quattro.camera;
    lindy_traj_spec_defaults(&m->traj);
    m->traj.type = LINDY_TRAJ_TYPE_WAYPOINTS;
    m->traj.nwaypoint = 3;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) m->traj.waypoint[i][j] = (lindy_real_t)(0.01 * (i + 1) - 0.003 * j);
    lindy_edge_defaults(&m->edge);
    lindy_roipred_defaults(&m->roi);
    lindy_obs_defaults(&m->obs);
    lindy_ctc_defaults(&m->ctc);
    m->ctc.space = LINDY_CTC_ES;
    lindy_sm_defaults(&m->sm);
    m->period_us = LINDY_PERIOD_US;
    m->lead_us = 3200;
    m->exposure_us = 500;
    m->duration_us = 2400000;
    m->settle_s = (lindy_real_t)0.2;
    m->hold_s = (lindy_real_t)0.2;
    m->approach_min_s = (lindy_real_t)0.05;
    m->approach_accel = 5;
}

static uint8_t g_pix[48 * 48];

static void step_example(pil_wire_step_t *s)
{
    memset(s, 0, sizeof *s);
    s->events = PIL_EV_BOOTED | PIL_EV_RAISE;
    s->raise_cause = LINDY_CAUSE_BOOT;
    s->raise_t_us = 5000000;
    lindy_cycle_in_t *in = &s->in;
    in->t_us = 123456;
    for (int i = 0; i < 4; i++) {
        in->q[i] = (lindy_real_t)(0.1 * i - 0.7);
        in->qd[i] = (lindy_real_t)(1e-3 * i);
        in->tau_nm[i] = (lindy_real_t)(-3.5 * i);
    }
    in->stale_mask = 5;
    in->all_seen = in->drives_enabled = 1;
    in->drive_node = 3;
    in->sync_gap_us = in->setpoint_age_us = LINDY_PERIOD_US;
    for (size_t i = 0; i < sizeof g_pix; i++) g_pix[i] = (uint8_t)(i * 37 + 11);
    in->frame[0].present = 1;
    in->frame[0].cycle = 61;
    in->frame[0].pixels = g_pix;
    in->frame[0].x = 500;
    in->frame[0].y = 300;
    in->frame[0].w = in->frame[0].h = 48;
    in->frame[0].exposure_start_us = 120000;
    in->frame[0].exposure_end_us = 120500;
    in->ee_valid = 1;
    in->ee_pose[3] = (lindy_real_t)0.25;
    in->nan_mask = 8;
}

static void out_example(pil_wire_out_t *o)
{
    memset(o, 0, sizeof *o);
    o->k = 1303;
    lindy_cycle_out_t *c = &o->out;
    c->act = LINDY_ACT_TRACK;
    c->state_before = c->state_supervised = c->state = LINDY_SM_RUN;
    for (int i = 0; i < 4; i++) c->tau[i] = c->law.tau[i] = (lindy_real_t)(10.0 / (i + 3));
    c->law.saturated[2] = 1;
    c->law.nsaturated = 1;
    c->law.ncv = 24;
    for (int i = 0; i < LINDY_CTC_MAX_CV; i++) c->law.omega[i] = (lindy_real_t)(i * 0.5);
    c->obs_rc = LINDY_ERR_SINGULAR;
    c->meas.have_edges = 1;
    for (int i = 0; i < LINDY_CTC_NN; i++) c->meas.edges[i] = (lindy_real_t)(1.0 / (i + 1));
    c->roi_request = c->roi_placed[0] = 1;
    c->roi[0].leg = 3;
    c->roi[0].rod = 1;
    c->roi[0].x = 700;
    c->roi[0].w = c->roi[0].h = 48;
    c->roi[0].pred[1][2] = (lindy_real_t)-412.5;
    c->roi_start_us = 130000;
    c->frame_fitted = 1;
    c->frame_leg = 2;
    c->frame_sides = 2;
    c->frame_pred_err_px = (lindy_real_t)0.125;
    o->fault_cause = LINDY_CAUSE_TRACKING;
}

typedef void (*walk_fn)(pil_io_t *, void *);
static void walk_model(pil_io_t *io, void *p) { pil_wire_io_model(io, p); }
static void walk_step(pil_io_t *io, void *p) { pil_wire_io_step(io, p); }
static void walk_out(pil_io_t *io, void *p) { pil_wire_io_out(io, p); }

/* The frame of one message in buf; its length. */
static size_t encode(uint8_t *buf, walk_fn walk, void *msg, int type, uint32_t seq)
{
    pil_wr_t w;
    pil_wire_begin(&w, buf, PIL_WIRE_MAX_MSG);
    pil_io_t io = { &w, NULL };
    walk(&io, msg);
    return pil_wire_end(&w, type, seq);
}

/* Decodes a frame of buf (payload length len) into msg; the reader's verdict. */
static int decode(const uint8_t *buf, uint32_t len, walk_fn walk, void *msg, pil_rd_t *r)
{
    pil_wire_reader(r, buf, len);
    pil_io_t io = { NULL, r };
    walk(&io, msg);
    return pil_wire_read_done(r);
}

static uint32_t payload_len(size_t n) { return (uint32_t)(n - PIL_WIRE_HDR - PIL_WIRE_CRC); }

/* encode -> header and CRC check -> decode -> encode again: the same bytes */
static void roundtrip(walk_fn walk, void *msg, void *back, int type)
{
    const size_t n = encode(g_buf, walk, msg, type, 77);
    assert_true(n > PIL_WIRE_HDR + PIL_WIRE_CRC);
    int t;
    uint32_t seq, len;
    assert_int_equal(pil_wire_check_header(g_buf, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len), PIL_OK);
    assert_int_equal(t, type);
    assert_int_equal(seq, 77);
    assert_int_equal(len, payload_len(n));
    assert_int_equal(pil_wire_check_crc(g_buf, len), PIL_OK);
    pil_rd_t r;
    assert_int_equal(decode(g_buf, len, walk, back, &r), PIL_OK);
    assert_int_equal(encode(g_buf2, walk, back, type, 77), n);
    assert_memory_equal(g_buf, g_buf2, n);
}

static void test_crc_vector(void **state)
{
    (void)state;
    assert_int_equal(pil_wire_crc32((const uint8_t *)"123456789", 9), 0xCBF43926u); /* the check value of CRC-32 */
}

static void test_roundtrips(void **state)
{
    (void)state;
    static pil_wire_model_t m, mb;
    model_example(&m);
    roundtrip(walk_model, &m, &mb, PIL_MSG_MODEL);
    assert_string_equal(mb.robot, "quattro");
    assert_int_equal(mb.traj.nwaypoint, 3);
    assert_true(mb.traj.waypoint[2][3] == m.traj.waypoint[2][3]);
    assert_int_equal(mb.ctc.space, LINDY_CTC_ES);
    static pil_wire_step_t s, sb;
    step_example(&s);
    roundtrip(walk_step, &s, &sb, PIL_MSG_STEP);
    assert_true(sb.in.frame[0].pixels >= g_buf && sb.in.frame[0].pixels < g_buf + sizeof g_buf); /* in place */
    assert_memory_equal(sb.in.frame[0].pixels, g_pix, sizeof g_pix);
    assert_int_equal(sb.in.frame[0].cycle, 61);
    assert_int_equal(sb.in.nan_mask, 8);
    static pil_wire_out_t o, ob;
    out_example(&o);
    roundtrip(walk_out, &o, &ob, PIL_MSG_OUT);
    assert_int_equal(ob.k, 1303);
    assert_int_equal(ob.out.obs_rc, LINDY_ERR_SINGULAR);
    assert_true(ob.out.roi[0].pred[1][2] == (lindy_real_t)-412.5);
    /* a step without a frame carries no pixels */
    s.in.frame[0].present = 0;
    s.in.frame[0].w = s.in.frame[0].h = 0;
    const size_t with = encode(g_buf2, walk_step, &s, PIL_MSG_STEP, 1);
    step_example(&s);
    assert_int_equal(encode(g_buf, walk_step, &s, PIL_MSG_STEP, 1) - with, 48 * 48);
}

/* CRC-32 catches every single-bit error; a flip in the header may be caught there first. */
static void test_bit_flips(void **state)
{
    (void)state;
    static pil_wire_step_t s;
    step_example(&s);
    const size_t n = encode(g_buf, walk_step, &s, PIL_MSG_STEP, 9);
    long missed = 0;
    for (size_t byte = 0; byte < n; byte++) {
        for (int bit = 0; bit < 8; bit++) {
            g_buf[byte] ^= (uint8_t)(1u << bit);
            int t;
            uint32_t seq, len;
            const int h = pil_wire_check_header(g_buf, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len);
            if (h == PIL_OK && pil_wire_check_crc(g_buf, len) == PIL_OK) missed++;
            g_buf[byte] ^= (uint8_t)(1u << bit);
        }
    }
    assert_int_equal(missed, 0);
}

static void test_lengths(void **state)
{
    (void)state;
    static pil_wire_out_t o, ob;
    out_example(&o);
    const uint32_t len = payload_len(encode(g_buf, walk_out, &o, PIL_MSG_OUT, 1));
    pil_rd_t r;
    assert_int_equal(decode(g_buf, len - 1, walk_out, &ob, &r), PIL_E_LENGTH);
    assert_int_equal(decode(g_buf, len + 1, walk_out, &ob, &r), PIL_E_LENGTH);
    assert_int_equal(decode(g_buf, 0, walk_out, &ob, &r), PIL_E_LENGTH);
    assert_int_equal(r.bad_field, 1);
    /* a writer without room reports it instead of a frame */
    pil_wr_t w;
    pil_wire_begin(&w, g_buf, 64);
    pil_io_t io = { &w, NULL };
    pil_wire_io_out(&io, &o);
    assert_int_equal(pil_wire_end(&w, PIL_MSG_OUT, 1), 0);
}

static void test_header(void **state)
{
    (void)state;
    static pil_wire_out_t o;
    out_example(&o);
    const size_t n = encode(g_buf, walk_out, &o, PIL_MSG_OUT, 1);
    int t;
    uint32_t seq, len;
    memcpy(g_buf2, g_buf, n);
    g_buf2[0] ^= 0x20;
    assert_int_equal(pil_wire_check_header(g_buf2, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len), PIL_E_MAGIC);
    memcpy(g_buf2, g_buf, n);
    g_buf2[4] = PIL_WIRE_VERSION + 1;
    assert_int_equal(pil_wire_check_header(g_buf2, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len), PIL_E_VERSION);
    memcpy(g_buf2, g_buf, n);
    g_buf2[6] = 0;
    assert_int_equal(pil_wire_check_header(g_buf2, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len), PIL_E_TYPE);
    g_buf2[6] = PIL_MSG_ERROR + 1;
    assert_int_equal(pil_wire_check_header(g_buf2, PIL_WIRE_MAX_PAYLOAD, &t, &seq, &len), PIL_E_TYPE);
    memcpy(g_buf2, g_buf, n);
    assert_int_equal(pil_wire_check_header(g_buf2, payload_len(n) - 1, &t, &seq, &len), PIL_E_LENGTH);
    g_buf2[15] = 0x7F; /* 2 GB */
    assert_int_equal(pil_wire_check_header(g_buf2, (size_t)-1, &t, &seq, &len), PIL_E_LENGTH);
}

/* A field out of range: refused, naming the field (counted from 1 in walk order). */
static void test_ranges(void **state)
{
    (void)state;
    static pil_wire_step_t s, sb;
    pil_rd_t r;
    step_example(&s);
    static uint8_t wide[(PIL_WIRE_MAX_SIDE + 1) * 48]; /* the encoder sends what it is given */
    s.in.frame[0].pixels = wide;
    s.in.frame[0].w = PIL_WIRE_MAX_SIDE + 1;
    uint32_t len = payload_len(encode(g_buf, walk_step, &s, PIL_MSG_STEP, 1));
    assert_int_equal(decode(g_buf, len, walk_step, &sb, &r), PIL_E_FIELD);
    assert_int_equal(r.bad_field, 5 + 1 + 12 + 6 + 2 + 1 + 1 + 1 + 2 + 1); /* events .. frame.cycle, window, x, y, then w */
    /* one frame a cycle on this wire: window 0 only */
    step_example(&s);
    s.in.frame[0].window = 1;
    len = payload_len(encode(g_buf, walk_step, &s, PIL_MSG_STEP, 1));
    assert_int_equal(decode(g_buf, len, walk_step, &sb, &r), PIL_E_FIELD);
    step_example(&s);
    s.in.stale_mask = 16;
    len = payload_len(encode(g_buf, walk_step, &s, PIL_MSG_STEP, 1));
    assert_int_equal(decode(g_buf, len, walk_step, &sb, &r), PIL_E_FIELD);
    static pil_wire_model_t m, mb;
    model_example(&m);
    m.traj.nwaypoint = LINDY_TRAJ_MAX_WAYPOINTS + 1; /* the count is refused before any row */
    len = payload_len(encode(g_buf, walk_model, &m, PIL_MSG_MODEL, 1));
    assert_int_equal(decode(g_buf, len, walk_model, &mb, &r), PIL_E_FIELD);
    model_example(&m);
    m.edge.robust = (lindy_edge_robust_t)7;
    len = payload_len(encode(g_buf, walk_model, &m, PIL_MSG_MODEL, 1));
    assert_int_equal(decode(g_buf, len, walk_model, &mb, &r), PIL_E_FIELD);
    model_example(&m);
    m.acquisition = LINDY_CYCLE_SIMULTANEOUS; /* sequential only on this wire */
    len = payload_len(encode(g_buf, walk_model, &m, PIL_MSG_MODEL, 1));
    assert_int_equal(decode(g_buf, len, walk_model, &mb, &r), PIL_E_FIELD);
    model_example(&m);
    m.period_us = 0;
    len = payload_len(encode(g_buf, walk_model, &m, PIL_MSG_MODEL, 1));
    assert_int_equal(decode(g_buf, len, walk_model, &mb, &r), PIL_E_FIELD);
    /* a name must end inside its field */
    model_example(&m);
    len = payload_len(encode(g_buf, walk_model, &m, PIL_MSG_MODEL, 1));
    memset(g_buf + PIL_WIRE_HDR, 'q', LINDY_NAME_LEN);
    assert_int_equal(decode(g_buf, len, walk_model, &mb, &r), PIL_E_FIELD);
    assert_int_equal(r.bad_field, 1);
    static pil_wire_out_t o, ob;
    out_example(&o);
    o.out.state = (lindy_sm_state_t)(LINDY_SM_FAULT + 1);
    len = payload_len(encode(g_buf, walk_out, &o, PIL_MSG_OUT, 1));
    assert_int_equal(decode(g_buf, len, walk_out, &ob, &r), PIL_E_FIELD);
}

static void test_params_digest(void **state)
{
    (void)state;
    const uint64_t q = pil_wire_params_digest(&lindy_params_quattro);
    assert_true(q == pil_wire_params_digest(&lindy_params_quattro));
    assert_true(q != pil_wire_params_digest(&lindy_params_delta));
    static lindy_robot_params_t p;
    p = lindy_params_quattro;
    p.leg[3].act.gear_ratio = (lindy_real_t)((double)p.leg[3].act.gear_ratio * (1 + 1e-15));
    assert_true(q != pil_wire_params_digest(&p));
    p = lindy_params_quattro;
    p.camera.k2 += (lindy_real_t)1e-12;
    assert_true(q != pil_wire_params_digest(&p));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_crc_vector), cmocka_unit_test(test_roundtrips), cmocka_unit_test(test_bit_flips),
        cmocka_unit_test(test_lengths),    cmocka_unit_test(test_header),     cmocka_unit_test(test_ranges),
        cmocka_unit_test(test_params_digest),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
