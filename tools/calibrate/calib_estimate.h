/* lindy-calibrate's estimate from a set of poses (thesis 4.1.3): the linear
 * solution (4.1)-(4.8), the non-linear refinement started from it and from
 * the prior camera (the lower residual kept), the intrinsics refined as
 * [calibration] intrinsics says, and the coarse-to-fine correction
 * (4.9)-(4.11) of the believed camera, which the tool reports beside.
 *
 * intrinsics = auto refines all five intrinsics (focal, principal point, k1)
 * and keeps them only when one of them moved LINDY_CALIB_AUTO_SIGMAS of its
 * standard deviations from the believed value; otherwise the mounting is
 * estimated alone from the believed intrinsics (README "Vision",
 * calibration: refining exact intrinsics trades the mounting's depth for
 * the focal length's noise).
 *
 * The refinement's scratch (0.8 MB) is this module's own: one estimate at a
 * time.
 */
#ifndef LINDY_TOOLS_CALIB_ESTIMATE_H
#define LINDY_TOOLS_CALIB_ESTIMATE_H

#include "calib_c2f.h"
#include "calib_collect.h"
#include "calib_linear.h"
#include "calib_refine.h"

#define LINDY_CALIB_RAD_PER_DEG (3.14159265358979323846 / 180.0)
#define LINDY_CALIB_INTR_ALL (LINDY_CALIB_FREE_FOCAL | LINDY_CALIB_FREE_PP | LINDY_CALIB_FREE_K1)

/** [calibration] intrinsics = auto keeps the refined intrinsics when one of them is this many of its standard deviations from
 * the believed value. With the believed intrinsics exact, seeds 1-5 of the short set gave 1.1-3.1 (the noise is
 * correlated along an edge, so the sigmas are optimistic), and refining them anyway moved the mounting 0.4-1.7 mm
 * where the extrinsics alone were within 0.18 mm; 0.5 % focal, 3 px, 0.005 k1 off gave 12.9-20. */
#define LINDY_CALIB_AUTO_SIGMAS 5.0

/** One estimate. */
typedef struct {
    int rc_lin, rc_ref;
    lindy_calib_linear_t lin;
    lindy_camera_params_t cam; /* the refined camera */
    lindy_calib_refine_t *ref;
    const char *start;         /* which start the refinement kept */
    unsigned free_intr;        /* the intrinsics the kept refinement estimated */
    double intr_z;             /* intrinsics = auto: largest |refined - believed| / sigma of the intrinsics, else NAN */
} lindy_calib_est_t;

/** The estimate from prior (the refinement's second start) with the intrinsics free_intr (LINDY_CALIB_FREE_*),
 *  judged against believed when intr_auto; the kept refinement in buf, e->ref = buf. */
void lindy_calib_estimate(const lindy_calib_set_t *s, const lindy_camera_params_t *prior, const lindy_camera_params_t *believed,
                          unsigned free_intr, int intr_auto, lindy_calib_refine_t *buf, lindy_calib_est_t *e);

/** 1 when the refinement gave a camera (converged, or stopped at its iteration bound). */
int lindy_calib_est_ok(const lindy_calib_est_t *e);

/**
 * The coarse-to-fine correction (4.9)-(4.11) of the believed camera: per reached hold of col, the position
 * the edges give through the believed camera against the encoders' (theta the encoders'), the offset
 * between the two point sets (4.10) in off, and the corrected camera (4.11) in fine. LINDY_OK or
 * lindy_calib_c2f_offset's error; LINDY_ERR_ARG for a camera the model refuses.
 */
int lindy_calib_coarse_to_fine(const lindy_model_t *m, const lindy_calib_set_t *s, const lindy_calib_collect_t *col,
                               const lindy_camera_params_t *believed, lindy_calib_c2f_t *off, lindy_camera_params_t *fine);

/** The errors the report gives: rotation angle between two cameras, deg; distance of the optical centres, m; the
 *  larger focal difference, px; the principal points' distance, px. */
double lindy_calib_rot_err_deg(const lindy_real_t a[9], const lindy_real_t b[9]);
double lindy_calib_pos_err_m(const lindy_real_t a[3], const lindy_real_t b[3]);
double lindy_calib_focal_err_px(const lindy_camera_params_t *a, const lindy_camera_params_t *b);
double lindy_calib_center_err_px(const lindy_camera_params_t *a, const lindy_camera_params_t *b);

/** [calibration] intrinsics as written for LINDY_CALIB_FREE_* bits ("none", "focal,k1", "all", ...). */
const char *lindy_calib_intr_name(unsigned bits);

#endif /* LINDY_TOOLS_CALIB_ESTIMATE_H */
