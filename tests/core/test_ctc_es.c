/* Tests of ES-CTC on sequential edges (core/ctrl/ctc.h: edge_legs, edge_off, edge_rod), the
 * law the cycle feeds with the lines fitted in its ROIs (core/cycle/cycle.h): against the law
 * at a shifted state, the offsets of unmeasured legs ignored, and the law's sensitivity to one
 * turned contour, which the README's Table 3.5 explains with. The law's other spaces and its
 * checks are tested in test_ctc.c, the edge models in test_ctc_edge.c. */
#include <math.h>
#include <string.h>

#include "ctrl/ctc.h"
#include "vision/rod.h"
#include "ctc_util.h"

static lindy_model_t g_m;
static lindy_camera_t g_cam;
static lindy_ctc_t g_c;
static lindy_scratch_t g_scratch;
static lindy_kin_t g_pk;
static lindy_la_work_t g_w;
static lindy_ctc_edges_t g_e;

static int setup(void **state)
{
    (void)state;
    if (lindy_model_init(&g_m, &lindy_params_quattro, NULL) != LINDY_OK) return -1;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

static void init_es(void)
{
    lindy_ctc_opts_t o;
    LINDY_ASSERT_NO_ALLOC(lindy_ctc_defaults(&o));
    o.space = LINDY_CTC_ES;
    CALL_OK(lindy_ctc_init(&g_c, &g_m, &g_cam, &o, &g_scratch));
}

static int step(const lindy_ctc_ref_t *r, const lindy_ctc_meas_t *ms, lindy_ctc_out_t *out)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_ctc_step(&g_c, r, ms, out));
    return rc;
}

/* The estimated state of a motion: pose and velocity. */
static void measure(const real *x, const real *xd, lindy_ctc_meas_t *ms)
{
    memset(ms, 0, sizeof *ms);
    memcpy(ms->x, x, sizeof ms->x);
    memcpy(ms->xd, xd, sizeof ms->xd);
}

/* Torques of ES at state ms with the offsets of pose shift dx for the legs in mask: the
 * offsets N(X + dx) - N(X) of the legs' rods, from the edge space itself. */
static void es_with_offsets(const lindy_ctc_ref_t *r, lindy_ctc_meas_t *ms, const real dx[4], int mask,
                            lindy_ctc_out_t *out)
{
    const real zero[4] = { 0, 0, 0, 0 };
    real xs[4];
    static lindy_ctc_edges_t shifted;
    CALL_OK(lindy_kin_state(&g_m, ms->x, zero, zero, &g_pk));
    CALL_OK(lindy_ctc_edges_of(&g_m, &g_cam, &g_pk, ms->edge_rod, &g_e, &g_w));
    for (int j = 0; j < 4; j++) xs[j] = ms->x[j] + dx[j];
    CALL_OK(lindy_kin_state(&g_m, xs, zero, zero, &g_pk));
    CALL_OK(lindy_ctc_edges_of(&g_m, &g_cam, &g_pk, ms->edge_rod, &shifted, &g_w));
    ms->edge_legs = mask;
    for (int j = 0; j < LINDY_CTC_NN; j++) ms->edge_off[j] = shifted.n[j] - g_e.n[j];
    assert_int_equal(step(r, ms, out), LINDY_OK);
}

/* The measured edges of sequential acquisition (ctc.h): offsets of every leg that a rigid
 * robot at X + dx would show give, to first order, the torques of ES at the state X + dx
 * (whichever rods stand for the legs): the law regulates the measured edges, not the
 * estimate's. The offset of a leg outside the mask is not read. The print shows why ES on
 * ROI-fitted lines fails on the rig (README, Table 3.5): one contour turned by 5e-4 rad about
 * the middle of its rod, 0.012 px at the ends of a 48 px window, moves the torques as much as
 * a pose error of centimetres. */
static void test_es_sequential_edges(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 23);
    double worst = 0, worst_acc = 0, ratio_min = 1e300;
    init_es();
    for (int trial = 0; trial < 16; trial++) {
        lindy_ctc_ref_t r;
        lindy_ctc_meas_t ms, at;
        lindy_ctc_out_t o0, o1, o2;
        random_state(&rng, &g_m, &r);
        /* a slow state near the reference, so that the pseudo-control is mostly the shift's: the
         * models the two cases take it through (L_n at X or at X + dx) differ by dx / L of what it
         * holds, and the edge velocities (J_N X-dot, at X in one case and X + dx in the other) by
         * Kd / Kp X-dot / L of Kp J_N dx */
        real x[4], xd[4];
        for (int j = 0; j < 4; j++) {
            x[j] = r.x[j] + (real)test_rng_uniform(&rng, -2e-4, 2e-4);
            r.xd[j] *= (real)0.05;
            r.xdd[j] *= (real)0.1;
            xd[j] = r.xd[j];
        }
        measure(x, xd, &ms);
        for (int l = 0; l < 4; l++) ms.edge_rod[l] = (trial >> l) & 1;
        assert_int_equal(step(&r, &ms, &o0), LINDY_OK);
        const real dx[4] = { (real)test_rng_uniform(&rng, -5e-5, 5e-5), (real)test_rng_uniform(&rng, -5e-5, 5e-5),
                             (real)test_rng_uniform(&rng, -5e-5, 5e-5), (real)test_rng_uniform(&rng, -5e-4, 5e-4) };
        es_with_offsets(&r, &ms, dx, 0xF, &o1);
        real xs[4];
        for (int j = 0; j < 4; j++) xs[j] = x[j] + dx[j];
        measure(xs, xd, &at);
        memcpy(at.edge_rod, ms.edge_rod, sizeof at.edge_rod);
        assert_int_equal(step(&r, &at, &o2), LINDY_OK);
        /* the change of the pseudo-control (3.91) and of the commanded pose acceleration; the
         * torques differ besides by the IDM's state, the estimate's in one case and X + dx in
         * the other */
        double w_off[LINDY_CTC_NN], w_at[LINDY_CTC_NN], a_off[4], a_at[4];
        for (int j = 0; j < LINDY_CTC_NN; j++) {
            w_off[j] = (double)o1.omega[j] - (double)o0.omega[j];
            w_at[j] = (double)o2.omega[j] - (double)o0.omega[j];
        }
        for (int j = 0; j < 4; j++) {
            a_off[j] = (double)o1.pose_acc[j] - (double)o0.pose_acc[j];
            a_at[j] = (double)o2.pose_acc[j] - (double)o0.pose_acc[j];
        }
        worst = dmax(worst, test_rel_err(w_off, w_at, LINDY_CTC_NN, 1e-9));
        worst_acc = dmax(worst_acc, test_rel_err(a_off, a_at, 4, 1e-3));
        /* a leg outside the mask: its offset, however wild, changes nothing */
        ms.edge_legs = 0x5;
        for (int j = 6; j < 12; j++) ms.edge_off[j] = 1e3;
        assert_int_equal(step(&r, &ms, &o1), LINDY_OK);
        for (int j = 6; j < 12; j++) ms.edge_off[j] = 0;
        assert_int_equal(step(&r, &ms, &o2), LINDY_OK);
        assert_memory_equal(o1.tau_idm, o2.tau_idm, sizeof o1.tau_idm);
        /* one contour of leg 0 turned by 5e-4 rad about its rod's middle, against 100 um of x */
        const real zero[4] = { 0, 0, 0, 0 };
        CALL_OK(lindy_kin_state(&g_m, x, zero, zero, &g_pk));
        CALL_OK(lindy_ctc_edges_of(&g_m, &g_cam, &g_pk, ms.edge_rod, &g_e, &g_w));
        real a[3], b[3], c[3];
        lindy_rod_points(&g_m, &g_pk, 0, ms.edge_rod[0], a, b);
        for (int i = 0; i < 3; i++) b[i] = (real)0.5 * (a[i] + b[i]);
        lindy_camera_to_camera(&g_cam, b, c);
        const double px = (double)c[0] / (double)c[2], py = (double)c[1] / (double)c[2], ang = 5e-4;
        const real *n = g_e.nc[0];
        const double n0 = cos(ang) * n[0] - sin(ang) * n[1], n1 = sin(ang) * n[0] + cos(ang) * n[1];
        const double n2 = n[2] + n[0] * px + n[1] * py - n0 * px - n1 * py, nn = sqrt(n0 * n0 + n1 * n1 + n2 * n2);
        const real virt[2][3] = { { n[0], n[1], n[2] }, { g_e.nc[1][0], g_e.nc[1][1], g_e.nc[1][2] } };
        const real turned[2][3] = { { (real)(n0 / nn), (real)(n1 / nn), (real)(n2 / nn) }, { virt[1][0], virt[1][1], virt[1][2] } };
        memset(ms.edge_off, 0, sizeof ms.edge_off);
        CALL_OK(lindy_ctc_edge_offset(&g_cam, virt, turned, ms.edge_off));
        ms.edge_legs = 1;
        assert_int_equal(step(&r, &ms, &o1), LINDY_OK);
        const real d100[4] = { (real)1e-4, 0, 0, 0 };
        es_with_offsets(&r, &ms, d100, 0xF, &o2);
        double t_turn = 0, t_100 = 0;
        for (int i = 0; i < 4; i++) {
            t_turn += ((double)o1.tau_idm[i] - (double)o0.tau_idm[i]) * ((double)o1.tau_idm[i] - (double)o0.tau_idm[i]);
            t_100 += ((double)o2.tau_idm[i] - (double)o0.tau_idm[i]) * ((double)o2.tau_idm[i] - (double)o0.tau_idm[i]);
        }
        ratio_min = fmin(ratio_min, sqrt(t_turn / t_100));
    }
    print_message("ES, sequential edges of a shifted pose against the shifted state: omega worst relative %.2e, pose "
                  "acceleration %.2e; one contour turned 5e-4 rad moves the torques at least %.0f times as much as "
                  "100 um\n", worst, worst_acc, ratio_min);
    assert_true(worst < 0.05);
    assert_true(worst_acc < 0.05);
    assert_true(ratio_min > 29); /* the README's figure, 58, within a factor of two */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_es_sequential_edges),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
