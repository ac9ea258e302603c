/* Quattro parameter set (thesis 2.18, Table 4.5, DESIGN §6).
 *
 * Values marked [thesis] come from the thesis; the others are chosen to be
 * Par4/Quattro-like where the thesis gives no number, with the reason noted.
 *
 * Layout (top view, z_o up, legs counter-clockwise):
 *   motors i = 1..4 at azimuth 45 + 90 (i - 1) degrees, radius 0.2 m [chosen:
 *   with B_i at 0.0926 m the arms sit 30 deg below horizontal and the lower
 *   legs are perpendicular to y_pi at the home pose, i.e. the best-conditioned
 *   M_p (2.146) there]; axes tangential, arms radial at q = 0.
 *   Nacelle (thesis Fig. 2.8 and (2.135)-(2.136)): two lateral bars along
 *   x_o at y = +-h/2, legs 1,2 on the first, 3,4 on the second, leg ends B_i
 *   on the diagonals at (+-0.0655, +-0.0655); two central bars of length h,
 *   [C2 C3] with x_b2 = -x_e and [C4 C1] with x_b4 = +x_e, pivoting on the
 *   lateral bars at x = -+a. x_e0 = y_o, so y_e0 = -x_o and E, offset by
 *   -a y_e from the middle of [C2 C3], is the centre of the nacelle.
 *   B_i = E + (eps_i h/2) x_e + a y_e + c_i with eps = (1, 1, -1, -1), the
 *   closure (2.135) with the constants C2C1 = C3C4 = 2a x_o folded into c_i.
 */
#include "robot_params.h"

#define S45 0.70710678118654752 /* sin 45 deg */
#define H_ROT 0.06172           /* rotational (central) bar length h [thesis Table 4.5] */
#define HH (H_ROT / 2.0)
#define A_OFF 0.025              /* a: half the distance of the central bars [chosen] */
#define B_XY 0.0655              /* leg ends at half the translational bar length 0.131 [thesis Table 4.5] */

/* Upper arm: 1.5 kg over 0.375 m [thesis Table 4.5], homogeneous (2.125):
 * transverse moments m l^2 / 12; a small axial moment for the tube. */
#define UPPER_BODY { 1.5, 0.5, { 2.0e-4, 1.5 * 0.375 * 0.375 / 12.0, 1.5 * 0.375 * 0.375 / 12.0 } }
/* Lower leg: two rods, 0.48 kg together over 0.825 m [thesis Table 4.5], thin-walled
 * tubes of radius 0.0078 m [thesis]. Each rod's centre moves with the pair's
 * centre (the rod offset along z_p is constant), so the pair's inertia is the sum
 * of the rods' own central inertias: axial m r^2, transverse m (r^2/2 + l^2/12). */
#define LOWER_BODY { 0.48, 0.5, { 0.48 * 0.0078 * 0.0078, \
    0.48 * (0.0078 * 0.0078 / 2.0 + 0.825 * 0.825 / 12.0), 0.48 * (0.0078 * 0.0078 / 2.0 + 0.825 * 0.825 / 12.0) } }
/* Motor inertia 4.3e-5 kg m^2 motor side [thesis Table 4.5] plus 0.7e-5 for the
 * gearbox input [chosen]; gear 20 [chosen: Par4-class reducer, gives 0.02 kg m^2
 * joint-side armature]; rated 1.3 Nm and peak 3.9 Nm motor side [chosen: a
 * 400 W servo]; 20-bit encoder [chosen]; joint friction [chosen, of the order
 * seen on such reducers]. */
#define ACTUATOR { 20.0, 5.0e-5, 1.3, 3.9, 1048576.0, { 0.10, 0.5 } }
/* Ball-joint friction at both ends of the parallelogram [chosen, small]. */
#define BALL_FRICTION { 0.002, 0.01 }

#define LEG(px, py, ax, ay, ux, uy, rx, ry, cx, cy) { \
    .type = LINDY_LEG_RSS, .base_m = { px, py, 0.0 }, .axis = { ax, ay, 0.0 }, .zero_dir = { ux, uy, 0.0 }, \
    .upper_len_m = 0.375, .lower_len_m = 0.825, .rod_spacing_m = 0.08, .rod_radius_m = 0.0078, \
    .upper = UPPER_BODY, .lower = LOWER_BODY, .elbow = BALL_FRICTION, .wrist = BALL_FRICTION, \
    .slide = { 0.0, 0.0 }, .attach_rot_m = { rx, ry }, .attach_fix_m = { cx, cy, 0.0 }, \
    .act = ACTUATOR, .q_min_rad = -0.9, .q_max_rad = 1.75 }

/* Central bar [thesis Table 4.5]: 0.555 kg over h, transverse m h^2 / 12. */
#define CENTRAL_BODY { 0.555, 0.5, { 1.0e-5, 0.555 * H_ROT * H_ROT / 12.0, 0.555 * H_ROT * H_ROT / 12.0 } }
/* Lateral bar [thesis Table 4.5]: 0.555 kg over 0.131 m; it only translates. */
#define LATERAL_BODY { 0.555, 0.5, { 1.0e-5, 0.555 * 0.131 * 0.131 / 12.0, 0.555 * 0.131 * 0.131 / 12.0 } }

const lindy_robot_params_t lindy_params_quattro = {
    .name = "quattro",
    .nleg = 4,
    .leg = {
        /* P_i = 0.2 (cos phi, sin phi), z_pi = (-sin phi, cos phi), u_i = (cos phi, sin phi) */
        LEG(0.2 * S45, 0.2 * S45, -S45, S45, S45, S45, HH, A_OFF, B_XY + A_OFF, B_XY - HH),
        LEG(-0.2 * S45, 0.2 * S45, -S45, -S45, -S45, S45, HH, A_OFF, -B_XY + A_OFF, B_XY - HH),
        LEG(-0.2 * S45, -0.2 * S45, S45, -S45, -S45, -S45, -HH, A_OFF, -B_XY + A_OFF, -B_XY + HH),
        LEG(0.2 * S45, -0.2 * S45, S45, S45, S45, -S45, -HH, A_OFF, B_XY + A_OFF, -B_XY + HH),
    },
    .nnacelle = 4,
    .nacelle = {
        /* b1: first lateral bar, on leg 1 (translating: start = its mass centre) */
        { .leg = 0, .dir_sign = 0, .start_m = { -B_XY, HH - B_XY, 0.0 }, .length_m = 0.131,
          .body = LATERAL_BODY, .joint = { 0.0, 0.0 } },
        /* b2: central bar [C2 C3], x_b2 = -x_e, starts at C2 = (-a, h/2) */
        { .leg = 1, .dir_sign = -1, .start_m = { B_XY - A_OFF, HH - B_XY, 0.0 }, .length_m = H_ROT,
          .body = CENTRAL_BODY, .joint = { 0.001, 0.005 } },
        /* b3: second lateral bar, on leg 3 */
        { .leg = 2, .dir_sign = 0, .start_m = { B_XY, B_XY - HH, 0.0 }, .length_m = 0.131,
          .body = LATERAL_BODY, .joint = { 0.0, 0.0 } },
        /* b4: central bar [C4 C1], x_b4 = +x_e, starts at C4 = (a, -h/2) */
        { .leg = 3, .dir_sign = 1, .start_m = { A_OFF - B_XY, B_XY - HH, 0.0 }, .length_m = H_ROT,
          .body = CENTRAL_BODY, .joint = { 0.001, 0.005 } },
    },
    .xe0 = { 0.0, 1.0, 0.0 },
    .ze = { 0.0, 0.0, 1.0 },
    /* kappa = 4 [chosen: +-45 deg of nacelle rotation give +-180 deg at the tool] */
    .amplification = 4.0,
    /* tool flange and amplifier output gear [chosen] */
    .tool = { 0.2, 0.5, { 1.0e-4, 1.0e-4, 1.5e-4 } },
    .tool_com_m = { 0.0, 0.0, -0.02 },
    .gravity = { 0.0, 0.0, -9.81 },
    .coulomb_band_radps = 0.02,
    /* home: arms 30 deg below horizontal (see the layout note) */
    .pose_mask = LINDY_POSE_MASK_ALL,
    .home = { 0.0, 0.0, -0.8903, 0.0 },
    .work_min = { -0.15, -0.15, -1.02, -0.5 },
    .work_max = { 0.15, 0.15, -0.76, 0.5 },
    /* Base-mounted camera looking down (thesis 4.1.1) [chosen]: 1024 x 1024
     * sensor, f = 512 px (a +-45 deg field: the lower legs from about 40 % of
     * their length down to the nacelle), mild barrel distortion of a short
     * lens; optical axis -z_o, image x along x_o, image y along -y_o. A rod
     * of radius 7.8 mm at 0.4 m is about 20 px wide. */
    .camera = { 1024, 1024, 512.0, 512.0, 511.5, 511.5, -0.05, 0.01, { 0.0, 0.0, -0.02 },
                { 1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0 } },
};
