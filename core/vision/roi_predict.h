/* Where to grab the next ROI of a leg (thesis 3.2.2.9, 3.48-3.49, 3.2.3.1).
 *
 * The window is centred on the image of the rod axis point B_j - d_j x_j of
 * the predicted pose (3.49). The sliding distance d_j and the rod of the
 * parallelogram are chosen so that, per the virtual robot:
 *   - the window lies inside the sensor, margin_px from its border;
 *   - the part of the rod the window covers stays end_margin_m from both of
 *     the rod's ends (the ball joints and their blurred end faces);
 *   - no other body comes within clear_px of the window: the other rods,
 *     the upper arms (radius arm_radius_m) and the nacelle, drawn as the
 *     capsules B_i B_i+1 of radius nacelle_radius_m.
 * This foresees occlusion before the ROI is grabbed, which answers the
 * thesis's question (ii) in 3.2.3.1. Candidates are tried from the preferred
 * rod and the preferred point of its free span outward, nslide per rod; the
 * first that passes is taken.
 *
 * Which rod and which point are preferred is the visit schedule
 * (lindy_roipred_schedule). A window 48 px wide holds one rod, and its 48 px
 * of contour fix the contour's offset well but its direction poorly; the
 * depth of a leg, and so z and theta of the nacelle, then rests on the rod's
 * apparent width alone. The ALTERNATE schedule visits the two rods of a leg in
 * turn (their 80 mm spacing gives the depth by parallax) and each rod near
 * both ends of its visible span (the long lever fixes its direction), so that
 * four visits of a leg see both rods at both ends. FIXED keeps the thesis's
 * one rod at the middle of its span (3.2.3.1).
 */
#ifndef LINDY_ROI_PREDICT_H
#define LINDY_ROI_PREDICT_H

#include "kin/kin.h"
#include "lindy_types.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"

#define LINDY_ROIPRED_MAX_SLIDE 32

typedef enum { LINDY_ROIPRED_FIXED = 0, LINDY_ROIPRED_ALTERNATE = 1 } lindy_roipred_schedule_t;

typedef struct {
    int roi_w, roi_h;            /**< window, 8 .. 128 px (48) */
    lindy_roipred_schedule_t schedule; /**< which rod and point a visit prefers (ALTERNATE) */
    int margin_px;               /**< from the sensor border, >= 0 (2) */
    lindy_real_t end_margin_m;   /**< from the rod's ends, >= 0 (0.02) */
    lindy_real_t clear_px;       /**< clearance of other bodies, >= 0 (3) */
    lindy_real_t arm_radius_m;   /**< upper-arm capsule (0.02) */
    lindy_real_t nacelle_radius_m; /**< nacelle capsules (0.02) */
    int nslide;                  /**< candidate d_j per rod, 1 .. LINDY_ROIPRED_MAX_SLIDE (9) */
} lindy_roipred_opts_t;

typedef struct {
    int leg, rod;
    lindy_real_t d_m;            /**< d_j of (3.49) */
    int x, y, w, h;              /**< window: columns x .. x+w-1, rows y .. y+h-1 */
    lindy_real_t center_uv[2];   /**< image of B_j - d_j x_j, px */
    lindy_real_t pred[2][3];     /**< predicted contour lines, left and right, for lindy_edge_fit() */
    lindy_real_t n[2][3];        /**< their interpretation-plane normals (1.97-1.98) */
    int tried;                   /**< candidates tested */
} lindy_roipred_t;

void lindy_roipred_defaults(lindy_roipred_opts_t *o);

/**
 * The preferred rod and slide point of a leg's visit number `visit` (0, 1, ...
 * counted per leg), given the rod of its previous visit (`last_rod`, 0 or 1).
 * *frac is the place along the free span of d_j: 0 next to the rod's lower
 * end B_j, 1 next to its upper end. FIXED: last_rod at 0.5 (a rod that had to
 * be swapped for occlusion stays swapped). ALTERNATE: the other rod than last
 * time, the upper end on visits 0 and 1 mod 4 and the lower end on visits 2
 * and 3.
 */
void lindy_roipred_schedule(const lindy_roipred_opts_t *o, long visit, int last_rod, int *rod,
                            lindy_real_t *frac);
int lindy_roipred_check_opts(const lindy_roipred_opts_t *o, const lindy_camera_t *cam);

/**
 * The window for leg `leg` at the predicted pose (3.48 is the caller's: see
 * lindy_obs_predict()), trying rod pref_rod first and, on each rod, the
 * point pref_frac of its free span first (see lindy_roipred_schedule). k is
 * scratch for the IKM. Returns LINDY_OK,
 * LINDY_ERR_ARG (also for a leg without rods, vision/rod.h), an IKM code, or LINDY_ERR_UNREACHABLE when no candidate is
 * inside the sensor and free (out->tried says how many were tried).
 */
int lindy_roi_predict(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                      const lindy_real_t pose[LINDY_NPOSE], int leg, int pref_rod, lindy_real_t pref_frac,
                      lindy_kin_t *k, lindy_roipred_t *out);

/**
 * The window on the piston of S-P-S leg `leg` (the Gough-Stewart, A.1) at the pose whose
 * kinematics k holds (lindy_kin_ikm_se3): centred on B - d x_a (3.49) with d from the middle
 * of the piston's part out of the cylinder outward, nslide candidates, inside the sensor and
 * clear of the other legs' shafts, as lindy_roi_predict places one on a rod (rod 0). Returns
 * LINDY_OK, LINDY_ERR_ARG (not an S-P-S leg), or LINDY_ERR_UNREACHABLE (no candidate fits).
 */
int lindy_roi_predict_piston(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_roipred_opts_t *o,
                             const lindy_kin_t *k, int leg, lindy_roipred_t *out);

/**
 * How much wider the fitted contour pair is than the predicted one, px: the two sides' offsets
 * from their predicted lines, each measured outward (away from the other line), summed at the
 * window's centre. A shift or a turn of the whole rod's image (a prediction that lags) moves
 * both sides alike and leaves it near 0; another body's border taken for one side does not.
 * *worse gets the side farther from its prediction. 0 and *worse = -1 unless both sides were
 * found.
 */
lindy_real_t lindy_roipred_width_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                          const lindy_edge_result_t *fit, int *worse);

/**
 * How far side s's fitted line lies from its predicted one: the distance, px, of the fitted
 * line's foot point from the window's centre to the predicted line; -1 when the side was not
 * found or its line does not cross the window.
 */
lindy_real_t lindy_roipred_side_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                         const lindy_edge_result_t *fit, int s);

/**
 * The prediction error of a fitted window (thesis Fig. 4.15): the largest
 * distance, at the window's centre, between a predicted contour line and the
 * fitted one of the same side, in pixels; -1 when no side was fitted.
 */
lindy_real_t lindy_roipred_error_px(const lindy_camera_t *cam, const lindy_roipred_t *pr,
                                    const lindy_edge_result_t *fit);

#endif /* LINDY_ROI_PREDICT_H */
