/* Orthoglide parameter set (thesis appendix A.4): three P-R-Pa-R legs whose
 * slides are orthogonal, carrying a platform that the parallelograms keep
 * translating (A.4.1). The thesis gives the structure and no numbers; every
 * value is [chosen], of the size of the Orthoglide prototype (a cube-like
 * workspace of about 0.2 m, parallelograms of about 0.3 m).
 *
 * Leg i slides along the base axis u_i (x_o, y_o, z_o); the slider carries a
 * parallelogram bar of 0.31 m to the platform's joint C_i = E - 0.04 u_i. The
 * constant parts of (A.129), [A_i B_i] and [C_i E], are folded into P_i and
 * c_i. At home (E = 0) every bar lies along its slide, the isotropic
 * configuration of the Orthoglide's design, where x_b^T x_p of (A.132) is 1.
 * The platform is lindy's tool element at E and only translates (pose_mask
 * [x, y, z]); the z slide carries the weight.
 */
#include "robot_params.h"

#define RAIL 0.6  /* P_i: the rail's origin, 0.6 m behind E along -u_i */
#define BAR 0.31  /* parallelogram length l_b */
#define PLAT 0.04 /* platform joint C_i, 0.04 m from E toward the slider */

/* A carriage of 1 kg (its mass centre moves with the slide), the two rods of 0.2 kg each. */
#define SLIDER_BODY { 1.0, 1.0, { 1.0e-3, 1.0e-3, 1.0e-3 } }
#define BAR_BODY { 0.4, 0.5, { 0.4 * 0.006 * 0.006, 0.4 * (0.006 * 0.006 / 2.0 + BAR * BAR / 12.0), \
                               0.4 * (0.006 * 0.006 / 2.0 + BAR * BAR / 12.0) } }
/* A 200 W servo on a ball screw of 20 mm lead: 2 pi / 0.02 rad per metre, rated 0.64 Nm and peak
 * 1.9 Nm motor side (200 N and 600 N on the slide), 2e-5 kg m^2 of rotor and screw (1.97 kg on the
 * slide); viscous 20 N s/m and 5 N of dry friction on the slide. */
#define ACTUATOR { 314.15926535897932, 2.0e-5, 0.64, 1.9, 1048576.0, { 20.0, 5.0 } }
#define BALL_FRICTION { 0.002, 0.01 }

#define LEG(ux, uy, uz) { \
    .type = LINDY_LEG_PRISM, .base_m = { -RAIL * (ux), -RAIL * (uy), -RAIL * (uz) }, .axis = { ux, uy, uz }, \
    .zero_dir = { 0.0, 0.0, 0.0 }, .upper_len_m = 0.0, .lower_len_m = BAR, .rod_spacing_m = 0.06, \
    .rod_radius_m = 0.006, .upper = SLIDER_BODY, .lower = BAR_BODY, .elbow = BALL_FRICTION, .wrist = BALL_FRICTION, \
    .slide = { 0.0, 0.0 }, .end_on_tool = 1, .attach_rot_m = { 0.0, 0.0 }, \
    .attach_fix_m = { -PLAT * (ux), -PLAT * (uy), -PLAT * (uz) }, \
    .act = ACTUATOR, .q_min_rad = 0.0, .q_max_rad = 0.5 }

const lindy_robot_params_t lindy_params_orthoglide = {
    .name = "orthoglide",
    .nleg = 3,
    .leg = { LEG(1.0, 0.0, 0.0), LEG(0.0, 1.0, 0.0), LEG(0.0, 0.0, 1.0) },
    .nnacelle = 0,
    .xe0 = { 1.0, 0.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    .amplification = 1.0,
    /* the platform: 0.5 kg, a block of about 0.1 m */
    .tool = { 0.5, 0.5, { 8.0e-4, 8.0e-4, 8.0e-4 } },
    .tool_com_m = { 0.0, 0.0, 0.0 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    .pose_mask = 0x7u, /* x, y, z */
    .home = { 0.0, 0.0, 0.0, 0.0 },
    .work_min = { -0.1, -0.1, -0.1, 0.0 },
    .work_max = { 0.1, 0.1, 0.1, 0.0 },
    /* A camera 0.8 m above E looking down, along the bisector of the legs' plane [chosen]. */
    .camera = { 1024, 1024, 600.0, 600.0, 511.5, 511.5, 0.0, 0.0, { 0.0, 0.0, 0.8 },
                { 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0 } },
};
