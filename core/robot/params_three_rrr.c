/* 3-RRR parameter set (thesis appendix A.3): a planar platform on three
 * R-R-R legs, moving in x, y and turning about z (A.84). The thesis gives
 * the structure and no numbers; every value is [chosen], of a small
 * symmetric 3-RRR: base and platform equilateral triangles (A.3.1).
 *
 * Each leg is an upper bar [P_i A_i] turned by its motor and a lower bar
 * [A_i B_i] (bar-type elements, A.3.2): in lindy's terms an R-(S-S)2 leg
 * with one rod (rod_spacing 0). The platform's leg ends B_i = E + r_x x_e +
 * r_y y_e turn with it (A.12, the closure (A.94)), and the platform is
 * lindy's tool element, spinning about z_e at theta-dot (kappa = 1): the
 * thesis splits it into three virtual bar elements [B_i E] (A.3.2) whose
 * masses and inertias sum to the same rigid body. pose_mask is [x, y,
 * theta]: the mechanism lies in the base's x-y plane, so z is held and the
 * structure carries the weight.
 *
 * Layout: motors at azimuth 90, 210, 330 deg, radius 0.3 m, axes along +z_o;
 * upper and lower bars 0.2 m; the platform's joints at radius 0.06 m on the
 * same azimuths at theta = 0; home E = 0, theta = 0.
 */
#include "robot_params.h"

#define C30 0.86602540378443865 /* cos 30 deg */
#define RB 0.3                  /* base joints' radius */
#define RP 0.06                 /* platform joints' radius */

#define BAR_BODY { 0.4, 0.5, { 1.0e-5, 0.4 * 0.2 * 0.2 / 12.0, 0.4 * 0.2 * 0.2 / 12.0 } }
#define ACTUATOR { 10.0, 1.0e-5, 0.32, 0.95, 1048576.0, { 0.02, 0.05 } }
#define PIN_FRICTION { 0.001, 0.005 }

/* ux, uy: the azimuth's unit vector; the zero direction points inward, to the platform */
#define LEG(ux, uy) { \
    .type = LINDY_LEG_RSS, .base_m = { RB * (ux), RB * (uy), 0.0 }, .axis = { 0.0, 0.0, 1.0 }, \
    .zero_dir = { -(ux), -(uy), 0.0 }, .upper_len_m = 0.2, .lower_len_m = 0.2, .rod_spacing_m = 0.0, \
    .rod_radius_m = 0.008, .upper = BAR_BODY, .lower = BAR_BODY, .elbow = PIN_FRICTION, .wrist = PIN_FRICTION, \
    .slide = { 0.0, 0.0 }, .end_on_tool = 1, .attach_rot_m = { RP * (ux), RP * (uy) }, \
    .attach_fix_m = { 0.0, 0.0, 0.0 }, \
    .act = ACTUATOR, .q_min_rad = -3.2, .q_max_rad = 3.2 }

const lindy_robot_params_t lindy_params_three_rrr = {
    .name = "three_rrr",
    .nleg = 3,
    .leg = { LEG(0.0, 1.0), LEG(-C30, -0.5), LEG(C30, -0.5) },
    .nnacelle = 0,
    .xe0 = { 1.0, 0.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    .amplification = 1.0,
    /* the platform: 0.6 kg, a plate of radius 0.08 m: m r^2 / 2 about z_e, m r^2 / 4 about x_e and y_e */
    .tool = { 0.6, 0.5, { 0.6 * 0.08 * 0.08 / 4.0, 0.6 * 0.08 * 0.08 / 4.0, 0.6 * 0.08 * 0.08 / 2.0 } },
    .tool_com_m = { 0.0, 0.0, 0.0 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    .pose_mask = 0xBu, /* x, y, theta */
    .home = { 0.0, 0.0, 0.0, 0.0 },
    .work_min = { -0.05, -0.05, 0.0, -0.3 },
    .work_max = { 0.05, 0.05, 0.0, 0.3 },
    /* A camera 0.8 m above the plane looking down on it, as the Delta's looks at its legs. */
    .camera = { 1024, 1024, 800.0, 800.0, 511.5, 511.5, 0.0, 0.0, { 0.0, 0.0, 0.8 },
                { 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0 } },
};
