/* Five-bar parameter set: the 2-dof planar RRR-RR mechanism (2BB) that
 * chapter 2 works through by hand (thesis Fig. 2.6, (2.80)-(2.98), Tables
 * 2.1-2.2). The thesis gives its structure and no numbers; every value is
 * [chosen], of a desktop five-bar (a pick-and-place or drawing arm).
 *
 * Two legs, each a motorised bar [P_i A_i] and a bar [A_i E] (two bar-type
 * elements, (2.20)), both lower bars ending at E; in lindy's terms an
 * R-(S-S)2 leg with one rod (rod_spacing 0) and B_i = E. The mechanism lies
 * in the base's x-y plane with the motor axes along z_o, so it moves in
 * [x, y] (pose_mask) and the structure carries its weight. The thesis's
 * pseudo moving platform, one of the lower bars (Fig. 2.6), is lindy's tool
 * element at E: a 50 g holder that only translates (theta is not a dof).
 *
 * Layout: motors at (-0.1, 0) and (0.1, 0); upper bars 0.2 m, lower bars
 * 0.3 m; home E = (0, 0.3), the elbows out. Axes: leg 1 along -z_o and leg 2
 * along +z_o, which with zero directions -x_o and +x_o puts both elbows on
 * the outer side (leg_rss.c's branch).
 */
#include "robot_params.h"

/* Bars of 0.5 kg / 0.2 m and 0.3 kg / 0.3 m, homogeneous: m l^2 / 12 about the transverse axes. */
#define UPPER_BODY { 0.5, 0.5, { 1.0e-5, 0.5 * 0.2 * 0.2 / 12.0, 0.5 * 0.2 * 0.2 / 12.0 } }
#define LOWER_BODY { 0.3, 0.5, { 1.0e-5, 0.3 * 0.3 * 0.3 / 12.0, 0.3 * 0.3 * 0.3 / 12.0 } }
/* A 100 W servo with a gear of 10: rated 0.32 Nm, peak 0.95 Nm motor side, a 20-bit encoder. */
#define ACTUATOR { 10.0, 1.0e-5, 0.32, 0.95, 1048576.0, { 0.02, 0.05 } }
#define PIN_FRICTION { 0.001, 0.005 }

#define LEG(px, az, ux) { \
    .type = LINDY_LEG_RSS, .base_m = { px, 0.0, 0.0 }, .axis = { 0.0, 0.0, az }, .zero_dir = { ux, 0.0, 0.0 }, \
    .upper_len_m = 0.2, .lower_len_m = 0.3, .rod_spacing_m = 0.0, .rod_radius_m = 0.008, \
    .upper = UPPER_BODY, .lower = LOWER_BODY, .elbow = PIN_FRICTION, .wrist = PIN_FRICTION, \
    .slide = { 0.0, 0.0 }, .end_on_tool = 1, .attach_rot_m = { 0.0, 0.0 }, .attach_fix_m = { 0.0, 0.0, 0.0 }, \
    .act = ACTUATOR, .q_min_rad = -3.2, .q_max_rad = 3.2 }

const lindy_robot_params_t lindy_params_five_bar = {
    .name = "five_bar",
    .nleg = 2,
    .leg = { LEG(-0.1, -1.0, -1.0), LEG(0.1, 1.0, 1.0) },
    .nnacelle = 0,
    .xe0 = { 1.0, 0.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    .amplification = 1.0,
    .tool = { 0.05, 0.5, { 1.0e-6, 1.0e-6, 1.0e-6 } },
    .tool_com_m = { 0.0, 0.0, 0.0 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    .pose_mask = 0x3u, /* x, y */
    .home = { 0.0, 0.3, 0.0, 0.0 },
    .work_min = { -0.12, 0.2, 0.0, 0.0 },
    .work_max = { 0.12, 0.4, 0.0, 0.0 },
    /* A camera 0.8 m above the plane looking down on it, as the Delta's looks at its legs. */
    .camera = { 1024, 1024, 800.0, 800.0, 511.5, 511.5, 0.0, 0.0, { 0.0, 0.3, 0.8 },
                { 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0 } },
};
