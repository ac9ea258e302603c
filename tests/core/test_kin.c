/* Tests of core/kin: IKM, FKM, first- and second-order models, for every
 * robot, against finite differences of the IKM (which shares nothing with
 * the analytic models but the closure equations). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <cmocka.h>

#include "../../core/kin/fkm.h"
#include "../../core/kin/ke_coords.h"
#include "../../core/kin/kin.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

static lindy_model_t g_model;
static lindy_kin_t g_k, g_kp, g_km;
static lindy_la_work_t g_work;

static void load(const lindy_robot_params_t *p)
{
    lindy_model_err_t err;
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(&g_model, p, &err));
    assert_int_equal(rc, LINDY_OK);
}

/* Everything a component's constraint maps X-dot to, read off the IKM. */
static void comp_value(const lindy_model_t *m, const lindy_kin_t *k, int c, double v[3])
{
    const lindy_comp_desc_t *cd = &m->comp[c];
    const lindy_ke_state_t *e = &k->ke[cd->elem];
    for (int r = 0; r < 3; r++) v[r] = 0;
    switch (cd->kind) {
    case LINDY_COMP_DIR:
        for (int r = 0; r < 3; r++) v[r] = cd->elem == m->tool_ke ? k->xe[r] : e->x[r];
        break;
    case LINDY_COMP_LEN: v[0] = e->d; break;
    case LINDY_COMP_ROT: v[0] = e->th; break;
    case LINDY_COMP_POS:
        for (int r = 0; r < 3; r++) v[r] = k->pose[r];
        break;
    }
}

static void ikm_ok(const lindy_real_t *pose, lindy_kin_t *k)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(&g_model, pose, k));
    assert_int_equal(rc, LINDY_OK);
}

/* ||A - B||_F / max(||B||_F, floor) */
static double mat_rel(const double *a, const double *b, int n, double floor)
{
    return test_rel_err(a, b, n, floor);
}

static void test_roundtrip_grid(void **state)
{
    (void)state;
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(test_robots[r]);
        const lindy_model_t *m = &g_model;
        const int n = 5;
        double worst_pos = 0, worst_rot = 0;
        int worst_iter = 0, count = 0;
        for (int i0 = 0; i0 < n; i0++)
            for (int i1 = 0; i1 < n; i1++)
                for (int i2 = 0; i2 < n; i2++)
                    for (int i3 = 0; i3 < n; i3++) {
                        int idx[4] = { i0, i1, i2, i3 };
                        lindy_real_t pose[4], q[LINDY_NQ_MAX], got[4];
                        for (int j = 0; j < 4; j++)
                            pose[j] = m->p.work_min[j] + (m->p.work_max[j] - m->p.work_min[j]) * idx[j] / (n - 1);
                        ikm_ok(pose, &g_k);
                        for (int j = 0; j < m->nleg; j++) q[j] = g_k.q[j];
                        lindy_fkm_info_t info;
                        int rc;
                        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, q, m->p.home, NULL, &g_k, &g_work, got, &info));
                        assert_int_equal(rc, LINDY_OK);
                        double dp = sqrt(pow(got[0] - pose[0], 2) + pow(got[1] - pose[1], 2) + pow(got[2] - pose[2], 2));
                        double dr = fabs((double)got[3] - pose[3]);
                        if (dp > worst_pos) worst_pos = dp;
                        if (dr > worst_rot) worst_rot = dr;
                        if (info.iterations > worst_iter) worst_iter = info.iterations;
                        count++;
                    }
        print_message("%s: IKM/FKM round trip over %d grid poses: max %.3g m, %.3g rad, max %d iterations\n",
                      m->p.name, count, worst_pos, worst_rot, worst_iter);
        assert_true(worst_pos < TOL(1e-10, 2e-5));
        assert_true(worst_rot < TOL(1e-10, 2e-4));
    }
}

/* Every first-order matrix against central differences of the IKM. */
static void check_first_order(const lindy_model_t *m, const lindy_real_t *pose, double *worst)
{
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    const double h = TOL(1e-6, 2e-3);
    int rc;
    ikm_ok(pose, &g_k);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm1(m, zero, &g_k));
    assert_int_equal(rc, LINDY_OK);
    double fd_c[LINDY_MAX_COMP][12], fd_q[LINDY_NQ_MAX * 4], fd_b[LINDY_MAX_LEGS][12], fd_t[24];
    for (int j = 0; j < 4; j++) {
        lindy_real_t pp[4], pm[4];
        for (int i = 0; i < 4; i++) pp[i] = pm[i] = pose[i];
        pp[j] += (lindy_real_t)h;
        pm[j] -= (lindy_real_t)h;
        ikm_ok(pp, &g_kp);
        ikm_ok(pm, &g_km);
        for (int c = 0; c < m->ncomp; c++) {
            double vp[3], vm[3];
            comp_value(m, &g_kp, c, vp);
            comp_value(m, &g_km, c, vm);
            for (int r = 0; r < m->comp[c].dim; r++) fd_c[c][r * 4 + j] = (vp[r] - vm[r]) / (2 * h);
        }
        for (int i = 0; i < m->nleg; i++) {
            fd_q[i * 4 + j] = (g_kp.q[i] - g_km.q[i]) / (2 * h);
            for (int r = 0; r < 3; r++) fd_b[i][r * 4 + j] = (g_kp.b[i][r] - g_km.b[i][r]) / (2 * h);
        }
        for (int r = 0; r < 6; r++) fd_t[r * 4 + j] = (g_kp.pose6[r] - g_km.pose6[r]) / (2 * h);
    }
    double e;
    for (int c = 0; c < m->ncomp; c++) {
        double an[12];
        int nn = m->comp[c].dim * 4;
        for (int i = 0; i < nn; i++) an[i] = g_k.comp[c].m4[i];
        e = mat_rel(fd_c[c], an, nn, 1e-3);
        if (e > worst[0]) worst[0] = e;
    }
    double an_q[16], an_t[24];
    for (int i = 0; i < m->nleg * 4; i++) an_q[i] = g_k.mq[i];
    e = mat_rel(fd_q, an_q, m->nleg * 4, 1e-3);
    if (e > worst[1]) worst[1] = e;
    for (int i = 0; i < m->nleg; i++) {
        double lb4[12];
        for (int r = 0; r < 3; r++)
            for (int j = 0; j < 4; j++) {
                double s = 0;
                for (int l = 0; l < 6; l++) s += g_k.lb6[i][r * 6 + l] * g_k.t64[l * 4 + j];
                lb4[r * 4 + j] = s;
            }
        e = mat_rel(fd_b[i], lb4, 12, 1e-3);
        if (e > worst[2]) worst[2] = e;
    }
    for (int i = 0; i < 24; i++) an_t[i] = g_k.t64[i];
    e = mat_rel(fd_t, an_t, 24, 1e-3);
    if (e > worst[3]) worst[3] = e;
}

static void test_first_order_fd(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 11);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(test_robots[r]);
        double worst[4] = { 0, 0, 0, 0 };
        for (int s = 0; s < 40; s++) {
            lindy_real_t pose[4];
            test_random_pose(&rng, &g_model, 0.05, pose);
            check_first_order(&g_model, pose, worst);
        }
        print_message("%s: first order vs central FD, max rel: M_x/M_d/M_theta %.2g, M_q %.2g, L_B %.2g, 6T4 %.2g\n",
                      g_model.p.name, worst[0], worst[1], worst[2], worst[3]);
        for (int i = 0; i < 4; i++) assert_true(worst[i] <= TOL(1e-6, 2e-2));
    }
}

/* State of the motion X(t) = X0 + V t + A t^2 / 2 at time t. */
static void motion_at(const lindy_real_t *x0, const lindy_real_t *v, const lindy_real_t *a, double t, lindy_real_t *x,
                      lindy_real_t *xd)
{
    for (int j = 0; j < 4; j++) {
        x[j] = (lindy_real_t)(x0[j] + v[j] * t + 0.5 * a[j] * t * t);
        xd[j] = (lindy_real_t)(v[j] + a[j] * t);
    }
}

static void state_at(const lindy_model_t *m, const lindy_real_t *x0, const lindy_real_t *v, const lindy_real_t *a,
                     double t, lindy_kin_t *k)
{
    lindy_real_t x[4], xd[4];
    int rc;
    motion_at(x0, v, a, t, x, xd);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_state(m, x, xd, a, k));
    assert_int_equal(rc, LINDY_OK);
}

static double upd(double w, double e) { return e > w ? e : w; }

/* M-dot against d/dt of M, and every acceleration against d/dt of its velocity. */
static void check_second_order(const lindy_model_t *m, const lindy_real_t *x0, const lindy_real_t *v,
                               const lindy_real_t *a, double *worst)
{
    const double h = TOL(1e-6, 2e-3);
    state_at(m, x0, v, a, 0, &g_k);
    state_at(m, x0, v, a, h, &g_kp);
    state_at(m, x0, v, a, -h, &g_km);
    for (int c = 0; c < m->ncomp; c++) {
        int n4 = m->comp[c].dim * 4, n6 = m->comp[c].dim * 6, dim = m->comp[c].dim, rc;
        double fd[18], an[18];
        lindy_real_t m4d[12];
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_m4_dot(m, &g_k, c, m4d));
        assert_int_equal(rc, LINDY_OK);
        for (int i = 0; i < n4; i++) {
            fd[i] = (g_kp.comp[c].m4[i] - g_km.comp[c].m4[i]) / (2 * h);
            an[i] = m4d[i];
        }
        worst[0] = upd(worst[0], mat_rel(fd, an, n4, 1e-2));
        for (int i = 0; i < n6; i++) {
            fd[i] = (g_kp.comp[c].m6[i] - g_km.comp[c].m6[i]) / (2 * h);
            an[i] = g_k.comp[c].m6d[i];
        }
        worst[1] = upd(worst[1], mat_rel(fd, an, n6, 1e-2));
        for (int i = 0; i < dim; i++) {
            fd[i] = (g_kp.comp[c].u[i] - g_km.comp[c].u[i]) / (2 * h);
            an[i] = g_k.comp[c].ud[i];
        }
        worst[2] = upd(worst[2], mat_rel(fd, an, dim, 1e-2));
    }
    double fq[16], aq[16], fqd[4], aqd[4];
    lindy_real_t mqd[LINDY_NQ_MAX * 4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_mq_dot(m, &g_k, mqd));
    assert_int_equal(rc, LINDY_OK);
    for (int i = 0; i < m->nleg * 4; i++) {
        fq[i] = (g_kp.mq[i] - g_km.mq[i]) / (2 * h);
        aq[i] = mqd[i];
    }
    worst[3] = upd(worst[3], mat_rel(fq, aq, m->nleg * 4, 1e-2));
    for (int i = 0; i < m->nleg; i++) {
        fqd[i] = (g_kp.qd[i] - g_km.qd[i]) / (2 * h);
        aqd[i] = g_k.qdd[i];
    }
    worst[4] = upd(worst[4], mat_rel(fqd, aqd, m->nleg, 1e-2));
    /* element velocities and accelerations of (2.129)-(2.134), (A.45)-(A.52) */
    for (int i = 0; i < m->nke; i++) {
        double fs[3], as[3], fa[3], aa[3], fw[3], aw[3];
        for (int r = 0; r < 3; r++) {
            fs[r] = (g_kp.ke[i].s[r] - g_km.ke[i].s[r]) / (2 * h);
            as[r] = g_k.ke[i].sd[r];
            fa[r] = (g_kp.ke[i].sd[r] - g_km.ke[i].sd[r]) / (2 * h);
            aa[r] = g_k.ke[i].sdd[r];
            fw[r] = (g_kp.ke[i].w[r] - g_km.ke[i].w[r]) / (2 * h);
            aw[r] = g_k.ke[i].wd[r];
        }
        worst[5] = upd(worst[5], mat_rel(fs, as, 3, 1e-2));
        worst[5] = upd(worst[5], mat_rel(fa, aa, 3, 1e-2));
        worst[5] = upd(worst[5], mat_rel(fw, aw, 3, 1e-2));
    }
}

static void test_second_order_fd(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 23);
    /* in float the differences of the planar robots' shorter bars cancel to a few 1e-2 (in double
     * 1e-8): there the double build checks them */
    for (int r = 0; r < TOL(TEST_NROBOTS_ALL, TEST_NROBOTS); r++) {
        load(test_robots[r]);
        double worst[6] = { 0, 0, 0, 0, 0, 0 };
        for (int s = 0; s < 40; s++) {
            lindy_real_t x0[4], v[4], a[4];
            test_random_pose(&rng, &g_model, 0.1, x0);
            test_random_rates(&rng, 2.0, 40.0, v, a);
            check_second_order(&g_model, x0, v, a, worst);
        }
        print_message("%s: second order vs FD along random motions, max rel: M4-dot %.2g, M6-dot %.2g, u-dot %.2g, "
                      "Mq-dot %.2g, q-ddot %.2g, element S-dot/S-ddot/omega-dot %.2g\n",
                      g_model.p.name, worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]);
        for (int i = 0; i < 6; i++) assert_true(worst[i] <= TOL(1e-6, 3e-2));
    }
}

/* The kinematic coordinates are the partial velocities of (2.30) and (2.37):
 * summed against the component velocities u_c they give back the
 * mass-centre and rotational velocities of every element, which the first
 * order model computes separately (and which check_second_order checks
 * against finite differences). */
static void test_coordinates_are_partial_velocities(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 31);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(test_robots[r]);
        double worst = 0;
        int blocks = 0;
        for (int s = 0; s < 20; s++) {
            lindy_real_t x[4], v[4], a[4];
            test_random_pose(&rng, &g_model, 0.1, x);
            test_random_rates(&rng, 2.0, 40.0, v, a);
            state_at(&g_model, x, v, a, 0, &g_k);
            for (int i = 0; i < g_model.nke; i++) {
                lindy_ke_coords_t kc;
                LINDY_ASSERT_NO_ALLOC(lindy_ke_coordinates(&g_model, &g_k, i, &kc));
                assert_true(kc.n >= 1 && kc.n <= LINDY_MAX_KC);
                assert_int_equal(kc.n, lindy_model_ke_blocks(&g_model, i));
                double sd[3] = { 0, 0, 0 }, w[3] = { 0, 0, 0 }, asd[3], aw[3];
                for (int b = 0; b < kc.n; b++) {
                    const int c = kc.comp[b], dim = g_model.comp[c].dim;
                    for (int row = 0; row < 3; row++)
                        for (int col = 0; col < dim; col++) {
                            sd[row] += (double)kc.kv[b][row * dim + col] * g_k.comp[c].u[col];
                            w[row] += (double)kc.kw[b][row * dim + col] * g_k.comp[c].u[col];
                        }
                }
                for (int row = 0; row < 3; row++) {
                    asd[row] = g_k.ke[i].sd[row];
                    aw[row] = g_k.ke[i].w[row];
                }
                worst = upd(worst, mat_rel(sd, asd, 3, 1e-2));
                worst = upd(worst, mat_rel(w, aw, 3, 1e-2));
                blocks += kc.n;
            }
        }
        print_message("%s: kinematic coordinates times u vs S-dot and omega, %d blocks, max rel %.2g\n",
                      g_model.p.name, blocks, worst);
        assert_true(worst <= TOL(1e-12, 1e-5));
    }
}

/* The redundant and the minimal pose give the same state. */
static void test_pose_forms(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 5);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(test_robots[r]);
        for (int s = 0; s < 20; s++) {
            lindy_real_t pose[4], pose6[6], back[4];
            int rc;
            test_random_pose(&rng, &g_model, 0.0, pose);
            LINDY_ASSERT_NO_ALLOC(lindy_pose_6_from_4(&g_model, pose, pose6));
            LINDY_ASSERT_NO_ALLOC(rc = lindy_pose_4_from_6(&g_model, pose6, back));
            assert_int_equal(rc, LINDY_OK);
            for (int j = 0; j < 4; j++) assert_true(fabs((double)back[j] - pose[j]) < TOL(1e-14, 1e-6));
            ikm_ok(pose, &g_k);
            LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm6(&g_model, pose6, &g_kp));
            assert_int_equal(rc, LINDY_OK);
            for (int i = 0; i < g_model.nleg; i++) assert_true(fabs((double)g_k.q[i] - g_kp.q[i]) < TOL(1e-14, 1e-6));
            /* 6T4 has the unit y_e in its last column (3.79) */
            double n = 0;
            for (int i = 3; i < 6; i++) n += (double)g_k.t64[i * 4 + 3] * g_k.t64[i * 4 + 3];
            assert_true(fabs(n - 1) < TOL(1e-14, 1e-6));
        }
        lindy_real_t bad6[6] = { 0, 0, -0.9, 0, 0, 1 }; /* x_e along z_e */
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm6(&g_model, bad6, &g_k));
        assert_int_equal(rc, LINDY_ERR_ARG);
        bad6[3] = 0.5, bad6[5] = 0; /* not unit */
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm6(&g_model, bad6, &g_k));
        assert_int_equal(rc, LINDY_ERR_ARG);
    }
}

#ifndef LINDY_REAL_FLOAT
/* A pose straight below the base where every leg is stretched to within
 * `gap` metres of l_p + l_a: a serial singularity (x_a normal to y_p). */
static void stretched_pose(const lindy_model_t *m, double gap, lindy_real_t pose[4])
{
    const lindy_leg_params_t *l = &m->p.leg[0];
    double bx = l->attach_fix_m[0], by = l->attach_fix_m[1];
    double ye0[2] = { -m->p.xe0[1], m->p.xe0[0] };
    bx += l->attach_rot_m[0] * m->p.xe0[0] + l->attach_rot_m[1] * ye0[0];
    by += l->attach_rot_m[0] * m->p.xe0[1] + l->attach_rot_m[1] * ye0[1];
    double dx = bx - l->base_m[0], dy = by - l->base_m[1], len = l->upper_len_m + l->lower_len_m - gap;
    pose[0] = pose[1] = pose[3] = 0;
    pose[2] = (lindy_real_t)(l->base_m[2] - sqrt(len * len - dx * dx - dy * dy));
}
#endif

/* M4-dot and Mq-dot come from the state of dkm2 only, and check their arguments. */
static void derivatives_need_second_order(const lindy_model_t *m, const lindy_real_t pose[4])
{
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    lindy_real_t m4d[12], mqd[LINDY_NQ_MAX * 4];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, pose, &g_k));
    assert_int_equal(rc, LINDY_OK);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm1(m, zero, &g_k));
    assert_int_equal(rc, LINDY_OK);
    assert_int_equal(lindy_kin_m4_dot(m, &g_k, 0, m4d), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_mq_dot(m, &g_k, mqd), LINDY_ERR_ARG);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm2(m, zero, &g_k));
    assert_int_equal(rc, LINDY_OK);
    assert_int_equal(lindy_kin_m4_dot(m, &g_k, 0, m4d), LINDY_OK);
    assert_int_equal(lindy_kin_m4_dot(m, &g_k, -1, m4d), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_m4_dot(m, &g_k, m->ncomp, m4d), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_m4_dot(NULL, &g_k, 0, m4d), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_m4_dot(m, NULL, 0, m4d), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_m4_dot(m, &g_k, 0, NULL), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_mq_dot(m, &g_k, mqd), LINDY_OK);
    assert_int_equal(lindy_kin_mq_dot(NULL, &g_k, mqd), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_mq_dot(m, NULL, mqd), LINDY_ERR_ARG);
    assert_int_equal(lindy_kin_mq_dot(m, &g_k, NULL), LINDY_ERR_ARG);
}

static void test_error_codes(void **state)
{
    (void)state;
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(test_robots[r]);
        const lindy_model_t *m = &g_model;
        int rc;
        lindy_real_t pose[4] = { 0, 0, m->p.home[2], 0 };
        lindy_real_t nan_pose[4] = { 0, (lindy_real_t)NAN, -0.9, 0 };
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, nan_pose, &g_k));
        assert_int_equal(rc, LINDY_ERR_NONFINITE);
        assert_int_equal(g_k.order, -1);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm1(m, zero, &g_k));
        assert_int_equal(rc, LINDY_ERR_ARG); /* stage order enforced */
        lindy_real_t far[4] = { 0, 0, -2.0, 0 };
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, far, &g_k));
        assert_int_equal(rc, LINDY_ERR_UNREACHABLE);
#ifndef LINDY_REAL_FLOAT /* a float pose cannot be placed within the singular band */
        if (m->p.leg[0].type == LINDY_LEG_RSS) {
            lindy_real_t sing[4];
            stretched_pose(m, 1e-14, sing);
            LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, sing, &g_k));
            assert_int_equal(rc, LINDY_ERR_SINGULAR);
            stretched_pose(m, 1e-3, sing); /* a millimetre inside is fine */
            LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, sing, &g_k));
            assert_int_equal(rc, LINDY_OK);
        }
#endif
        ikm_ok(pose, &g_k);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm2(m, zero, &g_k));
        assert_int_equal(rc, LINDY_ERR_ARG);
        derivatives_need_second_order(m, pose);
        lindy_real_t nan_v[4] = { (lindy_real_t)INFINITY, 0, 0, 0 };
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_dkm1(m, nan_v, &g_k));
        assert_int_equal(rc, LINDY_ERR_NONFINITE);
        assert_int_equal(lindy_kin_ikm(NULL, pose, &g_k), LINDY_ERR_ARG);
        assert_int_equal(lindy_kin_ikm(m, NULL, &g_k), LINDY_ERR_ARG);
    }
}

static void test_fkm_failures(void **state)
{
    (void)state;
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(test_robots[r]);
        const lindy_model_t *m = &g_model;
        lindy_real_t target[4] = { 0.1, -0.08, m->p.work_min[2] + 0.02, 0.3 }, q[LINDY_NQ_MAX], out[4];
        ikm_ok(target, &g_k);
        for (int i = 0; i < m->nleg; i++) q[i] = g_k.q[i];
        lindy_fkm_opts_t o = lindy_fkm_defaults();
        lindy_fkm_info_t info;
        int rc;
        o.max_iter = 1;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, q, m->p.home, &o, &g_k, &g_work, out, &info));
        assert_int_equal(rc, LINDY_ERR_NOT_CONVERGED);
        assert_int_equal(info.iterations, 1);
        assert_true(info.resid_q > o.tol_q);
        lindy_real_t qn[LINDY_NQ_MAX];
        for (int i = 0; i < m->nleg; i++) qn[i] = q[i];
        qn[1] = (lindy_real_t)NAN;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, qn, m->p.home, NULL, &g_k, &g_work, out, &info));
        assert_int_equal(rc, LINDY_ERR_NONFINITE);
        lindy_real_t far[4] = { 0, 0, -2.0, 0 };
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, q, far, NULL, &g_k, &g_work, out, &info));
        assert_int_equal(rc, LINDY_ERR_UNREACHABLE);
        o = lindy_fkm_defaults();
        o.tol_q = 0;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, q, m->p.home, &o, &g_k, &g_work, out, &info));
        assert_int_equal(rc, LINDY_ERR_ARG);
#ifndef LINDY_REAL_FLOAT
        if (m->p.leg[0].type == LINDY_LEG_RSS) {
            lindy_real_t sing[4];
            stretched_pose(m, 1e-14, sing);
            LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, q, sing, NULL, &g_k, &g_work, out, &info));
            assert_int_equal(rc, LINDY_ERR_SINGULAR);
        }
#endif
        /* joint angles no pose closes on: every arm folded straight up */
        lindy_real_t qbad[LINDY_NQ_MAX];
        for (int i = 0; i < m->nleg; i++) qbad[i] = m->p.leg[i].type == LINDY_LEG_RSS ? (lindy_real_t)-1.5 : 0;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, qbad, m->p.home, NULL, &g_k, &g_work, out, &info));
        print_message("%s: FKM of arms folded up: %s after %d iterations\n", m->p.name, lindy_status_name(rc),
                      info.iterations);
        assert_true(rc == LINDY_OK || rc == LINDY_ERR_UNREACHABLE || rc == LINDY_ERR_NOT_CONVERGED ||
                    rc == LINDY_ERR_SINGULAR);
        if (rc == LINDY_OK) {
            /* if it claims success the pose must really close on qbad */
            ikm_ok(out, &g_kp);
            for (int i = 0; i < m->nleg; i++) assert_true(fabs((double)g_kp.q[i] - qbad[i]) < TOL(1e-9, 1e-4));
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_roundtrip_grid),  cmocka_unit_test(test_first_order_fd),
        cmocka_unit_test(test_second_order_fd), cmocka_unit_test(test_pose_forms),
        cmocka_unit_test(test_error_codes),     cmocka_unit_test(test_fkm_failures),
        cmocka_unit_test(test_coordinates_are_partial_velocities),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    if (alloc_count_enabled()) print_message("allocation windows checked: %ld\n", alloc_count_windows());
    return rc;
}
