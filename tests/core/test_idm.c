/* Tests of the linear IDM (core/dyn) against two laws that do not share its
 * construction: statics by the virtual work of gravity through the FKM, and
 * the power balance Gamma^T q-dot = d/dt (T + V) + dissipated power along
 * smooth trajectories, with T and V summed over every body from finite
 * differences of IKM positions. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/dyn/idm.h"
#include "../../core/kin/fkm.h"
#include "../../core/kin/ke_coords.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

static lindy_model_t g_model;
static lindy_kin_t g_k, g_kp, g_km;
static lindy_idm_t g_idm;
static lindy_la_work_t g_work;

static void load(lindy_model_t *m, const lindy_robot_params_t *p)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(m, p, NULL));
    assert_int_equal(rc, LINDY_OK);
}

static int idm_at(const lindy_model_t *m, const lindy_real_t *x, const lindy_real_t *xd, const lindy_real_t *xdd)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_state(m, x, xd, xdd, &g_k));
    assert_int_equal(rc, LINDY_OK);
    LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(m, &g_k, &g_idm, &g_work));
    return rc;
}

/* V = -sum m g^T S over every body, positions from the IKM only. */
static double potential(const lindy_model_t *m, const lindy_real_t *pose)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, pose, &g_kp));
    assert_int_equal(rc, LINDY_OK);
    double v = 0;
    for (int i = 0; i < m->nke; i++)
        for (int r = 0; r < 3; r++) v -= (double)m->ke[i].mass * m->p.gravity[r] * g_kp.ke[i].s[r];
    return v;
}

/* dV/dq_j by central differences, each perturbed q mapped back to a pose by the FKM. */
static void potential_gradient(const lindy_model_t *m, const lindy_real_t *pose, const lindy_real_t *q, double h,
                               double g[LINDY_NQ_MAX])
{
    for (int j = 0; j < m->nleg; j++) {
        lindy_real_t qp[LINDY_NQ_MAX], qm[LINDY_NQ_MAX], xp[4], xm[4];
        for (int i = 0; i < m->nleg; i++) qp[i] = qm[i] = q[i];
        qp[j] += (lindy_real_t)h;
        qm[j] -= (lindy_real_t)h;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, qp, pose, NULL, &g_km, &g_work, xp, NULL));
        assert_int_equal(rc, LINDY_OK);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_fkm(m, qm, pose, NULL, &g_km, &g_work, xm, NULL));
        assert_int_equal(rc, LINDY_OK);
        g[j] = (potential(m, xp) - potential(m, xm)) / (2 * h);
    }
}

static double statics_error(const lindy_model_t *m, test_rng_t *rng, int n, double *tau_scale)
{
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    double worst = 0, scale = 0;
    for (int s = 0; s < n; s++) {
        lindy_real_t pose[4], q[LINDY_NQ_MAX];
        test_random_pose(rng, m, 0.05, pose);
        assert_int_equal(idm_at(m, pose, zero, zero), LINDY_OK);
        for (int i = 0; i < m->nleg; i++) q[i] = g_k.q[i];
        lindy_real_t tau[LINDY_NQ_MAX];
        memcpy(tau, g_idm.tau, sizeof tau);
        double g[LINDY_NQ_MAX];
        potential_gradient(m, pose, q, TOL(1e-5, 2e-3), g);
        for (int i = 0; i < m->nleg; i++) {
            double e = fabs(tau[i] - g[i]);
            if (e > worst) worst = e;
            if (fabs(g[i]) > scale) scale = fabs(g[i]);
        }
    }
    *tau_scale = scale;
    return worst;
}

static void test_statics(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 3);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(&g_model, test_robots[r]);
        double scale, err = statics_error(&g_model, &rng, 25, &scale);
        print_message("%s: statics |Gamma - dV/dq| max %.3g Nm (largest static torque %.3g Nm)\n", g_model.p.name, err,
                      scale);
        /* central differences with h = 1e-5 rad: truncation ~h^2 V''' < 1e-8 Nm,
         * rounding ~eps V / h ~ 1e-10 Nm, FKM tolerance 1e-12 rad */
        assert_true(err < TOL(1e-6, 5e-2));
        /* a payload on the tool must show up in the statics the same way */
        LINDY_ASSERT_NO_ALLOC(assert_int_equal(lindy_model_set_payload(&g_model, 1.5, 2e-3, -0.03), LINDY_OK));
        err = statics_error(&g_model, &rng, 10, &scale);
        print_message("%s: statics with a 1.5 kg payload: max %.3g Nm (largest %.3g Nm)\n", g_model.p.name, err, scale);
        assert_true(err < TOL(1e-6, 5e-2));
    }
}

#ifndef LINDY_REAL_FLOAT /* energy differences need double precision */
static lindy_model_t g_mutant;
/* Smooth multi-sine trajectory around home, as in a test drive. */
typedef struct {
    double amp[4], freq[4], phase[4];
} wave_t;

static void wave_eval(const lindy_model_t *m, const wave_t *w, double t, lindy_real_t *x, lindy_real_t *xd,
                      lindy_real_t *xdd)
{
    for (int j = 0; j < 4; j++) {
        double om = 2 * 3.14159265358979323846 * w->freq[j], ph = om * t + w->phase[j];
        x[j] = m->p.home[j] + w->amp[j] * sin(ph);
        xd[j] = w->amp[j] * om * cos(ph);
        xdd[j] = -w->amp[j] * om * om * sin(ph);
    }
}

static double dot3(const double *a, const double *b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static double joint_loss(const lindy_friction_params_t *f, double n2, double band)
{
    return f->viscous * n2 + f->coulomb * n2 / sqrt(n2 + band * band);
}

/* T + V of the true model `m` at time t, and the power dissipated in its
 * joints, all from velocities obtained by central differences (step hv) of
 * IKM positions and directions: omega = x cross x-dot (+ theta-dot x). */
static double energy(const lindy_model_t *m, const wave_t *w, double t, double *diss)
{
    const double hv = 1e-6;
    lindy_real_t x[4], xp[4], xm[4], v[4], a[4];
    wave_eval(m, w, t, x, v, a);
    wave_eval(m, w, t + hv, xp, v, a);
    wave_eval(m, w, t - hv, xm, v, a);
    assert_int_equal(lindy_kin_ikm(m, x, &g_k), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(m, xp, &g_kp), LINDY_OK);
    assert_int_equal(lindy_kin_ikm(m, xm, &g_km), LINDY_OK);
    double e = 0, loss = 0, band = m->p.coulomb_band_radps, om[LINDY_MAX_KE][3];
    double thd = (xp[3] - xm[3]) / (2 * hv);
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        const lindy_ke_state_t *s = &g_k.ke[i];
        double sd[3], xd[3], ex[3] = { s->x[0], s->x[1], s->x[2] };
        for (int r = 0; r < 3; r++) {
            sd[r] = (g_kp.ke[i].s[r] - g_km.ke[i].s[r]) / (2 * hv);
            xd[r] = (g_kp.ke[i].x[r] - g_km.ke[i].x[r]) / (2 * hv);
        }
        om[i][0] = ex[1] * xd[2] - ex[2] * xd[1];
        om[i][1] = ex[2] * xd[0] - ex[0] * xd[2];
        om[i][2] = ex[0] * xd[1] - ex[1] * xd[0];
        for (int r = 0; r < 3; r++) {
            if (kd->role == LINDY_ROLE_TOOL) om[i][r] = m->p.amplification * thd * m->p.ze[r];
            if (kd->role == LINDY_ROLE_SCREW) om[i][r] += thd * ex[r];
        }
        const lindy_real_t *ax[3] = { s->x, s->y, s->z };
        double rot = 0;
        for (int k = 0; k < 3; k++) {
            double axd[3] = { ax[k][0], ax[k][1], ax[k][2] }, c = dot3(om[i], axd);
            rot += kd->inertia[k] * c * c;
        }
        e += 0.5 * kd->mass * dot3(sd, sd) + 0.5 * rot;
        for (int r = 0; r < 3; r++) e -= kd->mass * m->p.gravity[r] * s->s[r];
        if (kd->role == LINDY_ROLE_NACELLE && kd->dir_sign != 0) loss += joint_loss(&kd->joint, dot3(om[i], om[i]), band);
    }
    for (int i = 0; i < m->nleg; i++) {
        const lindy_leg_params_t *l = &m->p.leg[i];
        double qd = (g_kp.q[i] - g_km.q[i]) / (2 * hv);
        e += 0.5 * m->act_inertia[i] * qd * qd;
        loss += joint_loss(&l->act.friction, qd * qd, band);
        if (l->type != LINDY_LEG_SCREW) { /* a parallelogram leg: RSS, PRISM */
            int ep = m->leg_ke[i][0], ea = m->leg_ke[i][1];
            double dw[3] = { om[ea][0] - om[ep][0], om[ea][1] - om[ep][1], om[ea][2] - om[ep][2] };
            loss += joint_loss(&l->elbow, dot3(dw, dw), band);
            /* the wrist turns relative to the tool when the leg ends on it (the 3-RRR's platform) */
            const int eb = m->end_ke[i];
            double dwb[3] = { om[ea][0], om[ea][1], om[ea][2] };
            if (eb >= 0)
                for (int r = 0; r < 3; r++) dwb[r] -= om[eb][r];
            loss += joint_loss(&l->wrist, dot3(dwb, dwb), band);
        } else {
            int es = m->leg_ke[i][0];
            double dd = (g_kp.ke[es].d - g_km.ke[es].d) / (2 * hv);
            loss += joint_loss(&l->slide, dd * dd, band);
        }
    }
    if (diss) *diss = loss;
    return e;
}

/* Largest |Gamma^T q-dot - dE/dt - losses| along the wave, with the IDM of
 * model `idm_model` and the energy of the true model `m`. */
static double power_residual(const lindy_model_t *m, const lindy_model_t *idm_model, const wave_t *w, int n,
                             double *pscale)
{
    const double ht = 1e-4;
    double worst = 0, scale = 0;
    for (int s = 0; s < n; s++) {
        double t = 0.05 + 0.0137 * s, diss;
        lindy_real_t x[4], xd[4], xdd[4];
        wave_eval(m, w, t, x, xd, xdd);
        assert_int_equal(idm_at(idm_model, x, xd, xdd), LINDY_OK);
        double pin = 0;
        for (int i = 0; i < m->nleg; i++) pin += g_idm.tau[i] * g_k.qd[i];
        double de = (energy(m, w, t + ht, NULL) - energy(m, w, t - ht, NULL)) / (2 * ht);
        energy(m, w, t, &diss);
        double res = fabs(pin - de - diss);
        if (res > worst) worst = res;
        if (fabs(pin) > scale) scale = fabs(pin);
        if (fabs(de) > scale) scale = fabs(de);
    }
    *pscale = scale;
    return worst;
}

/* A wave in the coordinates the robot moves in (robot_params.h, pose_mask). */
static void random_wave(test_rng_t *rng, const lindy_model_t *m, wave_t *w)
{
    for (int j = 0; j < 4; j++) {
        w->amp[j] = test_rng_uniform(rng, 0.02, j == 3 ? 0.3 : 0.06);
        w->freq[j] = test_rng_uniform(rng, 0.8, 3.0);
        w->phase[j] = test_rng_uniform(rng, 0, 6.28);
    }
    test_dof_only(m, w->amp);
}

/* Central differences in time with step 1e-4 s leave a truncation error of
 * h^2/6 |d^3E/dt^3|: with the waves below (<= 3 Hz, peak power ~100 W) that
 * is ~1e-4 W, and it falls as h^2 (checked at 3e-5 s). The velocity
 * differences (1e-6 s) add ~1e-6 W. Measured: at most 1.3e-6 of the peak
 * power. A bound of 1e-5 of the peak power keeps a margin of 8 over that;
 * test_power_balance_detects_errors shows that dropping one body or one
 * joint loss from the IDM exceeds it. */
#define POWER_REL_TOL 1e-5

static void test_power_balance(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 7);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(&g_model, test_robots[r]);
        for (int wv = 0; wv < 3; wv++) {
            wave_t w;
            random_wave(&rng, &g_model, &w);
            double scale, res = power_residual(&g_model, &g_model, &w, 25, &scale);
            print_message("%s wave %d: power balance residual max %.3g W of peak %.3g W (rel %.2g)\n", g_model.p.name,
                          wv, res, scale, res / scale);
            assert_true(res <= POWER_REL_TOL * scale);
        }
    }
}

/* The balance must break when the IDM misses a body or a joint loss. */
static void test_power_balance_detects_errors(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 99);
    for (int r = 0; r < TEST_NROBOTS_ALL; r++) {
        load(&g_model, test_robots[r]);
        wave_t w;
        random_wave(&rng, &g_model, &w);
        for (int mut = 0; mut < 4; mut++) {
            g_mutant = g_model;
            const char *what = "";
            switch (mut) {
            case 0: /* the element before the tool loses its mass: a nacelle or platform element, or a lower bar */
                g_mutant.ke[g_mutant.nke - 2].mass = 0;
                what = "the mass of the element before the tool";
                break;
            case 1:
                g_mutant.ke[g_mutant.tool_ke].mass = 0;
                what = "tool mass";
                break;
            case 2:
                g_mutant.p.leg[1].elbow.viscous = 0;
                g_mutant.p.leg[1].elbow.coulomb = 0;
                what = "elbow friction of leg 2";
                break;
            case 3:
                g_mutant.act_inertia[0] = 0;
                what = "rotor inertia of motor 1";
                break;
            }
            double scale, res = power_residual(&g_model, &g_mutant, &w, 25, &scale);
            print_message("%s without %s: residual %.3g W (tolerance %.3g W)\n", g_model.p.name, what, res,
                          POWER_REL_TOL * scale);
            /* the balance test above would fail on this model, with margin */
            assert_true(res > 3 * POWER_REL_TOL * scale);
        }
    }
}
#endif

/* Table 2.1: the five-bar's kinematic coordinates, the blocks of d S-dot / d u and d omega / d u
 * of each element (the table lists them transposed): upper bar [P_i A_i] on x_pi-dot l_p/2 I and
 * [x_pi]x; lower bar [A_i E] on x_pi-dot l_p I and 0, on x_ai-dot l_a/2 I and [x_ai]x. */
static void test_five_bar_table_2_1(void **state)
{
    (void)state;
    load(&g_model, &lindy_params_five_bar);
    const lindy_model_t *m = &g_model;
    assert_int_equal(m->npose, 2);
    test_rng_t rng;
    test_rng_seed(&rng, 21);
    for (int n = 0; n < 20; n++) {
        lindy_real_t x[4];
        test_random_pose(&rng, m, 0.05, x);
        assert_int_equal(lindy_kin_ikm(m, x, &g_k), LINDY_OK);
        for (int i = 0; i < 2; i++) {
            const int ep = m->leg_ke[i][0], ea = m->leg_ke[i][1];
            const double lp = m->p.leg[i].upper_len_m, la = m->p.leg[i].lower_len_m;
            const lindy_real_t *xp = g_k.ke[ep].x, *xa = g_k.ke[ea].x;
            /* the table lists the transposes; the blocks are d omega / d x-dot = [x]x, row-major */
            const double cp[9] = { 0, -xp[2], xp[1], xp[2], 0, -xp[0], -xp[1], xp[0], 0 };
            const double ca[9] = { 0, -xa[2], xa[1], xa[2], 0, -xa[0], -xa[1], xa[0], 0 };
            lindy_ke_coords_t kc;
            lindy_ke_coordinates(m, &g_k, ep, &kc);
            assert_int_equal(kc.n, 1);
            assert_int_equal(kc.comp[0], m->ke[ep].comp_x);
            for (int e = 0; e < 9; e++) {
                assert_true(fabs(kc.kv[0][e] - (e % 4 == 0 ? lp / 2 : 0)) < 1e-15);
                assert_true(fabs(kc.kw[0][e] - cp[e]) < 1e-15);
            }
            lindy_ke_coordinates(m, &g_k, ea, &kc);
            assert_int_equal(kc.n, 2);
            for (int b = 0; b < 2; b++) {
                const int own = kc.comp[b] == m->ke[ea].comp_x;
                assert_true(own || kc.comp[b] == m->ke[ep].comp_x);
                for (int e = 0; e < 9; e++) {
                    assert_true(fabs(kc.kv[b][e] - (e % 4 == 0 ? (own ? la / 2 : lp) : 0)) < 1e-15);
                    assert_true(fabs(kc.kw[b][e] - (own ? ca[e] : 0)) < 1e-15);
                }
            }
        }
    }
}

static void test_idm_errors(void **state)
{
    (void)state;
    static const lindy_real_t zero[4] = { 0, 0, 0, 0 };
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(&g_model, test_robots[r]);
        const lindy_model_t *m = &g_model;
        int rc;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_kin_ikm(m, m->p.home, &g_k));
        assert_int_equal(rc, LINDY_OK);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(m, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_ERR_ARG); /* accelerations not computed yet */
        assert_int_equal(lindy_idm(NULL, &g_k, &g_idm, &g_work), LINDY_ERR_ARG);
        assert_int_equal(idm_at(m, m->p.home, zero, zero), LINDY_OK);
        assert_int_equal(g_idm.info.rank, m->nleg);
        /* an actuator that cannot move the robot: A loses a column */
        lindy_kin_state(m, m->p.home, zero, zero, &g_k);
        const lindy_ke_desc_t *act = &m->ke[m->act_ke[0]];
        int c = act->comp_th >= 0 ? act->comp_th : act->comp_x;
        memset(g_k.comp[c].m4, 0, sizeof g_k.comp[c].m4);
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(m, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_ERR_SINGULAR);
        for (int i = 0; i < m->nleg; i++) assert_true(g_idm.tau[i] == 0);
        /* a non-finite state never comes out as a torque */
        lindy_kin_state(m, m->p.home, zero, zero, &g_k);
        g_k.ke[1].sdd[2] = (lindy_real_t)NAN;
        LINDY_ASSERT_NO_ALLOC(rc = lindy_idm(m, &g_k, &g_idm, &g_work));
        assert_int_equal(rc, LINDY_ERR_NONFINITE);
        for (int i = 0; i < m->nleg; i++) assert_true(g_idm.tau[i] == 0);
    }
}

/* Torques at fixed states, printed as hex floats for the cross-backend
 * comparison of make test (tests/compare_backends.sh). */
static void test_reference_states(void **state)
{
    (void)state;
    static const lindy_real_t xd[4] = { 1.2, -0.8, 0.5, 3.0 }, xdd[4] = { 20, -15, 10, 40 };
    for (int r = 0; r < TEST_NROBOTS; r++) {
        load(&g_model, test_robots[r]);
        for (int s = 0; s < 3; s++) {
            lindy_real_t x[4];
            for (int j = 0; j < 4; j++) x[j] = g_model.p.home[j] + (lindy_real_t)(0.03 * (s - 1) * (j + 1) / 4.0);
            assert_int_equal(idm_at(&g_model, x, xd, xdd), LINDY_OK);
            assert_int_equal(g_idm.info.rank, g_model.nleg);
            printf("IDM_RESULT %s_%d", g_model.p.name, s);
            for (int i = 0; i < g_model.nleg; i++) {
                assert_true(isfinite(g_idm.tau[i]));
                printf(" %a", (double)g_idm.tau[i]);
            }
            printf("\n");
        }
    }
}

/* The Coulomb sign is odd, bounded by 1 and reaches 1/sqrt(2) at the band. */
static void test_coulomb_sign(void **state)
{
    (void)state;
    const lindy_real_t band = (lindy_real_t)0.02;
    assert_true(lindy_coulomb_sign(0, band) == 0);
    assert_true(fabs(lindy_coulomb_sign(band, band) - 1 / sqrt(2.0)) < TOL(1e-15, 1e-6));
    assert_true(fabs(lindy_coulomb_sign(-band, band) + 1 / sqrt(2.0)) < TOL(1e-15, 1e-6));
    lindy_real_t big = lindy_coulomb_sign(10, band);
    assert_true(big > TOL(0.999998, 0.99999) && big <= 1);
    assert_true(fabs(lindy_coulomb_sign(-10, band) + big) < TOL(1e-15, 1e-6));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_statics),
#ifndef LINDY_REAL_FLOAT
        cmocka_unit_test(test_power_balance),
        cmocka_unit_test(test_power_balance_detects_errors),
#endif
        cmocka_unit_test(test_five_bar_table_2_1),
        cmocka_unit_test(test_idm_errors),
        cmocka_unit_test(test_coulomb_sign),
        cmocka_unit_test(test_reference_states),
    };
    int rc = cmocka_run_group_tests(tests, NULL, NULL);
    if (alloc_count_enabled()) print_message("allocation windows checked: %ld\n", alloc_count_windows());
    return rc;
}
