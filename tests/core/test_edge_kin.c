/* Tests of core/vision/edge_kin: edge normals of a cylinder (1.97-1.99) and
 * the differential edge kinematics M_L, M_R (3.1-3.11).
 *
 * The lower legs of the Quattro and the Delta at random poses, seen by the
 * Quattro's camera: the constraints (3.2) hold, and M_s X4-dot matches the
 * central difference of the normals along the pose velocity, with x and B
 * taken from lindy_kin at the displaced poses.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "kin/kin.h"
#include "lindy_vec.h"
#include "vision/edge_kin.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"
#include "../harness/robot_util.h"

typedef lindy_real_t real;

static lindy_model_t g_m;
static lindy_kin_t g_k, g_kp, g_km;
static lindy_camera_t g_cam;

static int lower_element(const lindy_model_t *m, int leg)
{
    for (int c = 0; c < m->leg_nchain[leg]; c++) {
        const int e = m->leg_ke[leg][c];
        if (m->ke[e].role == LINDY_ROLE_LOWER || m->ke[e].role == LINDY_ROLE_SCREW) return e;
    }
    return -1;
}

static void test_constraints_and_fd(void **state)
{
    (void)state;
    const real r = (real)0.0078;
    double worst_rel = 0, worst_con = 0;
    int checked = 0;
    for (int rb = 0; rb < TEST_NROBOTS; rb++) {
        assert_int_equal(lindy_model_init(&g_m, test_robots[rb], NULL), LINDY_OK);
        test_rng_t rng;
        test_rng_seed(&rng, 31 + (uint64_t)rb);
        for (int trial = 0; trial < 20; trial++) {
            real pose[4], v[4], a[4];
            test_random_pose(&rng, &g_m, 0.15, pose);
            test_random_rates(&rng, 1.0, 1.0, v, a);
            if (lindy_kin_ikm(&g_m, pose, &g_k) != LINDY_OK) continue;
            const real zero[4] = { 0, 0, 0, 0 };
            assert_int_equal(lindy_kin_dkm1(&g_m, zero, &g_k), LINDY_OK);
            const double h = 1e-6;
            real pp[4], pm[4];
            for (int j = 0; j < 4; j++) { pp[j] = pose[j] + (real)h * v[j]; pm[j] = pose[j] - (real)h * v[j]; }
            if (lindy_kin_ikm(&g_m, pp, &g_kp) != LINDY_OK || lindy_kin_ikm(&g_m, pm, &g_km) != LINDY_OK) continue;
            for (int leg = 0; leg < g_m.nleg; leg++) {
                const int e = lower_element(&g_m, leg);
                assert_true(e >= 0);
                const int cx = g_m.ke[e].comp_x;
                real lb[12];
                test_lb4(&g_k, leg, lb);
                lindy_edge_kin_t ek, ep, em;
                int rc;
                LINDY_ASSERT_NO_ALLOC(rc = lindy_edge_kin(&g_cam, g_k.ke[e].x, g_k.b[leg], r, g_k.comp[cx].m4, lb, &ek));
                if (rc == LINDY_ERR_SINGULAR) continue;
                assert_int_equal(rc, LINDY_OK);
                assert_int_equal(lindy_edge_kin(&g_cam, g_kp.ke[e].x, g_kp.b[leg], r, g_k.comp[cx].m4, lb, &ep), LINDY_OK);
                assert_int_equal(lindy_edge_kin(&g_cam, g_km.ke[e].x, g_km.b[leg], r, g_k.comp[cx].m4, lb, &em), LINDY_OK);
                for (int s = 0; s < 2; s++) {
                    /* (3.2): B^T n = -r, x^T n = 0, |n| = 1. */
                    const real *n = ek.n[s];
                    worst_con = fmax(worst_con, fabs((double)lindy_v3_dot(ek.b, n) + (double)r));
                    worst_con = fmax(worst_con, fabs((double)lindy_v3_dot(ek.x, n)));
                    worst_con = fmax(worst_con, fabs((double)lindy_v3_dot(n, n) - 1.0));
                    double fd[3], an[3];
                    for (int i = 0; i < 3; i++) {
                        fd[i] = ((double)ep.n[s][i] - (double)em.n[s][i]) / (2 * h);
                        an[i] = 0;
                        for (int j = 0; j < 4; j++) an[i] += (double)ek.mn[s][i * 4 + j] * (double)v[j];
                    }
                    worst_rel = fmax(worst_rel, test_rel_err(an, fd, 3, 1e-3));
                    checked++;
                }
            }
        }
    }
    print_message("%d edges: M_s X-dot vs central difference, worst relative error %.2e; constraints %.2e\n", checked,
                  worst_rel, worst_con);
    assert_true(checked > 100);
    assert_true(worst_rel < 1e-6);
    assert_true(worst_con < 1e-12);
}

static void test_left_and_right(void **state)
{
    (void)state;
    /* An axis along +y_c at 0.4 m in front: x = (0, 1, 0), the image of the axis runs along +v;
     * the left edge is at larger u (camera x), so n_L points to +x. */
    const real x[3] = { 0, 1, 0 }, b[3] = { 0, 0, (real)0.4 };
    real n[2][3];
    assert_int_equal(lindy_edge_normals(x, b, (real)0.01, n), LINDY_OK);
    assert_true(n[0][0] > 0 && n[1][0] < 0);
    /* Points between the contours: n . c < 0 for both; a point beyond the left contour: > 0 for n_L. */
    const real inside[3] = { (real)0.002, 0, (real)0.4 }, beyond[3] = { (real)0.05, 0, (real)0.4 };
    for (int s = 0; s < 2; s++) assert_true(lindy_v3_dot(n[s], inside) < 0);
    assert_true(lindy_v3_dot(n[0], beyond) > 0);
}

static void test_bad_input(void **state)
{
    (void)state;
    real n[2][3];
    const real x[3] = { 0, 1, 0 }, b[3] = { 0, 0, (real)0.4 }, xb[3] = { 0, 2, 0 }, bn[3] = { 0, 0, (real)NAN };
    const real near[3] = { (real)0.001, 0, 0 };
    assert_int_equal(lindy_edge_normals(xb, b, (real)0.01, n), LINDY_ERR_ARG);
    assert_int_equal(lindy_edge_normals(x, b, 0, n), LINDY_ERR_ARG);
    assert_int_equal(lindy_edge_normals(x, bn, (real)0.01, n), LINDY_ERR_NONFINITE);
    assert_int_equal(lindy_edge_normals(x, near, (real)0.01, n), LINDY_ERR_SINGULAR);
    lindy_edge_kin_t ek;
    real m[12] = { 0 };
    assert_int_equal(lindy_edge_kin(NULL, x, b, (real)0.01, m, m, &ek), LINDY_ERR_ARG);
    m[5] = (real)INFINITY;
    assert_int_equal(lindy_edge_kin(&g_cam, x, b, (real)0.01, m, m, &ek), LINDY_ERR_NONFINITE);
}

static int setup(void **state)
{
    (void)state;
    return lindy_camera_init(&g_cam, &lindy_params_quattro.camera) == LINDY_OK ? 0 : -1;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_constraints_and_fd),
        cmocka_unit_test(test_left_and_right),
        cmocka_unit_test(test_bad_input),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
