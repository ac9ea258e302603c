/* Tests of core/robot: parameter validation, the kinematic-element
 * decomposition of each robot, payloads and the parameter lookup. */
#include <math.h>
#include <stdlib.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "../../core/kin/ke_coords.h"
#include "../../core/kin/kin.h"
#include "../../core/robot/model.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"

static lindy_model_t g_model;
static lindy_robot_params_t g_p;

static int init(const lindy_robot_params_t *p, lindy_model_err_t *err)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(&g_model, p, err));
    return rc;
}

static int count_role(lindy_role_t role)
{
    int n = 0;
    for (int i = 0; i < g_model.nke; i++) n += g_model.ke[i].role == role;
    return n;
}

/* Quattro (2.153)-(2.154): 4 upper, 4 lower, 4 nacelle elements of which the
 * two central bars move (delta_2 = -1, delta_4 = 1), plus the tool. */
static void test_quattro_decomposition(void **state)
{
    (void)state;
    assert_int_equal(init(&lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(g_model.nleg, 4);
    assert_int_equal(count_role(LINDY_ROLE_UPPER), 4);
    assert_int_equal(count_role(LINDY_ROLE_LOWER), 4);
    assert_int_equal(count_role(LINDY_ROLE_NACELLE), 4);
    assert_int_equal(count_role(LINDY_ROLE_TOOL), 1);
    assert_int_equal(g_model.ncomp, 4 + 4 + 2 + 2);
    int moving = 0;
    for (int i = 0; i < g_model.nke; i++)
        if (g_model.ke[i].role == LINDY_ROLE_NACELLE) moving += g_model.ke[i].comp_x >= 0;
    assert_int_equal(moving, 2);
    /* Table 4.5 masses: total moving mass of the model */
    double mass = 0;
    for (int i = 0; i < g_model.nke; i++) mass += g_model.ke[i].mass;
    assert_true(fabs(mass - (4 * 1.5 + 4 * 0.48 + 4 * 0.555 + 0.2)) < 1e-6);
    /* joint-side armature I_m N^2 */
    assert_true(fabs(g_model.act_inertia[0] - 5.0e-5 * 400) < 1e-9);
}

/* Delta (A.2.2): 3 upper, 3 lower, one screw leg with x, d and theta
 * components, three translating platform parts and the tool. */
static void test_delta_decomposition(void **state)
{
    (void)state;
    assert_int_equal(init(&lindy_params_delta, NULL), LINDY_OK);
    assert_int_equal(count_role(LINDY_ROLE_UPPER), 3);
    assert_int_equal(count_role(LINDY_ROLE_LOWER), 3);
    assert_int_equal(count_role(LINDY_ROLE_SCREW), 1);
    assert_int_equal(count_role(LINDY_ROLE_NACELLE), 3);
    assert_int_equal(g_model.ncomp, 6 + 3 + 2);
    const lindy_ke_desc_t *s = &g_model.ke[g_model.act_ke[3]];
    assert_int_equal(s->type, LINDY_KE_SCREW);
    assert_true(s->comp_x >= 0 && s->comp_d >= 0 && s->comp_th >= 0);
}

static void expect_reject(int expected, int leg, int nac)
{
    lindy_model_err_t err = { -9, -9, NULL };
    assert_int_equal(init(&g_p, &err), expected);
    assert_int_equal(err.leg, leg);
    assert_int_equal(err.nacelle, nac);
    assert_non_null(err.what);
}

static void test_rejects_bad_parameters(void **state)
{
    (void)state;
    assert_int_equal(lindy_model_init(NULL, &lindy_params_quattro, NULL), LINDY_ERR_ARG);
    assert_int_equal(lindy_model_init(&g_model, NULL, NULL), LINDY_ERR_ARG);
    g_p = lindy_params_quattro;
    g_p.nleg = LINDY_MAX_LEGS + 1;
    expect_reject(LINDY_ERR_CAPACITY, -1, -1);
    g_p = lindy_params_quattro;
    g_p.leg[2].lower.mass_kg = -0.1;
    expect_reject(LINDY_ERR_ARG, 2, -1);
    g_p = lindy_params_quattro;
    g_p.leg[1].axis[0] = 0.5; /* not unit */
    expect_reject(LINDY_ERR_ARG, 1, -1);
    g_p = lindy_params_quattro;
    g_p.leg[3].base_m[2] = (lindy_real_t)NAN;
    expect_reject(LINDY_ERR_NONFINITE, 3, -1);
    g_p = lindy_params_quattro;
    g_p.leg[0].upper_len_m = 0;
    expect_reject(LINDY_ERR_ARG, 0, -1);
    g_p = lindy_params_quattro;
    g_p.leg[0].act.peak_torque_nm = 0.5; /* below rated */
    expect_reject(LINDY_ERR_ARG, 0, -1);
    g_p = lindy_params_quattro;
    g_p.leg[0].elbow.coulomb = -1;
    expect_reject(LINDY_ERR_ARG, 0, -1);
    g_p = lindy_params_quattro;
    g_p.nacelle[1].leg = 7;
    expect_reject(LINDY_ERR_ARG, -1, 1);
    g_p = lindy_params_quattro;
    g_p.nacelle[3].dir_sign = 2;
    expect_reject(LINDY_ERR_ARG, -1, 3);
    g_p = lindy_params_quattro;
    g_p.xe0[2] = 1; /* not normal to z_e */
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p = lindy_params_quattro;
    g_p.coulomb_band_radps = 0;
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p = lindy_params_delta;
    g_p.leg[0].lower.inertia_kgm2[1] *= 2; /* the parallelogram must be axisymmetric */
    expect_reject(LINDY_ERR_ARG, 0, -1);
    g_p = lindy_params_quattro;
    g_p.camera.rot[0] = 2; /* not a rotation */
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p = lindy_params_quattro;
    g_p.camera.fx = 0;
    expect_reject(LINDY_ERR_ARG, -1, -1);
    /* pose_mask: empty, beyond the four coordinates, not one actuator per coordinate, and a held
     * coordinate whose workspace is not the home value */
    g_p = lindy_params_quattro;
    g_p.pose_mask = 0;
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p.pose_mask = 0x1Fu;
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p = lindy_params_three_rrr;
    g_p.pose_mask = LINDY_POSE_MASK_ALL;
    expect_reject(LINDY_ERR_ARG, -1, -1);
    g_p = lindy_params_three_rrr;
    g_p.work_max[2] = (lindy_real_t)0.01;
    expect_reject(LINDY_ERR_ARG, -1, -1);
}

/* The planar robots: their degrees of freedom in X4 order. */
static void test_pose_masks(void **state)
{
    (void)state;
    assert_int_equal(init(&lindy_params_five_bar, NULL), LINDY_OK);
    assert_int_equal(g_model.npose, 2);
    assert_int_equal(g_model.pose_idx[0], 0);
    assert_int_equal(g_model.pose_idx[1], 1);
    assert_int_equal(init(&lindy_params_three_rrr, NULL), LINDY_OK);
    assert_int_equal(g_model.npose, 3);
    assert_int_equal(g_model.pose_idx[2], 3);
    assert_int_equal(init(&lindy_params_quattro, NULL), LINDY_OK);
    assert_int_equal(g_model.npose, 4);
    /* the Orthoglide's prismatic legs: a slider (d only) driven by a force, and the parallelogram bar */
    assert_int_equal(init(&lindy_params_orthoglide, NULL), LINDY_OK);
    assert_int_equal(g_model.npose, 3);
    assert_int_equal(count_role(LINDY_ROLE_SLIDER), 3);
    assert_int_equal(count_role(LINDY_ROLE_LOWER), 3);
    for (int i = 0; i < 3; i++) {
        const lindy_ke_desc_t *sl = &g_model.ke[g_model.act_ke[i]];
        assert_int_equal(sl->role, LINDY_ROLE_SLIDER);
        assert_true(sl->comp_d >= 0 && sl->comp_x < 0 && sl->comp_th < 0);
        assert_int_equal(g_model.act_force[i], 1);
    }
    assert_int_equal(init(&lindy_params_quattro, NULL), LINDY_OK);
    for (int i = 0; i < 4; i++) assert_int_equal(g_model.act_force[i], 0);
    g_p = lindy_params_orthoglide;
    g_p.leg[1].upper.com_frac = (lindy_real_t)0.5; /* a slider's mass moves with the slide */
    expect_reject(LINDY_ERR_ARG, 1, -1);
    g_p = lindy_params_orthoglide;
    g_p.leg[2].axis[0] = 1; /* not unit */
    expect_reject(LINDY_ERR_ARG, 2, -1);
    /* end_on_tool: 0 or 1, never on the screw leg (it ends at E); the 3-RRR's legs end on its platform */
    g_p = lindy_params_three_rrr;
    g_p.leg[0].end_on_tool = 2;
    expect_reject(LINDY_ERR_ARG, 0, -1);
    g_p = lindy_params_delta;
    g_p.leg[3].end_on_tool = 1;
    expect_reject(LINDY_ERR_ARG, 3, -1);
    assert_int_equal(init(&lindy_params_three_rrr, NULL), LINDY_OK);
    for (int i = 0; i < 3; i++) assert_int_equal(g_model.end_ke[i], g_model.tool_ke);
    assert_int_equal(init(&lindy_params_quattro, NULL), LINDY_OK);
    for (int i = 0; i < 4; i++) assert_int_equal(g_model.end_ke[i], -1);
    assert_ptr_equal(lindy_params_find("orthoglide"), &lindy_params_orthoglide);
    assert_ptr_equal(lindy_params_find("five_bar"), &lindy_params_five_bar);
    assert_ptr_equal(lindy_params_find("three_rrr"), &lindy_params_three_rrr);
}

static void test_payload(void **state)
{
    (void)state;
    assert_int_equal(init(&lindy_params_quattro, NULL), LINDY_OK);
    const lindy_ke_desc_t *t = &g_model.ke[g_model.tool_ke];
    double m0 = t->mass, i0 = t->inertia[2], z0 = t->start[2];
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_set_payload(&g_model, 1.0, 0.01, -0.1));
    assert_int_equal(rc, LINDY_OK);
    assert_true(fabs(t->mass - (m0 + 1.0)) < TOL(1e-12, 1e-6));
    assert_true(fabs(t->inertia[2] - (i0 + 0.01)) < TOL(1e-12, 1e-8));
    assert_true(fabs(t->start[2] - (z0 + 1.0 * -0.1 / (m0 + 1.0))) < TOL(1e-12, 1e-6));
    /* a new payload replaces the old one */
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_set_payload(&g_model, 0, 0, 0));
    assert_int_equal(rc, LINDY_OK);
    assert_true(fabs(t->mass - m0) < TOL(1e-12, 1e-6) && fabs(t->inertia[2] - i0) < TOL(1e-12, 1e-8) &&
                fabs(t->start[2] - z0) < TOL(1e-12, 1e-7));
    assert_int_equal(lindy_model_set_payload(&g_model, -1, 0, 0), LINDY_ERR_ARG);
    assert_int_equal(lindy_model_set_payload(&g_model, (lindy_real_t)NAN, 0, 0), LINDY_ERR_NONFINITE);
    assert_int_equal(lindy_model_set_payload(NULL, 1, 0, 0), LINDY_ERR_ARG);
}

static void test_lookup_and_names(void **state)
{
    (void)state;
    assert_ptr_equal(lindy_params_find("quattro"), &lindy_params_quattro);
    assert_ptr_equal(lindy_params_find("delta"), &lindy_params_delta);
    assert_null(lindy_params_find("hexa"));
    assert_null(lindy_params_find(NULL));
    assert_string_equal(lindy_status_name(LINDY_ERR_SINGULAR), "singular");
    assert_string_equal(lindy_status_name(LINDY_OK), "ok");
    assert_string_equal(lindy_status_name(-999), "unknown");
}

/* LINDY_MAX_KC is sized to the worst element of any leg type (a nacelle bar after a
 * screw or an RSS leg: 3 blocks); the count init checks is the one the kinematics build. */
static void test_coordinate_blocks_within_capacity(void **state)
{
    (void)state;
    static lindy_kin_t k;
    const lindy_robot_params_t *ps[] = { &lindy_params_quattro, &lindy_params_delta };
    int worst = 0;
    for (int r = 0; r < 2; r++) {
        assert_int_equal(init(ps[r], NULL), LINDY_OK);
        lindy_kin_reset(&k);
        assert_int_equal(lindy_kin_ikm(&g_model, g_model.p.home, &k), LINDY_OK);
        for (int i = 0; i < g_model.nke; i++) {
            const int n = lindy_model_ke_blocks(&g_model, i);
            assert_true(n >= 1 && n <= LINDY_MAX_KC);
            lindy_ke_coords_t kc;
            LINDY_ASSERT_NO_ALLOC(lindy_ke_coordinates(&g_model, &k, i, &kc));
            assert_int_equal(kc.n, n);
            if (n > worst) worst = n;
        }
    }
    assert_int_equal(worst, LINDY_MAX_KC);
    assert_int_equal(lindy_model_ke_blocks(&g_model, -1), LINDY_ERR_ARG);
    assert_int_equal(lindy_model_ke_blocks(&g_model, g_model.nke), LINDY_ERR_ARG);
    assert_int_equal(lindy_model_ke_blocks(NULL, 0), LINDY_ERR_ARG);
}

/* The counting allocator behind LINDY_ASSERT_NO_ALLOC must see a real allocation. */
static void test_alloc_counter_counts(void **state)
{
    (void)state;
    if (!alloc_count_enabled()) skip(); /* compiled out under the sanitizers; the plain build checks it */
    void *(*volatile alloc)(size_t) = malloc;
    long before = alloc_count_get();
    void *p = alloc(64);
    assert_non_null(p);
    assert_int_equal(alloc_count_get() - before, 1);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_quattro_decomposition),  cmocka_unit_test(test_delta_decomposition),
        cmocka_unit_test(test_rejects_bad_parameters), cmocka_unit_test(test_payload), cmocka_unit_test(test_pose_masks),
        cmocka_unit_test(test_lookup_and_names),      cmocka_unit_test(test_alloc_counter_counts),
        cmocka_unit_test(test_coordinate_blocks_within_capacity),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
