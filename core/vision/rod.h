/* The rods of the legs as the camera sees them: one geometry for the
 * observer (its image rows, 3.79), the edge-space law (its measured edges,
 * 3.3.4.3) and the ROI prediction (its windows, 3.48-3.49), so that all three
 * look at the same cylinders.
 *
 * A Quattro leg's forearm is a parallelogram of two rods either side of the
 * A-B line, along the leg's axis z_pi, rod_spacing_m apart; rod 0 lies on the
 * -z_pi side. Every function takes the kinematics of the pose in k (after
 * lindy_kin_ikm; lindy_rod_edges also after lindy_kin_dkm1).
 *
 * Only the parallelogram legs show rods. The Delta's screw leg [P4 E] (A.2)
 * shows none: its shaft's edges depend on E alone, which the three
 * parallelograms already give, never on the tool angle it drives, and a
 * camera on the tool axis (the Delta's, params_delta.c) sees it end-on. The
 * observer takes that angle from the screw motor's encoder instead (encoder
 * fusion, thesis 5.2.2). The functions below other than lindy_rod_count need
 * a leg with rods.
 */
#ifndef LINDY_VISION_ROD_H
#define LINDY_VISION_ROD_H

#include "kin/kin.h"
#include "robot/model.h"
#include "vision/camera.h"
#include "vision/edge_kin.h"

/** Rods leg `leg` shows the camera: 2 for an R-(S-S)2 leg, 0 for any other or a bad index. */
int lindy_rod_count(const lindy_model_t *m, int leg);

/** Base-frame point on the axis of rod `rod` of leg `leg` at its leg end B. */
void lindy_rod_end(const lindy_model_t *m, const lindy_kin_t *k, int leg, int rod, lindy_real_t b[3]);

/** Both ends of the rod's axis, at the elbow A and at B, base frame. */
void lindy_rod_points(const lindy_model_t *m, const lindy_kin_t *k, int leg, int rod, lindy_real_t a[3], lindy_real_t b[3]);

/**
 * The rod's image edges and their pose-velocity maps (lindy_edge_kin, 1.97-1.99, 3.8-3.11),
 * with L_B X4 = L_B6 6T4 (2.141, 3.79) for its end B. LINDY_OK or lindy_edge_kin's error.
 */
int lindy_rod_edges(const lindy_model_t *m, const lindy_camera_t *cam, const lindy_kin_t *k, int leg, int rod,
                    lindy_edge_kin_t *ek);

#endif /* LINDY_VISION_ROD_H */
