/* Gough-Stewart parameter set (thesis appendix A.1): six S-P-S legs between
 * a fixed base and a platform that turns freely. The thesis gives the
 * structure and no numbers; every value is [chosen], of the size of a
 * laboratory hexapod (a base of 0.8 m, legs of about 0.57 m).
 *
 * The 6-6 arrangement: base joints A_i on a circle of 0.4 m in the plane
 * z = 0, in pairs at 120 k -/+ 12 deg; platform joints b_i on a circle of
 * 0.2 m in the platform's plane through E, at 120 k -/+ 48 deg, so that each
 * pair of legs from one base pair spreads to two platform pairs. At home E is
 * 0.5 m above O and R is the identity: every leg is 0.566 m long.
 *
 * Each leg is a cylinder of 0.35 m on a ball joint at A_i and a piston of
 * 0.35 m that slides in it and ends on a ball joint at B_i (A.1.1: the
 * telescopic element [A_i B_i] made of its two bodies). A ball screw in the
 * cylinder drives the length. The ball joints are frictionless: a ball joint
 * cannot hold the leg's spin about its own axis, which (A.4) leaves out of
 * the state, and friction in it would turn that spin into a torque on the
 * platform the model does not have. The platform is lindy's tool element
 * at E, with its mass centre at E (A.1.4).
 */
#include "robot_params.h"

#if LINDY_WITH_FREE_ROTATION

#define CYL 0.35    /* cylinder length l_c, from A_i */
#define PISTON 0.35 /* piston length l_p, to B_i */

/* The cylinder: 1.2 kg, a tube of 0.025 m radius, its mass centre halfway along it. */
#define CYL_BODY { 1.2, 0.5, { 1.2 * 0.025 * 0.025 / 2.0, 1.2 * (3.0 * 0.025 * 0.025 + CYL * CYL) / 12.0, \
                               1.2 * (3.0 * 0.025 * 0.025 + CYL * CYL) / 12.0 } }
/* The piston: 0.6 kg, a rod of 0.012 m radius, its mass centre halfway along it. */
#define PISTON_BODY { 0.6, 0.5, { 0.6 * 0.012 * 0.012 / 2.0, 0.6 * (3.0 * 0.012 * 0.012 + PISTON * PISTON) / 12.0, \
                                  0.6 * (3.0 * 0.012 * 0.012 + PISTON * PISTON) / 12.0 } }
/* A 400 W servo on a ball screw of 10 mm lead: 2 pi / 0.01 rad per metre, rated 1.27 Nm and peak
 * 3.8 Nm motor side (800 N and 2400 N on the leg), 3e-5 kg m^2 of rotor and screw (11.8 kg on the
 * leg); viscous 50 N s/m and 10 N of dry friction on the leg. */
#define ACTUATOR { 628.31853071795865, 3.0e-5, 1.27, 3.8, 1048576.0, { 50.0, 10.0 } }
#define BALL { 0.0, 0.0 }

#define LEG(ax, ay, bx, by) { \
    .type = LINDY_LEG_SPS, .base_m = { ax, ay, 0.0 }, .axis = { 0.0, 0.0, 0.0 }, .zero_dir = { 0.0, 0.0, 0.0 }, \
    .upper_len_m = CYL, .lower_len_m = PISTON, .rod_spacing_m = 0.0, .rod_radius_m = 0.012, \
    .upper = CYL_BODY, .lower = PISTON_BODY, .elbow = BALL, .wrist = BALL, .slide = { 0.0, 0.0 }, \
    .end_on_tool = 1, .attach_rot_m = { bx, by, 0.0 }, .attach_fix_m = { 0.0, 0.0, 0.0 }, \
    .act = ACTUATOR, .q_min_rad = 0.42, .q_max_rad = 0.68 }

const lindy_robot_params_t lindy_params_gough_stewart = {
    .name = "gough_stewart",
    .nleg = 6,
    .leg = {
    LEG(0.391259040294, -0.083164676327, 0.133826121272, -0.148628965095),
    LEG(0.391259040294, 0.083164676327, 0.133826121272, 0.148628965095),
    LEG(-0.123606797750, 0.380422606518, 0.061803398875, 0.190211303259),
    LEG(-0.267652242544, 0.297257930191, -0.195629520147, 0.041582338164),
    LEG(-0.267652242544, -0.297257930191, -0.195629520147, -0.041582338164),
    LEG(-0.123606797750, -0.380422606518, 0.061803398875, -0.190211303259)
    },
    .nnacelle = 0,
    .free_rotation = 1,
    .xe0 = { 1.0, 0.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    .amplification = 1.0,
    /* the platform: a disc of 6 kg, 0.25 m radius and 0.03 m thick */
    .tool = { 6.0, 0.5, { 6.0 * (3.0 * 0.25 * 0.25 + 0.03 * 0.03) / 12.0, 6.0 * (3.0 * 0.25 * 0.25 + 0.03 * 0.03) / 12.0,
                          6.0 * 0.25 * 0.25 / 2.0 } },
    .tool_com_m = { 0.0, 0.0, 0.0 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    .pose_mask = LINDY_POSE_MASK_ALL,
    .home = { 0.0, 0.0, 0.5, 0.0 },
    /* E in a box of 0.2 m about home; the platform turns at most 0.3 rad from home */
    .work_min = { -0.1, -0.1, 0.42, -0.3 },
    .work_max = { 0.1, 0.1, 0.58, 0.3 },
    /* A camera 0.1 m below the base's centre, looking up through it [chosen]: the pistons point
     * across its rays (a camera above the platform sees them almost end-on, and from one image
     * of their edges finds the pose ten times worse, tests/core/test_gough_stewart.c). They span
     * 18-33 deg off its axis, inside its 40 deg half field; the cylinders lie outside it. */
    .camera = { 1024, 1024, 600.0, 600.0, 511.5, 511.5, 0.0, 0.0, { 0.0, 0.0, -0.1 },
                { 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0 } },
};

#endif /* LINDY_WITH_FREE_ROTATION */
