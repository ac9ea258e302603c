/* Tests of core/vision/camera (direct undistortion) and core/la/qr_stream.
 *
 * The undistortion polynomial is checked against the exact direct model over
 * the whole sensor (pixels -> normalized -> pixels), a lens whose radial map
 * folds over is refused, and the streaming QR is checked against known
 * least-squares solutions and null vectors.
 */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <string.h>

#include "la/qr_stream.h"
#include "robot/robot_params.h"
#include "vision/camera.h"
#include "../harness/alloc_count.h"
#include "../harness/test_util.h"

typedef lindy_real_t real;

static void test_undistort_round_trip_over_sensor(void **state)
{
    (void)state;
    lindy_camera_t cam;
    int rc;
    LINDY_ASSERT_NO_ALLOC(rc = lindy_camera_init(&cam, &lindy_params_quattro.camera));
    assert_int_equal(rc, LINDY_OK);
    assert_true(cam.undist_err_px <= LINDY_CAMERA_UNDIST_TOL_PX);
    double worst = 0.0;
    for (int i = 0; i <= 64; i++)
        for (int j = 0; j <= 64; j++) {
            const real u = (real)(-0.5 + 1024.0 * i / 64.0), v = (real)(-0.5 + 1024.0 * j / 64.0);
            real xy[2], uv[2];
            lindy_camera_pixel_to_norm(&cam, u, v, xy);
            lindy_camera_norm_to_pixel(&cam, xy[0], xy[1], uv);
            const double e = hypot((double)(uv[0] - u), (double)(uv[1] - v));
            if (e > worst) worst = e;
        }
    print_message("undistortion: fit %.2e px, round trip over the sensor %.2e px\n", (double)cam.undist_err_px, worst);
#ifdef LINDY_REAL_FLOAT
    assert_true(worst < 2e-3);
#else
    assert_true(worst < 1e-3);
#endif
    /* Barrel distortion pulls the corner inward, so its undistorted radius is larger. */
    real xy[2];
    lindy_camera_pixel_to_norm(&cam, (real)-0.5, (real)-0.5, xy);
    assert_true(hypot((double)xy[0], (double)xy[1]) > (double)cam.rd_max);
}

static void test_projection_matches_the_parameter_model(void **state)
{
    (void)state;
    lindy_camera_t cam;
    assert_int_equal(lindy_camera_init(&cam, &lindy_params_quattro.camera), LINDY_OK);
    /* Camera looks down -z_o with image x along x_o and image y along -y_o. */
    const real p[3] = { (real)0.05, (real)0.02, (real)-0.42 };
    real uv[2];
    assert_int_equal(lindy_camera_project(&cam, p, uv), LINDY_OK);
    const double x = 0.05 / 0.40, y = -0.02 / 0.40, r2 = x * x + y * y;
    const double s = 1.0 - 0.05 * r2 + 0.01 * r2 * r2;
    assert_true(fabs((double)uv[0] - (512.0 * x * s + 511.5)) < 1e-4);
    assert_true(fabs((double)uv[1] - (512.0 * y * s + 511.5)) < 1e-4);
    const real behind[3] = { 0, 0, (real)0.5 };
    assert_int_equal(lindy_camera_project(&cam, behind, uv), LINDY_ERR_SINGULAR);
}

static void test_plane_image_line(void **state)
{
    (void)state;
    lindy_camera_t cam;
    assert_int_equal(lindy_camera_init(&cam, &lindy_params_quattro.camera), LINDY_OK);
    /* The plane through the optical centre and the 3-D line c(t) = P + t d, in the distorted corner region. */
    const double P[3] = { 0.25, 0.2, 0.4 }, dir[3] = { 0.6, -0.8, 0.0 };
    const double nn[3] = { P[1] * dir[2] - P[2] * dir[1], P[2] * dir[0] - P[0] * dir[2], P[0] * dir[1] - P[1] * dir[0] };
    const double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    const real n[3] = { (real)(nn[0] / len), (real)(nn[1] / len), (real)(nn[2] / len) };
    real uv0[2];
    lindy_camera_norm_to_pixel(&cam, (real)(P[0] / P[2]), (real)(P[1] / P[2]), uv0);
    real line[3];
    assert_int_equal(lindy_camera_plane_to_pixel_line(&cam, n, uv0[0] + 3, uv0[1] - 2, 20, line), LINDY_OK);
    assert_true(fabs(hypot((double)line[0], (double)line[1]) - 1.0) < 1e-6);
    /* The curved image stays within a small sagitta of the tangent over a 48 px window. */
    double worst = 0;
    for (int i = -10; i <= 10; i++) {
        const double t = 0.002 * i;
        const double c[3] = { P[0] + t * dir[0], P[1] + t * dir[1], P[2] + t * dir[2] };
        real uv[2];
        lindy_camera_norm_to_pixel(&cam, (real)(c[0] / c[2]), (real)(c[1] / c[2]), uv);
        if (hypot((double)(uv[0] - uv0[0]), (double)(uv[1] - uv0[1])) > 24) continue;
        worst = fmax(worst, fabs((double)(line[0] * uv[0] + line[1] * uv[1] + line[2])));
    }
    print_message("tangent image line: worst distance %.4f px over +-24 px\n", worst);
    assert_true(worst < 0.06);
    /* Orientation: a point on the positive side of the plane is on the positive side of the line. */
    const double q[3] = { P[0] + 0.01 * n[0], P[1] + 0.01 * n[1], P[2] + 0.01 * n[2] };
    real uq[2];
    lindy_camera_norm_to_pixel(&cam, (real)(q[0] / q[2]), (real)(q[1] / q[2]), uq);
    assert_true((double)(line[0] * uq[0] + line[1] * uq[1] + line[2]) > 0.0);
    const real flat[3] = { 0, 0, 1 };
    assert_int_equal(lindy_camera_plane_to_pixel_line(&cam, flat, 500, 500, 20, line), LINDY_ERR_SINGULAR);
}

static void test_bad_cameras_refused(void **state)
{
    (void)state;
    lindy_camera_t cam;
    lindy_camera_params_t p = lindy_params_quattro.camera;
    p.k1 = (real)-0.6; /* r (1 - 0.6 r^2) folds back at r = 0.75, inside the sensor */
    p.k2 = 0;
    assert_int_equal(lindy_camera_init(&cam, &p), LINDY_ERR_SINGULAR);
    p = lindy_params_quattro.camera;
    p.fx = 0;
    assert_int_equal(lindy_camera_init(&cam, &p), LINDY_ERR_ARG);
    p = lindy_params_quattro.camera;
    p.rot[4] = (real)NAN;
    assert_int_equal(lindy_camera_init(&cam, &p), LINDY_ERR_NONFINITE);
    assert_int_equal(lindy_camera_init(NULL, &p), LINDY_ERR_ARG);
    /* A strong lens the polynomial cannot follow within the tolerance: refused, error reported. */
    p = lindy_params_quattro.camera;
    p.k1 = (real)-0.2;
    p.k2 = (real)0.05;
    assert_int_equal(lindy_camera_init(&cam, &p), LINDY_ERR_NOT_CONVERGED);
    assert_true(cam.undist_err_px > LINDY_CAMERA_UNDIST_TOL_PX);
}

static void test_qr_stream_least_squares(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 7);
    lindy_qrs_t q;
    assert_int_equal(lindy_qrs_reset(&q, 3), LINDY_OK);
    const double x_true[3] = { 0.3, -1.2, 2.5 };
    for (int i = 0; i < 40; i++) {
        const real a[3] = { (real)test_rng_uniform(&rng, -1, 1), (real)test_rng_uniform(&rng, -1, 1), 1 };
        const real b = (real)(a[0] * x_true[0] + a[1] * x_true[1] + a[2] * x_true[2]);
        lindy_qrs_add(&q, a, b, (real)test_rng_uniform(&rng, 0.5, 2.0));
    }
    real x[3];
    assert_int_equal(lindy_qrs_solve(&q, (real)1e-10, x), LINDY_OK);
    for (int k = 0; k < 3; k++) assert_true(fabs((double)x[k] - x_true[k]) < 1e-5);
    assert_true((double)lindy_qrs_residual(&q) < 1e-5);
    /* Two rows for three unknowns: singular. */
    assert_int_equal(lindy_qrs_reset(&q, 3), LINDY_OK);
    const real r1[3] = { 1, 0, 0 }, r2[3] = { 0, 1, 0 };
    lindy_qrs_add(&q, r1, 1, 1);
    lindy_qrs_add(&q, r2, 1, 1);
    assert_int_equal(lindy_qrs_solve(&q, (real)1e-10, x), LINDY_ERR_SINGULAR);
    assert_int_equal(lindy_qrs_reset(&q, 0), LINDY_ERR_ARG);
    assert_int_equal(lindy_qrs_reset(&q, LINDY_QRS_MAX_COLS + 1), LINDY_ERR_ARG);
}

static void test_qr_stream_null_vector_of_collinear_points(void **state)
{
    (void)state;
    /* Points on 0.6 x - 0.8 y + 0.25 = 0: exactly rank 2, and with noise. */
    for (int noisy = 0; noisy < 2; noisy++) {
        test_rng_t rng;
        test_rng_seed(&rng, 11);
        lindy_qrs_t q;
        assert_int_equal(lindy_qrs_reset(&q, 3), LINDY_OK);
        real h[3];
        assert_true((double)lindy_qrs_null(&q, h) < 0.0);
        for (int i = 0; i < 20; i++) {
            const double t = -1.0 + 0.1 * i, e = noisy ? test_rng_uniform(&rng, -1e-4, 1e-4) : 0.0;
            const double x = 0.8 * t - 0.6 * 0.25 + 0.6 * e, y = 0.6 * t + 0.8 * 0.25 - 0.8 * e;
            const real row[3] = { (real)x, (real)y, 1 };
            lindy_qrs_add(&q, row, 0, 1);
        }
        const real s = lindy_qrs_null(&q, h);
        const double nrm = sqrt(0.6 * 0.6 + 0.8 * 0.8 + 0.25 * 0.25);
        const double sign = (h[0] > 0) ? 1.0 : -1.0;
        assert_true(fabs(sign * (double)h[0] - 0.6 / nrm) < 1e-4);
        assert_true(fabs(sign * (double)h[1] + 0.8 / nrm) < 1e-4);
        assert_true(fabs(sign * (double)h[2] - 0.25 / nrm) < 1e-4);
        assert_true((double)s < (noisy ? 1e-3 : 1e-5));
    }
}

static void test_qr_stream_householder_matches_givens(void **state)
{
    (void)state;
    test_rng_t rng;
    test_rng_seed(&rng, 21);
    real A[30][3];
    lindy_qrs_t g, h;
    assert_int_equal(lindy_qrs_reset(&g, 3), LINDY_OK);
    for (int i = 0; i < 30; i++) {
        for (int k = 0; k < 3; k++) A[i][k] = (real)test_rng_uniform(&rng, -1, 1);
        lindy_qrs_add(&g, A[i], 0, 1);
    }
    assert_int_equal(lindy_qrs_from_rows(&h, &A[0][0], 30, 3), LINDY_OK);
    /* R is unique up to the sign of each row. */
    for (int i = 0; i < 3; i++) {
        const double sg = ((g.r[i][i] > 0) == (h.r[i][i] > 0)) ? 1.0 : -1.0;
        for (int j = i; j < 3; j++) assert_true(fabs((double)g.r[i][j] - sg * (double)h.r[i][j]) < 1e-5);
    }
    real xg[3], xh[3];
    const double sg_ = (double)lindy_qrs_null(&g, xg), sh = (double)lindy_qrs_null(&h, xh);
    assert_true(fabs(sg_ - sh) < 1e-5);
    assert_true(fabs(fabs((double)(xg[0] * xh[0] + xg[1] * xh[1] + xg[2] * xh[2])) - 1.0) < 1e-5);
    assert_int_equal(lindy_qrs_from_rows(&h, &A[0][0], 0, 3), LINDY_ERR_ARG);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_undistort_round_trip_over_sensor),
        cmocka_unit_test(test_projection_matches_the_parameter_model),
        cmocka_unit_test(test_plane_image_line),
        cmocka_unit_test(test_bad_cameras_refused),
        cmocka_unit_test(test_qr_stream_least_squares),
        cmocka_unit_test(test_qr_stream_null_vector_of_collinear_points),
        cmocka_unit_test(test_qr_stream_householder_matches_givens),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
