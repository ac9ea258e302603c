/* What the per-robot plant tests (tests/sim/test_plant_*.c) share: making a
 * plant or expecting its refusal, counting MJCF elements, the core's IDM of
 * a plant state, the plant's exact reference torques against the core's
 * IDM along the first 0.4 s of a motion, the camera's snapshot of its bodies, and the checks the planar robots
 * and the slide-driven ones have in common. */
#ifndef LINDY_TEST_PLANT_TEST_UTIL_H
#define LINDY_TEST_PLANT_TEST_UTIL_H

#include <math.h>
#include <string.h>

#include "camera/render.h"
#include "ctrl/ctc_se3.h"
#include "kin/pose_se3.h"
#include "dyn/idm.h"
#include "plant.h"
#include "playback.h"
#include "traj_source.h"

/** The core's side of a test: large, so each test file keeps one static. */
typedef struct {
    lindy_model_t model;
    lindy_kin_t kin;
    lindy_idm_t idm;
    lindy_la_work_t work;
    lindy_playback_t pb;
    lindy_traj_source_t src;
} test_plant_core_t;

static inline lindy_plant_t *test_plant_make(const lindy_robot_params_t *p, const lindy_plant_noise_t *noise)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(p, noise, NULL, err, sizeof err);
    if (!pl) fail_msg("plant: %s", err);
    return pl;
}

/** The plant's bodies now, as the camera's snapshot sn at t_s into an exposure (caps: room for
 *  LINDY_PLANT_MAX_CAPSULES). */
static inline void test_plant_snapshot(lindy_plant_t *pl, lindy_plant_capsule_t *caps, lindy_cam_snapshot_t *sn, double t_s)
{
    const int ncap = lindy_plant_capsules(pl, caps, LINDY_PLANT_MAX_CAPSULES);
    assert_true(ncap > 0 && ncap <= LINDY_CAM_MAX_BODIES);
    sn->t_s = t_s;
    sn->nbody = ncap;
    for (int b = 0; b < ncap; b++) {
        memcpy(sn->body[b].p0, caps[b].p0, sizeof caps[b].p0);
        memcpy(sn->body[b].p1, caps[b].p1, sizeof caps[b].p1);
        sn->body[b].radius = caps[b].radius;
    }
}

/** The scores of a run of a platform that turns freely: the plant's pose against the reference
 *  (tracking) and against the estimate (observer), sums and largest values over n samples. */
typedef struct {
    double sum_track_m, sum_obs_m, track_max_m, obs_max_m, track_max_rad, obs_max_rad;
    long n;
} test_se3_score_t;

static inline void test_se3_score(test_se3_score_t *sc, const lindy_plant_state_t *s, const lindy_se3_motion_t *ref,
                                  const lindy_se3_motion_t *est)
{
    lindy_real_t srot[9];
    for (int j = 0; j < 9; j++) srot[j] = (lindy_real_t)s->rot[j];
    double dt2 = 0, do2 = 0;
    for (int j = 0; j < 3; j++) {
        dt2 += ((double)ref->e[j] - s->pose[j]) * ((double)ref->e[j] - s->pose[j]);
        do2 += ((double)est->e[j] - s->pose[j]) * ((double)est->e[j] - s->pose[j]);
    }
    sc->track_max_m = fmax(sc->track_max_m, sqrt(dt2));
    sc->obs_max_m = fmax(sc->obs_max_m, sqrt(do2));
    sc->track_max_rad = fmax(sc->track_max_rad, (double)lindy_se3_rot_dist(ref->rot, srot));
    sc->obs_max_rad = fmax(sc->obs_max_rad, (double)lindy_se3_rot_dist(est->rot, srot));
    sc->sum_track_m += sqrt(dt2);
    sc->sum_obs_m += sqrt(do2);
    sc->n++;
}

/** The plant refuses p with a message that mentions word. */
static inline void test_plant_expect_rejected(const lindy_robot_params_t *p, const char *word)
{
    char err[256] = "";
    lindy_plant_t *pl = lindy_plant_create(p, NULL, NULL, err, sizeof err);
    assert_null(pl);
    if (!strstr(err, word)) fail_msg("error '%s' does not mention '%s'", err, word);
}

/** Occurrences of what in text. */
static inline int test_plant_count(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what)) n++;
    return n;
}

static inline double test_plant_dist3(const double a[3], const double b[3])
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/** The core's IDM (model m) at the plant state s: joint-side torques of m's motors. */
static inline void test_plant_core_idm(test_plant_core_t *c, const lindy_model_t *m, const lindy_plant_state_t *s,
                                       double tau[LINDY_MAX_LEGS])
{
    lindy_real_t x[4], v[4], a[4];
    for (int j = 0; j < 4; j++) x[j] = s->pose[j], v[j] = s->pose_d[j], a[j] = s->pose_dd[j];
    assert_int_equal(lindy_kin_state(m, x, v, a, &c->kin), LINDY_OK);
    assert_int_equal(lindy_idm(m, &c->kin, &c->idm, &c->work), LINDY_OK);
    for (int i = 0; i < m->nleg; i++) tau[i] = c->idm.tau[i];
}

/** The noise the perturbation tests use: 5 % masses, 10 % friction, 100 um joint centres, seed 42. */
static inline lindy_plant_noise_t test_plant_noise(void)
{
    lindy_plant_noise_t n;
    memset(&n, 0, sizeof n);
    n.mass_frac = 0.05;
    n.friction_frac = 0.1;
    n.geometry_m = 1e-4;
    n.seed = 42;
    return n;
}

/**
 * Plants of p with the noise n, twice, and without: the same MJCF for the
 * same seed, another one without noise and for the next seed, every loop
 * closed at qpos0. Returns the first plant, and the nominal one in *nom,
 * for the caller's own checks (and to destroy).
 */
static inline lindy_plant_t *test_plant_noise_pair(const lindy_robot_params_t *p, lindy_plant_noise_t n, lindy_plant_t **nom)
{
    lindy_plant_t *a = test_plant_make(p, &n), *b = test_plant_make(p, &n);
    *nom = test_plant_make(p, NULL);
    assert_string_equal(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(b));
    assert_true(strcmp(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(*nom)) != 0);
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_true(s.loop_violation_m < 1e-12); /* the perturbed bodies still close at qpos0 */
    n.seed++;
    lindy_plant_t *c = test_plant_make(p, &n);
    assert_true(strcmp(lindy_plant_mjcf_text(a), lindy_plant_mjcf_text(c)) != 0);
    lindy_plant_destroy(b);
    lindy_plant_destroy(c);
    return a;
}

/**
 * The core's static torques at p's home (into tau) played on the plant for
 * 0.5 s: how far E drifts from home and theta from its home value.
 */
static inline void test_plant_hold_home(test_plant_core_t *c, const lindy_robot_params_t *p, double tau[LINDY_MAX_LEGS],
                                        double *drift_m, double *theta_dev)
{
    lindy_plant_t *pl = test_plant_make(p, NULL);
    assert_int_equal(lindy_model_init(&c->model, p, NULL), LINDY_OK);
    lindy_plant_state_t s;
    memset(&s, 0, sizeof s);
    for (int j = 0; j < 4; j++) s.pose[j] = p->home[j];
    for (int i = 0; i < LINDY_MAX_LEGS; i++) tau[i] = 0;
    test_plant_core_idm(c, &c->model, &s, tau);
    char err[128];
    for (int k = 0; k < 2000; k++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
    const double home[3] = { p->home[0], p->home[1], p->home[2] };
    *drift_m = test_plant_dist3(s.pose, home);
    *theta_dev = fabs(s.pose[3] - p->home[3]);
    lindy_plant_destroy(pl);
}

/** What test_plant_reference_vs_idm measured. */
typedef struct {
    double rel[LINDY_MAX_LEGS];   /**< max |reference - core| / range of the core's torque, per motor */
    double range[LINDY_MAX_LEGS]; /**< that range */
    double resid_max;             /**< largest relative residual of the reference least squares */
    double viol_max;              /**< largest loop violation, m */
    double z_dev_max;             /**< largest |z - home z|, m */
    double theta_dev_max;         /**< largest |theta - home theta|, rad */
} test_plant_ref_t;

/**
 * The plant's exact reference torques against the core's IDM without dry
 * friction (neither has it) along the first 0.4 s of the motion spec about
 * p's home (the approach and the start of the first arc), played by the
 * playback source and sampled every control period.
 */
static inline void test_plant_reference_vs_idm(test_plant_core_t *c, const lindy_robot_params_t *p,
                                               const lindy_traj_spec_t *spec, test_plant_ref_t *out)
{
    lindy_robot_params_t ideal = *p;
    for (int i = 0; i < ideal.nleg; i++) {
        ideal.leg[i].act.friction.coulomb = 0;
        ideal.leg[i].elbow.coulomb = ideal.leg[i].wrist.coulomb = ideal.leg[i].slide.coulomb = 0;
    }
    assert_int_equal(lindy_model_init(&c->model, &ideal, NULL), LINDY_OK);
    assert_int_equal(lindy_playback_init(&c->pb, p, 0, 0), LINDY_OK);
    const double home[4] = { p->home[0], p->home[1], p->home[2], p->home[3] };
    assert_int_equal(lindy_traj_source_init(&c->src, spec, home, NULL), LINDY_OK);
    lindy_plant_t *pl = test_plant_make(p, NULL);
    const int n = p->nleg;
    double tau[LINDY_MAX_LEGS] = { 0 }, emax[LINDY_MAX_LEGS] = { 0 }, lo[LINDY_MAX_LEGS], hi[LINDY_MAX_LEGS];
    memset(out, 0, sizeof *out);
    char err[128];
    for (int k = 0; k <= 200; k++) {
        lindy_plant_state_t s;
        double x[4], xd[4], xdd[4], ref[LINDY_MAX_LEGS], core[LINDY_MAX_LEGS], resid;
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        lindy_traj_source_eval(&c->src, k * 0.002, x, xd, xdd);
        assert_int_equal(lindy_playback_torque(&c->pb, x, xd, xdd, s.q, s.qd, tau), LINDY_OK);
        assert_int_equal(lindy_plant_sample(pl, tau, &s), 0);
        assert_int_equal(lindy_plant_reference_torque(pl, ref, &resid), 0);
        test_plant_core_idm(c, &c->model, &s, core);
        out->resid_max = fmax(out->resid_max, resid);
        out->viol_max = fmax(out->viol_max, s.loop_violation_m);
        out->z_dev_max = fmax(out->z_dev_max, fabs(s.pose[2] - home[2]));
        out->theta_dev_max = fmax(out->theta_dev_max, fabs(s.pose[3] - home[3]));
        for (int i = 0; i < n; i++) {
            emax[i] = fmax(emax[i], fabs(ref[i] - core[i]));
            if (k == 0 || core[i] < lo[i]) lo[i] = core[i];
            if (k == 0 || core[i] > hi[i]) hi[i] = core[i];
        }
        for (int j = 0; j < 8; j++) assert_int_equal(lindy_plant_step(pl, tau, err, sizeof err), 0);
    }
    for (int i = 0; i < n; i++) {
        out->range[i] = hi[i] - lo[i];
        out->rel[i] = emax[i] / out->range[i];
    }
    lindy_plant_destroy(pl);
}

/* A payload lands on a planar robot's platform at E: a torque on motor 1 accelerates it less once
 * the payload is set, and the motion stays in the plane. The platform's moments about x_e and y_e
 * sum to the one about z_e (a plate, or the five-bar's holder with equal moments), so the payload
 * is a mass on its axis: any inertia about z_e on top would not be a body's (A + B >= C). */
static inline void test_plant_planar_payload(const lindy_robot_params_t *p)
{
    lindy_plant_t *pl = test_plant_make(p, NULL);
    char err[128] = "";
    lindy_plant_state_t s0, s1;
    double tau[LINDY_MAX_LEGS] = { 0.5, 0, 0, 0 }, m, izz;
    assert_int_equal(lindy_plant_sample(pl, tau, &s0), 0);
    if (lindy_plant_set_payload(pl, 0.5, 0, err, sizeof err) != 0) fail_msg("%s", err);
    lindy_plant_payload(pl, &m, &izz);
    assert_true(m == 0.5 && izz == 0);
    assert_int_equal(lindy_plant_sample(pl, tau, &s1), 0);
    double a0 = hypot(s0.pose_dd[0], s0.pose_dd[1]), a1 = hypot(s1.pose_dd[0], s1.pose_dd[1]);
    print_message("%s: 0.5 kg payload, 0.5 Nm on motor 1: |E-ddot| %.4g -> %.4g m/s^2\n", p->name, a0, a1);
    assert_true(a1 < 0.99 * a0);
    assert_true(fabs(s1.pose_dd[2]) < 1e-12);
    assert_int_equal(lindy_plant_set_payload(pl, 0.5, 1e-3, err, sizeof err), -1);
    assert_non_null(strstr(err, "A + B >= C"));
    lindy_plant_destroy(pl);
}

/* The perturbations of test_plant_noise keep a planar robot's loops closed at qpos0 and its
 * mechanism in its plane: without torques the perturbed plant stays at home for 0.1 s. */
static inline void test_plant_planar_stays_home(const lindy_robot_params_t *p)
{
    lindy_plant_t *nom, *a = test_plant_noise_pair(p, test_plant_noise(), &nom);
    lindy_plant_state_t s;
    double tau[LINDY_MAX_LEGS] = { 0 };
    char err[128];
    for (int k = 0; k < 400; k++) assert_int_equal(lindy_plant_step(a, tau, err, sizeof err), 0);
    assert_int_equal(lindy_plant_sample(a, tau, &s), 0);
    assert_true(fabs(s.pose[0] - p->home[0]) + fabs(s.pose[1] - p->home[1]) + fabs(s.pose[2]) < 1e-9);
    lindy_plant_destroy(a);
    lindy_plant_destroy(nom);
}

/* The perturbations reach a slide-driven robot's actuators: the first slide's joint (q0) has
 * another damping line in the perturbed plant's MJCF than in the nominal one. */
static inline void test_plant_slide_perturbed(const lindy_plant_t *a, const lindy_plant_t *nom)
{
    const char *sa = strstr(lindy_plant_mjcf_text(a), "name=\"q0\""),
               *sn = strstr(lindy_plant_mjcf_text(nom), "name=\"q0\"");
    assert_non_null(sa);
    assert_non_null(sn);
    sa = strstr(sa, "damping=\""), sn = strstr(sn, "damping=\"");
    assert_non_null(sa);
    assert_non_null(sn);
    assert_true(strncmp(sa, sn, 20) != 0);
}

#endif
