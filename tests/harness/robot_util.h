/* Helpers for tests that exercise the robot models: the robots under test,
 * seeded random poses in their workspace, and tolerances per scalar type. */
#ifndef LINDY_TEST_ROBOT_UTIL_H
#define LINDY_TEST_ROBOT_UTIL_H

#include "../../core/kin/kin.h"
#include "../../core/robot/model.h"
#include "test_util.h"

#ifdef LINDY_REAL_FLOAT
#define TOL(dbl, flt) (flt)
#else
#define TOL(dbl, flt) (dbl)
#endif

/* The robots that move in all of X4 (the observer and the control laws take them), and after them
 * the ones that move in part of it (robot_params.h, pose_mask): kinematics and IDM only. */
static const lindy_robot_params_t *const test_robots[] = { &lindy_params_quattro, &lindy_params_delta,
                                                           &lindy_params_five_bar, &lindy_params_three_rrr,
                                                           &lindy_params_orthoglide };
#define TEST_NROBOTS 2
#define TEST_NROBOTS_ALL 5

/** Zeroes the rates of the coordinates the robot does not move in. */
static inline void test_dof_only(const lindy_model_t *m, lindy_real_t v[4])
{
    for (int j = 0; j < 4; j++)
        if (!((m->p.pose_mask >> j) & 1u)) v[j] = 0;
}

/** Uniform random pose inside the workspace box, shrunk by `margin` of its size on each side. */
static inline void test_random_pose(test_rng_t *r, const lindy_model_t *m, double margin, lindy_real_t pose[4])
{
    for (int j = 0; j < 4; j++) {
        double lo = m->p.work_min[j], hi = m->p.work_max[j], w = hi - lo;
        pose[j] = (lindy_real_t)test_rng_uniform(r, lo + margin * w, hi - margin * w);
    }
}

/** Random pose velocity (m/s, rad/s) and acceleration (m/s^2, rad/s^2) of the given sizes. */
static inline void test_random_rates(test_rng_t *r, double vmax, double amax, lindy_real_t v[4], lindy_real_t a[4])
{
    for (int j = 0; j < 4; j++) {
        double sv = j == 3 ? 3.0 : 1.0; /* rotation rates in rad/s are larger than speeds in m/s */
        v[j] = (lindy_real_t)test_rng_uniform(r, -vmax * sv, vmax * sv);
        a[j] = (lindy_real_t)test_rng_uniform(r, -amax * sv, amax * sv);
    }
}

/** L_B of a leg for the minimal pose: lb6 (3 x 6, 2.141) times 6T4 (6 x 4, 3.79). */
static inline void test_lb4(const lindy_kin_t *k, int leg, lindy_real_t out[12])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            lindy_real_t s = 0;
            for (int l = 0; l < 6; l++) s += k->lb6[leg][i * 6 + l] * k->t64[l * 4 + j];
            out[i * 4 + j] = s;
        }
}

#endif
