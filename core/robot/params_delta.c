/* Delta parameter set (thesis appendix A.2): three R-(S-S)2 legs carrying a
 * translating platform and a fourth, screw-type leg [P4 E] that turns the
 * tool (A.41)-(A.44). The thesis gives no numbers for this robot; the values
 * are of the same scale as the Quattro's (DESIGN §6) and close to a
 * commercial four-axis Delta [chosen].
 *
 * Layout: motors at azimuth 90, 210, 330 deg, radius 0.2 m, axes tangential;
 * platform attachments B_i = E + 0.05 u_i; the platform is split into three
 * virtual translating elements of a third of its mass at E (2.9.1, (A.43)).
 * The screw leg runs from P4 just below the base centre to E; the tool turns
 * with theta_4 = theta (A.71), so kappa = 1.
 */
#include "robot_params.h"

#define C30 0.86602540378443865 /* cos 30 deg */

#define UPPER_BODY { 1.0, 0.5, { 1.5e-4, 1.0 * 0.35 * 0.35 / 12.0, 1.0 * 0.35 * 0.35 / 12.0 } }
#define LOWER_BODY { 0.35, 0.5, { 0.35 * 0.007 * 0.007, \
    0.35 * (0.007 * 0.007 / 2.0 + 0.8 * 0.8 / 12.0), 0.35 * (0.007 * 0.007 / 2.0 + 0.8 * 0.8 / 12.0) } }
#define ACTUATOR { 20.0, 5.0e-5, 1.3, 3.9, 1048576.0, { 0.10, 0.5 } }
#define BALL_FRICTION { 0.002, 0.01 }

#define LEG(px, py, ax, ay, ux, uy) { \
    .type = LINDY_LEG_RSS, .base_m = { px, py, 0.0 }, .axis = { ax, ay, 0.0 }, .zero_dir = { ux, uy, 0.0 }, \
    .upper_len_m = 0.35, .lower_len_m = 0.8, .rod_spacing_m = 0.06, .rod_radius_m = 0.007, \
    .upper = UPPER_BODY, .lower = LOWER_BODY, .elbow = BALL_FRICTION, .wrist = BALL_FRICTION, \
    .slide = { 0.0, 0.0 }, .attach_rot_m = { 0.0, 0.0 }, .attach_fix_m = { 0.05 * (ux), 0.05 * (uy), 0.0 }, \
    .act = ACTUATOR, .q_min_rad = -0.9, .q_max_rad = 1.75 }

#define PLATFORM_PART(i, ux, uy) { .leg = i, .dir_sign = 0, .start_m = { -0.05 * (ux), -0.05 * (uy), 0.0 }, \
    .length_m = 0.05, .body = { 0.2, 0.5, { 1.0e-4, 1.0e-4, 1.0e-4 } }, .joint = { 0.0, 0.0 } }

const lindy_robot_params_t lindy_params_delta = {
    .name = "delta",
    .nleg = 4,
    .leg = {
        LEG(0.0, 0.2, -1.0, 0.0, 0.0, 1.0),
        LEG(-0.2 * C30, -0.1, 0.5, -C30, -C30, -0.5),
        LEG(0.2 * C30, -0.1, 0.5, C30, C30, -0.5),
        /* screw leg: telescopic shaft 0.3 kg, mass centre at d/2 (A.44) */
        { .type = LINDY_LEG_SCREW, .base_m = { 0.0, 0.0, -0.02 }, .axis = { 0.0, 0.0, 1.0 },
          .zero_dir = { 1.0, 0.0, 0.0 }, .upper_len_m = 0.0, .lower_len_m = 0.0,
          .rod_spacing_m = 0.0, .rod_radius_m = 0.01,
          .upper = { 0.3, 0.5, { 2.0e-5, 0.02, 0.02 } }, .lower = { 0.0, 0.5, { 0.0, 0.0, 0.0 } },
          .elbow = { 0.0, 0.0 }, .wrist = { 0.0, 0.0 }, .slide = { 1.0, 2.0 },
          .attach_rot_m = { 0.0, 0.0 }, .attach_fix_m = { 0.0, 0.0, 0.0 },
          /* small tool-axis servo: gear 10, rotor 2e-5 kg m^2 */
          .act = { 10.0, 2.0e-5, 0.6, 1.8, 1048576.0, { 0.01, 0.05 } },
          .q_min_rad = -3.2, .q_max_rad = 3.2 },
    },
    .nnacelle = 3,
    .nacelle = { PLATFORM_PART(0, 0.0, 1.0), PLATFORM_PART(1, -C30, -0.5), PLATFORM_PART(2, C30, -0.5) },
    .xe0 = { 1.0, 0.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    .amplification = 1.0,
    .tool = { 0.1, 0.5, { 5.0e-5, 5.0e-5, 5.0e-5 } },
    .tool_com_m = { 0.0, 0.0, -0.02 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    .pose_mask = LINDY_POSE_MASK_ALL,
    .home = { 0.0, 0.0, -0.834, 0.0 },
    .work_min = { -0.15, -0.15, -0.95, -1.5 },
    .work_max = { 0.15, 0.15, -0.72, 1.5 },
    /* Base-mounted camera looking down (thesis 4.1.1) [chosen]: 1024 x 1024
     * sensor, f = 512 px (a +-45 deg field: the lower legs from about 40 % of
     * their length down to the nacelle), mild barrel distortion of a short
     * lens; optical axis -z_o, image x along x_o, image y along -y_o. A rod
     * of radius 7 mm at 0.4 m is about 18 px wide. It sits 0.1 m off the
     * tool axis toward leg 1, 3 cm below the motor plane: the screw leg's
     * shaft takes the axis itself (P4 is on it), and seen from there the
     * shaft's image runs from the centre away from leg 1, between the rods
     * of legs 2 and 3, instead of over one of them. */
    .camera = { 1024, 1024, 512.0, 512.0, 511.5, 511.5, -0.05, 0.01, { 0.0, 0.1, -0.03 },
                { 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0 } },
};
