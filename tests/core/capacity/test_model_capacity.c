/* lindy_model_init against element and component capacities compiled below
 * the shipped robots' needs. The default capacities hold the worst case
 * init can accept, so this test has a build of its own (Makefile): the
 * robot module alone, with LINDY_MAX_KE = 12 and LINDY_MAX_COMP = 11, one
 * below the Quattro's 13 and 12 and exactly the Delta's 11 and 11, and
 * without the robots that move in part of X4 (LINDY_WITH_PARTIAL_POSE = 0,
 * as the firmware is built). */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "../../../core/robot/model.h"
#include "../../harness/alloc_count.h"

#if LINDY_MAX_KE != 12 || LINDY_MAX_COMP != 11 || LINDY_WITH_PARTIAL_POSE != 0
#error "build with -DLINDY_MAX_KE=12 -DLINDY_MAX_COMP=11 -DLINDY_WITH_PARTIAL_POSE=0, as the Makefile does"
#endif

static lindy_model_t g_model;
static lindy_robot_params_t g_p;

static void expect_capacity(const char *what)
{
    lindy_model_err_t err = { -9, -9, NULL };
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(&g_model, &g_p, &err));
    assert_int_equal(rc, LINDY_ERR_CAPACITY);
    assert_int_equal(err.leg, -1);
    assert_int_equal(err.nacelle, -1);
    assert_string_equal(err.what, what);
}

static void expect_ok(int nke, int ncomp)
{
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_model_init(&g_model, &g_p, NULL));
    assert_int_equal(rc, LINDY_OK);
    assert_int_equal(g_model.nke, nke);
    assert_int_equal(g_model.ncomp, ncomp);
}

/* The Quattro without one of its two fixed nacelle bars: 12 elements. */
static void quattro_less_fixed_bar(void)
{
    g_p = lindy_params_quattro;
    int k = 0;
    while (g_p.nacelle[k].dir_sign != 0) k++;
    g_p.nacelle[k] = g_p.nacelle[g_p.nnacelle - 1];
    g_p.nnacelle--;
}

static void test_delta_fits_exactly(void **state)
{
    (void)state;
    g_p = lindy_params_delta;
    expect_ok(11, 11);
}

static void test_too_many_elements(void **state)
{
    (void)state;
    g_p = lindy_params_quattro;
    expect_capacity("element count");
}

static void test_too_many_components(void **state)
{
    (void)state;
    quattro_less_fixed_bar();
    expect_capacity("component count");
    /* one central bar fewer that moves: 11 components, at the capacity */
    for (int k = 0; k < g_p.nnacelle; k++)
        if (g_p.nacelle[k].dir_sign != 0) {
            g_p.nacelle[k].dir_sign = 0;
            break;
        }
    expect_ok(12, 11);
}

/* Built without partial poses: the five-bar, the 3-RRR and the Orthoglide are refused, and so are a
 * prismatic leg and a leg ending on the tool in a robot that moves in all four coordinates. */
static void test_partial_poses_not_built_in(void **state)
{
    (void)state;
    const lindy_robot_params_t *partial[] = { &lindy_params_five_bar, &lindy_params_three_rrr, &lindy_params_orthoglide };
    for (int r = 0; r < 3; r++) {
        g_p = *partial[r];
        expect_capacity("partial poses not built in");
    }
    lindy_model_err_t err = { -9, -9, NULL };
    g_p = lindy_params_delta;
    g_p.leg[1].type = LINDY_LEG_PRISM;
    assert_int_equal(lindy_model_init(&g_model, &g_p, &err), LINDY_ERR_CAPACITY);
    assert_int_equal(err.leg, 1);
    assert_string_equal(err.what, "prismatic legs not built in");
    g_p = lindy_params_delta;
    g_p.leg[2].end_on_tool = 1;
    assert_int_equal(lindy_model_init(&g_model, &g_p, &err), LINDY_ERR_CAPACITY);
    assert_int_equal(err.leg, 2);
    assert_string_equal(err.what, "legs ending on the tool not built in");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_partial_poses_not_built_in),
        cmocka_unit_test(test_delta_fits_exactly),
        cmocka_unit_test(test_too_many_elements),
        cmocka_unit_test(test_too_many_components),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
