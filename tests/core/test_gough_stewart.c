/* The Gough-Stewart in the core (thesis A.1): a platform that turns freely,
 * pose [E, R] and twist velocity [E-dot, omega] (3.36), six S-P-S legs
 * (A.19)-(A.22). The kinematics are checked against finite differences of
 * the IKM along motions on SE(3), and the IDM against two laws it is not
 * built from: statics by the virtual work of gravity, and the power balance
 * Gamma^T q-dot = d/dt (T + V) + losses with T and V summed over every body
 * from finite differences of IKM positions. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/dyn/idm.h"
#include "../../core/dyn/regressor.h"
#include "../../core/kin/fkm.h"
#include "../../core/kin/pose_se3.h"
#include "../../core/vision/edge_kin.h"
#include "../../core/vision/vvs_se3.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

static lindy_model_t g_m, g_mutant;
static lindy_kin_t g_k, g_kp, g_km;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;

static void load(lindy_model_t *m, const lindy_robot_params_t *p)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(m, p, NULL));
    assert_int_equal(rc, LINDY_OK);
}

static void cross(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

static double dot(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void matmul(const double a[9], const double b[9], double r[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) r[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
}

/* exp([phi]x) by Rodrigues' formula */
static void rot_exp(const double phi[3], double r[9])
{
    const double th = sqrt(dot(phi, phi));
    const double a = th > 1e-12 ? sin(th) / th : 1, b = th > 1e-12 ? (1 - cos(th)) / (th * th) : 0.5;
    const double k[9] = { 0, -phi[2], phi[1], phi[2], 0, -phi[0], -phi[1], phi[0], 0 };
    double k2[9];
    matmul(k, k, k2);
    for (int i = 0; i < 9; i++) r[i] = (i % 4 == 0 ? 1 : 0) + a * k[i] + b * k2[i];
}

/* A smooth motion on SE(3) about home: E_j = home_j + ea_j sin(w_j t + p_j) and
 * R = Rz(a) Ry(b) Rx(c) with the three angles sinusoids too. */
typedef struct {
    double ea[3], ew[3], ep[3];
    double ra[3], rw[3], rp[3];
} motion_t;

static void sine(double amp, double w, double ph, double t, double v[3])
{
    v[0] = amp * sin(w * t + ph);
    v[1] = amp * w * cos(w * t + ph);
    v[2] = -amp * w * w * sin(w * t + ph);
}

/* E, R (row-major), the twist [E-dot, omega] and its derivative: omega = a' z + b' Rz y + c' Rz Ry x. */
static void motion_eval(const lindy_model_t *m, const motion_t *mo, double t, double e[3], double r[9], double tw[6],
                        double twd[6])
{
    double ang[3][3];
    for (int j = 0; j < 3; j++) {
        double v[3];
        sine(mo->ea[j], mo->ew[j], mo->ep[j], t, v);
        e[j] = m->p.home[j] + v[0];
        tw[j] = v[1];
        twd[j] = v[2];
        sine(mo->ra[j], mo->rw[j], mo->rp[j], t, ang[j]);
    }
    const double ca = cos(ang[0][0]), sa = sin(ang[0][0]), cb = cos(ang[1][0]), sb = sin(ang[1][0]);
    const double cc = cos(ang[2][0]), sc = sin(ang[2][0]);
    const double rz[9] = { ca, -sa, 0, sa, ca, 0, 0, 0, 1 }, ry[9] = { cb, 0, sb, 0, 1, 0, -sb, 0, cb };
    const double rx[9] = { 1, 0, 0, 0, cc, -sc, 0, sc, cc };
    double rzy[9];
    matmul(rz, ry, rzy);
    matmul(rzy, rx, r);
    const double z[3] = { 0, 0, 1 }, u2[3] = { -sa, ca, 0 }, u3[3] = { rzy[0], rzy[3], rzy[6] };
    double w12[3], w[3], t1[3], t2[3];
    for (int i = 0; i < 3; i++) {
        w12[i] = ang[0][1] * z[i] + ang[1][1] * u2[i];
        w[i] = w12[i] + ang[2][1] * u3[i];
    }
    double az[3] = { 0, 0, ang[0][1] };
    cross(az, u2, t1);
    cross(w12, u3, t2);
    for (int i = 0; i < 3; i++) {
        tw[3 + i] = w[i];
        twd[3 + i] = ang[0][2] * z[i] + ang[1][2] * u2[i] + ang[1][1] * t1[i] + ang[2][2] * u3[i] + ang[2][1] * t2[i];
    }
}

static void random_motion(test_rng_t *rng, motion_t *mo)
{
    for (int j = 0; j < 3; j++) {
        mo->ea[j] = test_rng_uniform(rng, 0.01, 0.05);
        mo->ew[j] = 2 * 3.14159265358979323846 * test_rng_uniform(rng, 0.8, 3.0);
        mo->ep[j] = test_rng_uniform(rng, 0, 6.28);
        mo->ra[j] = test_rng_uniform(rng, 0.03, 0.15);
        mo->rw[j] = 2 * 3.14159265358979323846 * test_rng_uniform(rng, 0.8, 3.0);
        mo->rp[j] = test_rng_uniform(rng, 0, 6.28);
    }
}

static int ikm(const lindy_model_t *m, const double e[3], const double r[9], lindy_kin_t *k)
{
    lindy_real_t el[3] = { e[0], e[1], e[2] }, rl[9];
    for (int i = 0; i < 9; i++) rl[i] = r[i];
    return lindy_kin_ikm_se3(m, el, rl, k);
}

static int state_at(const lindy_model_t *m, const double e[3], const double r[9], const double tw[6],
                    const double twd[6], lindy_kin_t *k)
{
    lindy_real_t a[6], b[6];
    for (int i = 0; i < 6; i++) a[i] = tw[i], b[i] = twd[i];
    int rc = ikm(m, e, r, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(m, a, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2_twist(m, b, k);
    return rc;
}

static void test_model_and_refusals(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    assert_int_equal(g_m.nleg, 6);
    assert_int_equal(g_m.npose, 6);
    assert_int_equal(g_m.nke, 13);   /* a cylinder and a piston per leg, and the platform */
    assert_int_equal(g_m.ncomp, 14); /* x_a and the piston's d per leg; E-dot and omega */
    for (int i = 0; i < 6; i++) {
        assert_int_equal(g_m.ke[g_m.leg_ke[i][0]].role, LINDY_ROLE_CYLINDER);
        assert_int_equal(g_m.ke[g_m.leg_ke[i][1]].role, LINDY_ROLE_PISTON);
        assert_int_equal(g_m.ke[g_m.leg_ke[i][1]].comp_x, g_m.ke[g_m.leg_ke[i][0]].comp_x);
        assert_int_equal(g_m.act_force[i], 1);
    }
    const double e[3] = { 0, 0, 0.5 }, id[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    assert_int_equal(ikm(&g_m, e, id, &g_k), LINDY_OK);
    /* the X4 entry points are the four-axis robots' */
    const lindy_real_t x4[4] = { 0, 0, 0.5, 0 };
    assert_int_equal(lindy_kin_ikm(&g_m, x4, &g_k), LINDY_ERR_ARG);
    assert_int_equal(g_k.order, -1);
    /* not a rotation: scaled, and a reflection */
    double bad[9] = { 1.001, 0, 0, 0, 1, 0, 0, 0, 1 };
    assert_int_equal(ikm(&g_m, e, bad, &g_k), LINDY_ERR_ARG);
    const double refl[9] = { 1, 0, 0, 0, 1, 0, 0, 0, -1 };
    assert_int_equal(ikm(&g_m, e, refl, &g_k), LINDY_ERR_ARG);
    bad[0] = NAN;
    assert_int_equal(ikm(&g_m, e, bad, &g_k), LINDY_ERR_NONFINITE);
    /* so low that the piston would have to go into the base: no length closes the legs */
    const double low[3] = { 0, 0, 0.1 };
    assert_int_equal(ikm(&g_m, low, id, &g_k), LINDY_ERR_UNREACHABLE);
    /* a four-axis robot does not take the pose [E, R] */
    lindy_model_t q;
    load(&q, &lindy_params_quattro);
    assert_int_equal(ikm(&q, e, id, &g_k), LINDY_ERR_ARG);
    /* the regressor does not know a free rotation */
    lindy_regr_layout_t lay;
    assert_int_equal(lindy_regr_layout(&g_m, &lay), LINDY_ERR_ARG);
    /* parameter sets init refuses */
    lindy_robot_params_t p = lindy_params_gough_stewart;
    lindy_model_err_t err;
    p.pose_mask = 0x7u;
    assert_int_equal(lindy_model_init(&q, &p, &err), LINDY_ERR_ARG);
    p = lindy_params_gough_stewart;
    p.nnacelle = 1;
    assert_int_equal(lindy_model_init(&q, &p, &err), LINDY_ERR_ARG);
    p = lindy_params_gough_stewart;
    p.leg[2].q_max_rad = 0.8; /* longer than cylinder and piston together */
    assert_int_equal(lindy_model_init(&q, &p, &err), LINDY_ERR_ARG);
    assert_int_equal(err.leg, 2);
    p = lindy_params_gough_stewart;
    p.free_rotation = 0; /* six S-P-S legs without the free rotation */
    assert_int_equal(lindy_model_init(&q, &p, &err), LINDY_ERR_ARG);
    p = lindy_params_quattro;
    p.leg[0].attach_rot_m[2] = 0.01; /* a part along z_e needs a free rotation */
    assert_int_equal(lindy_model_init(&q, &p, &err), LINDY_ERR_ARG);
}

/* At home every leg is |E + b_i - A_i| long, from the parameter set alone. */
static void test_home(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    const double e[3] = { 0, 0, 0.5 }, id[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    assert_int_equal(ikm(&g_m, e, id, &g_k), LINDY_OK);
    for (int i = 0; i < 6; i++) {
        const lindy_leg_params_t *l = &g_m.p.leg[i];
        double d[3];
        for (int r = 0; r < 3; r++) d[r] = e[r] + l->attach_rot_m[r] - l->base_m[r];
        assert_true(fabs(g_k.q[i] - sqrt(dot(d, d))) < 1e-12);
        assert_true(fabs(g_k.q[i] - 0.56620) < 1e-4);
        assert_true(g_k.q[i] > l->q_min_rad && g_k.q[i] < l->q_max_rad);
    }
}

/* The pose moved along a constant twist derivative for time t: E + v t + a t^2 / 2 and
 * exp([w t + w-dot t^2 / 2]x) R, whose rate and its derivative at 0 are the twist's. */
static void displaced(const double e[3], const double r[9], const double tw[6], const double twd[6], double t,
                      double eo[3], double ro[9])
{
    double phi[3], d[9];
    for (int j = 0; j < 3; j++) {
        eo[j] = e[j] + tw[j] * t + 0.5 * twd[j] * t * t;
        phi[j] = tw[3 + j] * t + 0.5 * twd[3 + j] * t * t;
    }
    rot_exp(phi, d);
    matmul(d, r, ro);
}

static void test_dkm_finite_differences(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    test_rng_t rng;
    test_rng_seed(&rng, 11);
    double worst1 = 0, worst2 = 0, worst_x = 0, worst_s = 0;
    for (int s = 0; s < 200; s++) {
        double e[3], r[9], tw[6], twd[6], phi[3];
        for (int j = 0; j < 3; j++) {
            e[j] = g_m.p.home[j] + test_rng_uniform(&rng, -0.06, 0.06);
            phi[j] = test_rng_uniform(&rng, -0.2, 0.2);
        }
        rot_exp(phi, r);
        for (int j = 0; j < 6; j++) {
            tw[j] = test_rng_uniform(&rng, -1, 1);
            twd[j] = test_rng_uniform(&rng, -20, 20);
        }
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = state_at(&g_m, e, r, tw, twd, &g_k));
        assert_int_equal(rc, LINDY_OK);
        const double h1 = 1e-6, h2 = 1e-4;
        double ep[3], rp[9], em[3], rm[9];
        displaced(e, r, tw, twd, h1, ep, rp);
        displaced(e, r, tw, twd, -h1, em, rm);
        assert_int_equal(ikm(&g_m, ep, rp, &g_kp), LINDY_OK);
        assert_int_equal(ikm(&g_m, em, rm, &g_km), LINDY_OK);
        for (int i = 0; i < 6; i++) worst1 = fmax(worst1, fabs((g_kp.q[i] - g_km.q[i]) / (2 * h1) - g_k.qd[i]));
        for (int i = 0; i < g_m.nke; i++)
            for (int c = 0; c < 3; c++) {
                worst_x = fmax(worst_x, fabs((g_kp.ke[i].x[c] - g_km.ke[i].x[c]) / (2 * h1) - g_k.ke[i].xd[c]));
                worst_s = fmax(worst_s, fabs((g_kp.ke[i].s[c] - g_km.ke[i].s[c]) / (2 * h1) - g_k.ke[i].sd[c]));
            }
        displaced(e, r, tw, twd, h2, ep, rp);
        displaced(e, r, tw, twd, -h2, em, rm);
        assert_int_equal(ikm(&g_m, ep, rp, &g_kp), LINDY_OK);
        assert_int_equal(ikm(&g_m, em, rm, &g_km), LINDY_OK);
        for (int i = 0; i < 6; i++)
            worst2 = fmax(worst2, fabs((g_kp.q[i] - 2 * g_k.q[i] + g_km.q[i]) / (h2 * h2) - g_k.qdd[i]));
    }
    print_message("gough_stewart: q-dot vs differences %.3g m/s, x-dot %.3g 1/s, S-dot %.3g m/s, q-ddot %.3g m/s^2\n",
                  worst1, worst_x, worst_s, worst2);
    /* central differences: h^2 |q'''| / 6 and eps / h: about 1e-9 at h = 1e-6, 1e-6 for the second */
    assert_true(worst1 < 1e-7);
    assert_true(worst_x < 1e-7);
    assert_true(worst_s < 1e-7);
    assert_true(worst2 < 1e-4);
}

/* V = -sum m g^T S over every body, positions from the IKM only. */
static double potential(const lindy_model_t *m, const double e[3], const double r[9])
{
    assert_int_equal(ikm(m, e, r, &g_kp), LINDY_OK);
    double v = 0;
    for (int i = 0; i < m->nke; i++)
        for (int c = 0; c < 3; c++) v -= (double)m->ke[i].mass * m->p.gravity[c] * g_kp.ke[i].s[c];
    return v;
}

/* At rest the actuators hold the weight: Mq^T Gamma = dV/dzeta, each twist direction's
 * derivative of V by central differences of the displaced pose. */
static void test_statics(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    test_rng_t rng;
    test_rng_seed(&rng, 5);
    double worst = 0, scale = 0;
    for (int s = 0; s < 25; s++) {
        double e[3], r[9], phi[3], zero[6] = { 0, 0, 0, 0, 0, 0 };
        for (int j = 0; j < 3; j++) {
            e[j] = g_m.p.home[j] + test_rng_uniform(&rng, -0.06, 0.06);
            phi[j] = test_rng_uniform(&rng, -0.2, 0.2);
        }
        rot_exp(phi, r);
        assert_int_equal(state_at(&g_m, e, r, zero, zero, &g_k), LINDY_OK);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(&g_m, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_OK);
        for (int j = 0; j < 6; j++) {
            double work = 0, tw[6] = { 0, 0, 0, 0, 0, 0 }, ep[3], rp[9], em[3], rm[9];
            const double h = 1e-5;
            for (int i = 0; i < 6; i++) work += g_idm.tau[i] * g_k.mq6[i * 6 + j];
            tw[j] = 1;
            displaced(e, r, tw, zero, h, ep, rp);
            displaced(e, r, tw, zero, -h, em, rm);
            const double dv = (potential(&g_m, ep, rp) - potential(&g_m, em, rm)) / (2 * h);
            worst = fmax(worst, fabs(work - dv));
            scale = fmax(scale, fabs(dv));
        }
    }
    print_message("gough_stewart: statics |Mq^T Gamma - dV/dzeta| max %.3g (largest %.3g N or Nm)\n", worst, scale);
    assert_true(scale > 10); /* the weight is there: about 6 kg platform and 11 kg of legs */
    assert_true(worst < 1e-6 * scale);
}

static double joint_loss(const lindy_friction_params_t *f, double n2, double band)
{
    return f->viscous * n2 + f->coulomb * n2 / sqrt(n2 + band * band);
}

/* T + V of model m on the motion at time t, and the power its joints dissipate, from
 * velocities by central differences of IKM positions and directions; the platform's omega
 * from the difference of R: R-dot R^T = [omega]x. */
static double energy(const lindy_model_t *m, const motion_t *mo, double t, double *diss)
{
    const double hv = 1e-6, band = m->p.coulomb_band_radps;
    double e[3], r[9], ep[3], rp[9], em[3], rm[9], tw[6], twd[6];
    motion_eval(m, mo, t, e, r, tw, twd);
    motion_eval(m, mo, t + hv, ep, rp, tw, twd);
    motion_eval(m, mo, t - hv, em, rm, tw, twd);
    assert_int_equal(ikm(m, e, r, &g_k), LINDY_OK);
    assert_int_equal(ikm(m, ep, rp, &g_kp), LINDY_OK);
    assert_int_equal(ikm(m, em, rm, &g_km), LINDY_OK);
    double rd[9], rt[9], w[9], om[LINDY_MAX_KE][3];
    for (int i = 0; i < 9; i++) rd[i] = (rp[i] - rm[i]) / (2 * hv);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) rt[i * 3 + j] = r[j * 3 + i];
    matmul(rd, rt, w);
    double sum = 0, loss = 0;
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        const lindy_ke_state_t *s = &g_k.ke[i];
        double sd[3], xd[3], x[3] = { s->x[0], s->x[1], s->x[2] };
        for (int c = 0; c < 3; c++) {
            sd[c] = (g_kp.ke[i].s[c] - g_km.ke[i].s[c]) / (2 * hv);
            xd[c] = (g_kp.ke[i].x[c] - g_km.ke[i].x[c]) / (2 * hv);
        }
        if (kd->role == LINDY_ROLE_TOOL) {
            om[i][0] = w[7], om[i][1] = w[2], om[i][2] = w[3];
        } else {
            cross(x, xd, om[i]); /* (A.4): the legs' spin about their axis is not a motion */
        }
        const lindy_real_t *ax[3] = { s->x, s->y, s->z };
        double rot = 0;
        for (int k = 0; k < 3; k++) {
            double a[3] = { ax[k][0], ax[k][1], ax[k][2] }, c = dot(om[i], a);
            rot += kd->inertia[k] * c * c;
        }
        sum += 0.5 * kd->mass * dot(sd, sd) + 0.5 * rot;
        for (int c = 0; c < 3; c++) sum -= kd->mass * m->p.gravity[c] * s->s[c];
    }
    for (int i = 0; i < m->nleg; i++) {
        const lindy_leg_params_t *l = &m->p.leg[i];
        const double qd = (g_kp.q[i] - g_km.q[i]) / (2 * hv);
        sum += 0.5 * m->act_inertia[i] * qd * qd;
        loss += joint_loss(&l->act.friction, qd * qd, band);
        const int ec = m->leg_ke[i][0], epi = m->leg_ke[i][1];
        loss += joint_loss(&l->elbow, dot(om[ec], om[ec]), band); /* (A.34) */
        double dw[3];
        for (int c = 0; c < 3; c++) dw[c] = om[epi][c] - om[m->tool_ke][c];
        loss += joint_loss(&l->wrist, dot(dw, dw), band); /* (A.35) */
    }
    if (diss) *diss = loss;
    return sum;
}

static double power_residual(const lindy_model_t *m, const lindy_model_t *idm_model, const motion_t *mo, int n,
                             double *pscale)
{
    const double ht = 1e-4;
    double worst = 0, scale = 0;
    for (int s = 0; s < n; s++) {
        double t = 0.05 + 0.0137 * s, diss, e[3], r[9], tw[6], twd[6];
        motion_eval(m, mo, t, e, r, tw, twd);
        assert_int_equal(state_at(idm_model, e, r, tw, twd, &g_k), LINDY_OK);
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(idm_model, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_OK);
        double pin = 0;
        for (int i = 0; i < m->nleg; i++) pin += g_idm.tau[i] * g_k.qd[i];
        const double de = (energy(m, mo, t + ht, NULL) - energy(m, mo, t - ht, NULL)) / (2 * ht);
        energy(m, mo, t, &diss);
        worst = fmax(worst, fabs(pin - de - diss));
        scale = fmax(scale, fmax(fabs(pin), fabs(de)));
    }
    *pscale = scale;
    return worst;
}

/* The shipped set's ball joints are frictionless (params_gough_stewart.c); these checks give
 * them friction so that the IDM's passive-joint terms (A.34)-(A.35) are exercised too. */
static void with_ball_friction(lindy_robot_params_t *p)
{
    *p = lindy_params_gough_stewart;
    for (int i = 0; i < p->nleg; i++) {
        p->leg[i].elbow = (lindy_friction_params_t){ 0.05, 0.02 };
        p->leg[i].wrist = (lindy_friction_params_t){ 0.03, 0.01 };
    }
}

/* As in test_idm: differences in time of 1e-4 s leave ~1e-6 of the peak power. */
#define POWER_REL_TOL 1e-5

static void test_power_balance(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 17);
    lindy_robot_params_t fr;
    with_ball_friction(&fr);
    const lindy_robot_params_t *sets[2] = { &lindy_params_gough_stewart, &fr };
    for (int k = 0; k < 2; k++) {
        load(&g_m, sets[k]);
        for (int wv = 0; wv < 3; wv++) {
            motion_t mo;
            random_motion(&rng, &mo);
            double scale, res = power_residual(&g_m, &g_m, &mo, 25, &scale);
            print_message("gough_stewart%s motion %d: power balance residual %.3g W of peak %.3g W (rel %.2g)\n",
                          k ? " with ball-joint friction" : "", wv, res, scale, res / scale);
            assert_true(scale > 10);
            assert_true(res <= POWER_REL_TOL * scale);
        }
    }
}

static void test_power_balance_detects_errors(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 23);
    lindy_robot_params_t fr;
    with_ball_friction(&fr);
    load(&g_m, &fr);
    motion_t mo;
    random_motion(&rng, &mo);
    for (int mut = 0; mut < 5; mut++) {
        g_mutant = g_m;
        const char *what = "";
        switch (mut) {
        case 0:
            g_mutant.ke[g_mutant.leg_ke[3][1]].mass = 0;
            what = "the mass of piston 4";
            break;
        case 1:
            g_mutant.ke[g_mutant.tool_ke].inertia[0] = 0;
            what = "the platform's moment about x_e";
            break;
        case 2:
            g_mutant.p.leg[1].wrist = (lindy_friction_params_t){ 0, 0 };
            what = "the platform joint friction of leg 2";
            break;
        case 3:
            g_mutant.p.leg[4].elbow = (lindy_friction_params_t){ 0, 0 };
            what = "the base joint friction of leg 5";
            break;
        case 4:
            g_mutant.act_inertia[0] = 0;
            what = "the rotor inertia of motor 1";
            break;
        }
        double scale, res = power_residual(&g_m, &g_mutant, &mo, 25, &scale);
        print_message("gough_stewart without %s: residual %.3g W (tolerance %.3g W)\n", what, res,
                      POWER_REL_TOL * scale);
        assert_true(res > 3 * POWER_REL_TOL * scale);
    }
}

/* The exponential map: a turn by |phi| about phi, its inverse, the two branches of the series
 * meeting, and the distance of two orientations. */
static void test_se3_exp(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 29);
    double worst = 0;
    for (int s = 0; s < 100; s++) {
        lindy_real_t phi[3], r0[9], e0[3] = { 0.1, -0.2, 0.5 }, tw[6], e1[3], r1[9], e2[3], r2[9];
        for (int j = 0; j < 3; j++) phi[j] = test_rng_uniform(&rng, -1, 1);
        lindy_se3_rot_exp(phi, r0);
        for (int j = 0; j < 6; j++) tw[j] = test_rng_uniform(&rng, -2, 2);
        const double t = 0.3, wn = sqrt(tw[3] * tw[3] + tw[4] * tw[4] + tw[5] * tw[5]);
        lindy_se3_advance(e0, r0, tw, NULL, t, e1, r1);
        /* the turn is |omega| t, E moves with E-dot alone (about itself, not about O) */
        worst = fmax(worst, fabs(lindy_se3_rot_dist(r1, r0) - wn * t));
        for (int j = 0; j < 3; j++) worst = fmax(worst, fabs(e1[j] - e0[j] - t * tw[j]));
        /* R stays a rotation, and back along the same twist is where it started */
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++) {
                double d = 0;
                for (int k = 0; k < 3; k++) d += r1[k * 3 + i] * r1[k * 3 + j];
                worst = fmax(worst, fabs(d - (i == j)));
            }
        lindy_se3_advance(e1, r1, tw, NULL, -t, e2, r2);
        worst = fmax(worst, lindy_se3_rot_dist(r2, r0));
        /* the constant-acceleration form (3.45): T omega + T^2/2 omega-dot */
        lindy_real_t twd[6], tw2[6];
        for (int j = 0; j < 6; j++) twd[j] = test_rng_uniform(&rng, -5, 5);
        for (int j = 0; j < 6; j++) tw2[j] = tw[j] + 0.5 * t * twd[j];
        lindy_se3_advance(e0, r0, tw, twd, t, e1, r1);
        lindy_se3_advance(e0, r0, tw2, NULL, t, e2, r2);
        worst = fmax(worst, lindy_se3_rot_dist(r1, r2));
        for (int j = 0; j < 3; j++) worst = fmax(worst, fabs(e1[j] - e2[j]));
    }
    /* the log is the exp's inverse, for turns up to pi and on the near-pi branch, where the
     * skew part vanishes and the axis comes from the symmetric one */
    double worst_log = 0, worst_pi = 0;
    for (int s = 0; s < 200; s++) {
        lindy_real_t phi[3], r0[9], d[9], r1[9], back[3];
        for (int j = 0; j < 3; j++) phi[j] = test_rng_uniform(&rng, -1, 1);
        lindy_se3_rot_exp(phi, r0);
        for (int j = 0; j < 3; j++) phi[j] = test_rng_uniform(&rng, -1, 1);
        const double n = sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]);
        const double ang = s < 20 ? 3.14159265358979 - 1e-9 * s : s < 40 ? 1e-9 * s : 3.1 * (s - 40) / 160.0;
        for (int j = 0; j < 3; j++) phi[j] *= ang / n;
        lindy_se3_rot_exp(phi, d);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                r1[a * 3 + b] = 0;
                for (int c = 0; c < 3; c++) r1[a * 3 + b] += d[a * 3 + c] * r0[c * 3 + b];
            }
        lindy_se3_rot_log(r1, r0, back);
        for (int j = 0; j < 3; j++) {
            if (s < 20) worst_pi = fmax(worst_pi, fabs(back[j] - phi[j]));
            else worst_log = fmax(worst_log, fabs(back[j] - phi[j]));
        }
    }
    print_message("gough_stewart: log of exp worst error %.3g rad, within 2e-8 of pi %.3g rad\n", worst_log, worst_pi);
    assert_true(worst_log < 1.5e-14); /* 6.7e-15 measured */
    assert_true(worst_pi < 5e-8); /* near pi the axis comes from M + I, as good as sqrt(eps): 2.1e-8 measured */

    /* the series below 1e-4 rad and the closed form above agree */
    lindy_real_t pa[3] = { 0.99e-4, 0, 0 }, pb[3] = { 1.01e-4, 0, 0 }, ra[9], rb[9];
    lindy_se3_rot_exp(pa, ra);
    lindy_se3_rot_exp(pb, rb);
    assert_true(fabs(lindy_se3_rot_dist(ra, rb) - 0.02e-4) < 1e-15);
    assert_true(fabs(ra[8 - 1] - sin(0.99e-4)) < 1e-16); /* R[2][1] = sin of the turn about x */
    print_message("gough_stewart: exponential map worst error %.3g\n", worst);
    assert_true(worst < 1e-13);
}

/* The FKM from home finds the poses the IKM was given, about all three axes. */
static void test_fkm_round_trip(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    test_rng_t rng;
    test_rng_seed(&rng, 31);
    const lindy_real_t home_e[3] = { 0, 0, 0.5 }, id[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    double worst_e = 0, worst_r = 0;
    int worst_it = 0;
    for (int s = 0; s < 625; s++) {
        double e[3], r[9], phi[3];
        for (int j = 0; j < 3; j++) {
            e[j] = g_m.p.home[j] + test_rng_uniform(&rng, -0.08, 0.08);
            phi[j] = test_rng_uniform(&rng, -0.25, 0.25);
        }
        rot_exp(phi, r);
        assert_int_equal(ikm(&g_m, e, r, &g_kp), LINDY_OK);
        lindy_real_t q[LINDY_NQ_MAX], eo[3], ro[9], rl[9];
        for (int i = 0; i < 6; i++) q[i] = g_kp.q[i];
        lindy_fkm_info_t info;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm_se3(&g_m, q, home_e, id, NULL, &g_k, &g_work, eo, ro, &info));
        assert_int_equal(rc, LINDY_OK);
        for (int i = 0; i < 9; i++) rl[i] = r[i];
        for (int j = 0; j < 3; j++) worst_e = fmax(worst_e, fabs(eo[j] - e[j]));
        worst_r = fmax(worst_r, lindy_se3_rot_dist(ro, rl));
        if (info.iterations > worst_it) worst_it = info.iterations;
    }
    print_message("gough_stewart: FKM round trip over 625 poses: E %.3g m, R %.3g rad, at most %d iterations\n",
                  worst_e, worst_r, worst_it);
    assert_true(worst_e < 1e-10);
    assert_true(worst_r < 1e-10);
    /* up to 0.43 rad from home in steps clipped at 0.05 rad, then quadratic: 11 measured */
    assert_true(worst_it <= 14);
    /* refusals: a model without the free rotation, a non-finite length, lengths no pose has */
    lindy_real_t q[LINDY_NQ_MAX] = { 0.57, 0.57, 0.57, 0.57, 0.57, 0.57 }, eo[3], ro[9];
    lindy_model_t qm;
    load(&qm, &lindy_params_quattro);
    assert_int_equal(lindy_fkm_se3(&qm, q, home_e, id, NULL, &g_k, &g_work, eo, ro, NULL), LINDY_ERR_ARG);
    q[2] = NAN;
    assert_int_equal(lindy_fkm_se3(&g_m, q, home_e, id, NULL, &g_k, &g_work, eo, ro, NULL), LINDY_ERR_NONFINITE);
    q[2] = 5.0;
    int rc = lindy_fkm_se3(&g_m, q, home_e, id, NULL, &g_k, &g_work, eo, ro, NULL);
    assert_true(rc != LINDY_OK);
    assert_int_equal(g_k.order == -1 || rc == LINDY_ERR_NOT_CONVERGED, 1);
}

/* Contour points a camera would find on the pistons of the pose [e, r]: 24 per side, spread over
 * the image of the piston and moved onto its true edge line, plus Gaussian noise of sigma_px. */
static lindy_camera_t g_cam;
static lindy_edge_result_t g_fits[LINDY_MAX_LEGS];

static void synthetic_fits(const lindy_model_t *m, const double e[3], const double r[9], double sigma_px, test_rng_t *rng)
{
    assert_int_equal(ikm(m, e, r, &g_kp), LINDY_OK);
    memset(g_fits, 0, sizeof g_fits);
    for (int i = 0; i < m->nleg; i++) {
        const lindy_ke_state_t *pi = &g_kp.ke[m->leg_ke[i][1]];
        lindy_real_t xc[3], bc[3], n[2][3];
        lindy_camera_dir_to_camera(&g_cam, pi->x, xc);
        lindy_camera_to_camera(&g_cam, g_kp.b[i], bc);
        assert_int_equal(lindy_edge_normals(xc, bc, m->p.leg[i].rod_radius_m, n), LINDY_OK);
        for (int sd = 0; sd < 2; sd++) {
            lindy_edge_side_t *side = &g_fits[i].side[sd];
            side->found = 1;
            side->npoints = 24;
            for (int j = 0; j < 24; j++) {
                /* a point of the axis between B_i and the piston's inner end, onto the edge line */
                const double f = (j + 0.5) / 24 * m->p.leg[i].lower_len_m;
                double c[3], q[3];
                for (int a = 0; a < 3; a++) c[a] = bc[a] - f * xc[a];
                q[0] = c[0] / c[2], q[1] = c[1] / c[2], q[2] = 1;
                const double d = (n[sd][0] * q[0] + n[sd][1] * q[1] + n[sd][2]) / (n[sd][0] * n[sd][0] + n[sd][1] * n[sd][1]);
                side->xy[j][0] = q[0] - d * n[sd][0] + sigma_px / g_cam.p.fx * test_rng_gauss(rng);
                side->xy[j][1] = q[1] - d * n[sd][1] + sigma_px / g_cam.p.fy * test_rng_gauss(rng);
                side->weight[j] = 1;
            }
            side->ninliers = 24;
        }
    }
}

/* From 1 cm and 0.05 rad off, the steps converge on the pose the edges show; with 0.2 px of
 * noise on every point they stop near it. */
static void test_vvs_se3(void **state)
{
    (void)state;
    load(&g_m, &lindy_params_gough_stewart);
    assert_int_equal(lindy_camera_init(&g_cam, &g_m.p.camera), LINDY_OK);
    test_rng_t rng;
    test_rng_seed(&rng, 37);
    static lindy_vvs_se3_work_t w;
    const lindy_vvs_se3_opts_t o = { 1, 1e-6 };
    double worst_e = 0, worst_r = 0, noisy_e = 0, noisy_r = 0, first_resid = 0, last_resid = 0;
    for (int s = 0; s < 20; s++) {
        double et[3], rt[9], phi[3];
        for (int j = 0; j < 3; j++) {
            et[j] = g_m.p.home[j] + test_rng_uniform(&rng, -0.05, 0.05);
            phi[j] = test_rng_uniform(&rng, -0.15, 0.15);
        }
        rot_exp(phi, rt);
        lindy_real_t rtl[9];
        for (int i = 0; i < 9; i++) rtl[i] = rt[i];
        for (int noisy = 0; noisy < 2; noisy++) {
            synthetic_fits(&g_m, et, rt, noisy ? 0.2 : 0, &rng);
            lindy_real_t e[3], r[9], dphi[3], dr[9];
            for (int j = 0; j < 3; j++) {
                e[j] = et[j] + (j == 0 ? 0.01 : -0.005);
                dphi[j] = j == 2 ? 0.05 : 0.02;
            }
            lindy_se3_rot_exp(dphi, dr);
            for (int a = 0; a < 3; a++)
                for (int b = 0; b < 3; b++) {
                    r[a * 3 + b] = 0;
                    for (int c = 0; c < 3; c++) r[a * 3 + b] += dr[a * 3 + c] * rtl[c * 3 + b];
                }
            lindy_vvs_se3_info_t info;
            for (int it = 0; it < 8; it++) {
                int rc;
                LINDY_ASSERT_NO_ALLOC(rc = lindy_vvs_se3_step(&g_m, &g_cam, g_fits, &o, &g_k, &w, e, r, &info));
                assert_int_equal(rc, LINDY_OK);
                assert_int_equal(info.nrows, 36);
                if (!noisy && s == 0 && it == 0) first_resid = info.resid;
                if (!noisy && s == 0) last_resid = info.resid;
            }
            double de = 0;
            for (int j = 0; j < 3; j++) de = fmax(de, fabs(e[j] - et[j]));
            const double dra = lindy_se3_rot_dist(r, rtl);
            if (noisy) noisy_e = fmax(noisy_e, de), noisy_r = fmax(noisy_r, dra);
            else worst_e = fmax(worst_e, de), worst_r = fmax(worst_r, dra);
        }
    }
    print_message("gough_stewart VVS on SE(3), 8 steps from 1.1 cm / 0.06 rad: E %.3g m, R %.3g rad (residual %.3g -> "
                  "%.3g); with 0.2 px noise: E %.3g m, R %.3g rad\n",
                  worst_e, worst_r, first_resid, last_resid, noisy_e, noisy_r);
    assert_true(worst_e < 1e-9);
    assert_true(worst_r < 1e-9);
    assert_true(first_resid > 1e3 * last_resid);
    /* one image of 24 points per side, 0.2 px on each: 0.15 mm and 2.2e-3 rad measured with the
     * camera below the base; from above the platform, where the pistons lie almost along the
     * camera's rays, it was 0.9 mm and 0.014 rad */
    assert_true(noisy_e < 3e-4);
    assert_true(noisy_r < 4.5e-3);
    /* refusals: a four-axis robot, too few rows, bad options */
    lindy_real_t e[3] = { 0, 0, 0.5 }, r[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    lindy_model_t qm;
    load(&qm, &lindy_params_quattro);
    assert_int_equal(lindy_vvs_se3_step(&qm, &g_cam, g_fits, &o, &g_k, &w, e, r, NULL), LINDY_ERR_ARG);
    const lindy_vvs_se3_opts_t bad = { 0, 1e-6 };
    assert_int_equal(lindy_vvs_se3_step(&g_m, &g_cam, g_fits, &bad, &g_k, &w, e, r, NULL), LINDY_ERR_ARG);
    for (int i = 0; i < 6; i++) g_fits[i].side[0].found = g_fits[i].side[1].found = i == 3;
    g_fits[3].side[1].found = 0;
    assert_int_equal(lindy_vvs_se3_step(&g_m, &g_cam, g_fits, &o, &g_k, &w, e, r, NULL), LINDY_ERR_RANK);
    assert_true(e[2] == 0.5 && r[0] == 1); /* the pose is left where it was */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_model_and_refusals),
        cmocka_unit_test(test_home),
        cmocka_unit_test(test_dkm_finite_differences),
        cmocka_unit_test(test_statics),
        cmocka_unit_test(test_power_balance),
        cmocka_unit_test(test_power_balance_detects_errors),
        cmocka_unit_test(test_se3_exp),
        cmocka_unit_test(test_fkm_round_trip),
        cmocka_unit_test(test_vvs_se3),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
