/* Robot parameter sets: one const struct per robot, shared by the core and
 * the plant (sim/). Frames and conventions, fixed once for every robot:
 *
 *   base frame F_o   origin O at the centre of the motor plane, z_o up,
 *                    gravity along -z_o; every vector is in F_o.
 *   pose X4          [E; theta] (thesis (3.50)): E the tool-centre point,
 *                    theta the rotation of x_e about the fixed axis z_e,
 *                    x_e = R_z(theta) x_e0.
 *   pose X6          [E; x_e] (thesis (3.51)), y_e = z_e x x_e (3.105).
 *   RSS leg i        motor at P_i with unit axis z_pi; upper arm direction
 *                    x_pi = cos(q) u_i + sin(q) (z_pi x u_i) with u_i the
 *                    zero direction; y_pi = z_pi x x_pi (3.103). With u_i
 *                    radial outward and z_pi tangential (counter-clockwise),
 *                    z_pi x u_i = -z_o, so q is the arm angle below the
 *                    horizontal.
 *   prismatic leg i  slider along the fixed unit axis x_pi = axis from P_i,
 *                    the parallelogram's upper joint at P_i + q x_pi (q the
 *                    slide, m; P_i folds in the constant offset l_a x_a of
 *                    (A.129)), its bar of length l_b to B_i; the elbow branch
 *                    with the slider behind B_i (the smaller q).
 *   SPS leg i        a cylinder of length l_c on a ball joint at A_i = P_i
 *                    and a piston sliding in it on a ball joint at B_i
 *                    (A.1.1); q = |B_i - A_i|, the leg's length (m).
 *   leg end B_i      B_i = E + r_x x_e + r_y y_e + r_z z_e + c_i: the part r
 *                    that turns with the nacelle and the constant part c, the
 *                    general form of the closure (2.135), (A.10) and (A.53).
 *   free rotation    a robot whose platform turns freely (the Gough-Stewart,
 *                    A.1) has the pose [E, R], R = [x_e y_e z_e] the
 *                    platform's frame in F_o (identity at home), and the
 *                    velocity twist zeta = [E-dot, omega] (3.36); its
 *                    kinematics take them in place of X4.
 */
#ifndef LINDY_ROBOT_PARAMS_H
#define LINDY_ROBOT_PARAMS_H

#include "../lindy_types.h"

/* Robots whose platform turns freely (free_rotation below, the Gough-Stewart):
 * six legs, six degrees of freedom. A firmware for the four-axis robots
 * leaves them out; the legs and the pose capacities then drop to four. */
#ifndef LINDY_WITH_FREE_ROTATION
#define LINDY_WITH_FREE_ROTATION 1
#endif
#ifndef LINDY_MAX_LEGS
#define LINDY_MAX_LEGS (LINDY_WITH_FREE_ROTATION ? 6 : 4)
#endif
#ifndef LINDY_MAX_NACELLE
#define LINDY_MAX_NACELLE 4
#endif
/* Robots that move in part of X4 (pose_mask below) and what only they have
 * built in: prismatic legs (LINDY_LEG_PRISM) and legs ending on the turning
 * tool (model.h, end_ke). A firmware for the Quattro or the Delta leaves them
 * out (the Cortex-M port: about 2 KB of flash); lindy_model_init then
 * refuses such a robot, and a leg with end_on_tool. */
#ifndef LINDY_WITH_PARTIAL_POSE
#define LINDY_WITH_PARTIAL_POSE 1
#endif
#define LINDY_NPOSE 4  /**< minimal pose [E, theta] */
/** Motors of the robots that run through lindy-ctl and the messages around it (LCM telemetry
 *  and ground truth, the PIL wire): the four-axis robots, whose pose is X4. */
#define LINDY_CTL_NQ 4
/* The coordinates of X4 a robot moves in, bit j for X4[j]: all four for
 * the Quattro and the Delta, [x, y, theta] for a planar robot with a turning
 * platform (the 3-RRR, A.3), [x, y] for the five-bar (2BB, Fig. 2.6), [x, y, z]
 * for a translating robot. A coordinate outside the mask is not a degree of
 * freedom: the mechanism holds it at its home value (work_min = work_max =
 * home for it), and the IDM and the FKM drop its row of (2.174) and its
 * column of M_q, so that their solves stay square. The structure carries
 * the effort along it (a planar robot's weight); on the robots above the
 * actuators have no part in that row (its entries of A are zero). */
#define LINDY_POSE_MASK_ALL 0xFu
#define LINDY_NPOSE6 6 /**< redundant pose [E, x_e]; the twist [E-dot, omega] of a free rotation */
/** Degrees of freedom a robot may have: the columns of its minimal velocity
 *  and the rows of its dynamic constraints (2.174). */
#define LINDY_NDOF_MAX (LINDY_WITH_FREE_ROTATION ? 6 : LINDY_NPOSE)
#define LINDY_NAME_LEN 16

/** Kinematic element types of thesis 2.5.2: which of {x, d, theta} vary. */
typedef enum {
    LINDY_KE_BAR = 0,        /**< x varies; d, theta constant (2.20) */
    LINDY_KE_SPINDLE = 1,    /**< x, theta vary (2.21) */
    LINDY_KE_TELESCOPIC = 2, /**< x, d vary (2.22) */
    LINDY_KE_SCREW = 3       /**< x, d, theta vary (2.23) */
} lindy_ke_type_t;

/** Leg architectures the kinematic models know. */
typedef enum {
    LINDY_LEG_RSS = 0,  /**< motorised revolute bar + parallelogram bar, R-(S-S)2 (2.18, A.2) */
    LINDY_LEG_SCREW = 1, /**< one screw element from P_i to B_i, driven in theta (A.2, 4th leg) */
    LINDY_LEG_PRISM = 2, /**< motorised slider + parallelogram bar, P-R-Pa-R of the Orthoglide (A.4) */
    LINDY_LEG_SPS = 3    /**< telescopic cylinder and piston driven in length, S-P-S of the Gough-Stewart (A.1) */
} lindy_leg_type_t;

/** Mass properties of one element (thesis (2.24), (2.27)). */
typedef struct {
    lindy_real_t mass_kg;
    lindy_real_t com_frac;        /**< mass centre at A + com_frac d x (2.27); 1/2 if homogeneous (2.28) */
    lindy_real_t inertia_kgm2[3]; /**< central principal moments about the element axes x, y, z */
} lindy_body_params_t;

/** Viscous + Coulomb friction of one joint, (2.55)-(2.57). Units Nm s/rad and Nm
 *  (N s/m and N for a prismatic joint). */
typedef struct {
    lindy_real_t viscous;
    lindy_real_t coulomb;
} lindy_friction_params_t;

/** Motor and gearbox of one actuated joint. A prismatic joint's figures are
 *  per metre: gear_ratio in motor radians per metre of slide (2 pi / lead of
 *  its ball screw), joint-side efforts in N. */
typedef struct {
    lindy_real_t gear_ratio;          /**< motor turns per joint turn (rad per m for a slide) */
    lindy_real_t rotor_inertia_kgm2;  /**< rotor + gearbox input, motor side */
    lindy_real_t rated_torque_nm;     /**< motor side; CiA 402 object 0x6076 */
    lindy_real_t peak_torque_nm;      /**< motor side; limit of the drive */
    lindy_real_t encoder_counts;      /**< increments per motor revolution */
    lindy_friction_params_t friction; /**< joint side, acting on q-dot */
} lindy_actuator_params_t;

/** One kinematic leg. */
typedef struct {
    lindy_leg_type_t type;
    lindy_real_t base_m[3];        /**< P_i */
    lindy_real_t axis[3];          /**< z_pi, motor axis (RSS); x_pi, the slide (PRISM) */
    lindy_real_t zero_dir[3];      /**< u_i = x_pi at q = 0, unit and normal to axis (RSS) */
    lindy_real_t upper_len_m;      /**< l_pi (RSS); l_c, the cylinder (SPS) */
    lindy_real_t lower_len_m;      /**< l_ai (RSS), l_bi (PRISM); l_p, the piston (SPS) */
    lindy_real_t rod_spacing_m;    /**< distance of the two parallelogram rods, along z_pi (RSS) */
    lindy_real_t rod_radius_m;     /**< radius of the lower-leg rods (RSS); of the piston (SPS) */
    lindy_body_params_t upper;     /**< upper arm (RSS), the screw element (SCREW), the slider (PRISM: com_frac 1),
                                        the cylinder from A_i (SPS) */
    lindy_body_params_t lower;     /**< both rods of the parallelogram together (RSS, PRISM); the piston (SPS:
                                        com_frac along it from its inner end, which ends at B_i) */
    lindy_friction_params_t elbow; /**< ball joints at A_i, on omega_a - omega_p (RSS, PRISM); the base ball
                                        joint, on omega_a (SPS, (A.34)) */
    lindy_friction_params_t wrist; /**< ball joints at B_i, on omega_a - omega_nacelle (RSS, PRISM, SPS (A.35)) */
    lindy_friction_params_t slide; /**< prismatic joint, on d-dot (SCREW) */
    lindy_real_t attach_rot_m[3];  /**< r: part of B_i - E along x_e, y_e and z_e (z_e: free rotation only) */
    int end_on_tool;               /**< 1: B_i's joints sit on the tool element, which turns with theta (the
                                        3-RRR's platform); 0: on a body that only translates (a lateral bar,
                                        the Delta's platform parts) */
    lindy_real_t attach_fix_m[3];  /**< c: constant part of B_i - E */
    lindy_actuator_params_t act;
    lindy_real_t q_min_rad;        /**< mechanical joint range (m for a slide) */
    lindy_real_t q_max_rad;
} lindy_leg_params_t;

/** One nacelle (or virtual platform) element carried by the end of a leg (2.9, 2.127). */
typedef struct {
    int leg;                         /**< leg whose end B carries it */
    int dir_sign;                    /**< delta of (2.150): x_b = delta x_e; 0 = translating element */
    lindy_real_t start_m[3];         /**< input point (translating: mass centre) minus B, constant */
    lindy_real_t length_m;           /**< element length (h for a central bar) */
    lindy_body_params_t body;
    lindy_friction_params_t joint;   /**< its revolute joints, on omega_b (rotating elements only) */
} lindy_nacelle_params_t;

/** The base-mounted ROI camera (thesis 4.1.1): pinhole with radial distortion.
 *  A base point p maps to camera coordinates c = R^T (p - pos); normalized
 *  coordinates (x, y) = (c_x / c_z, c_y / c_z) are distorted as
 *  (x, y) (1 + k1 r^2 + k2 r^4), r^2 = x^2 + y^2, then u = fx x_d + cx,
 *  v = fy y_d + cy (pixel centres at integer coordinates). */
typedef struct {
    int width_px, height_px;  /**< full sensor */
    lindy_real_t fx, fy;      /**< focal lengths, px */
    lindy_real_t cx, cy;      /**< principal point, px */
    lindy_real_t k1, k2;      /**< radial distortion */
    lindy_real_t pos_m[3];    /**< optical centre in the base frame */
    lindy_real_t rot[9];      /**< R, camera-to-base rotation, row-major: its columns are the camera axes in F_o */
} lindy_camera_params_t;

/** A whole robot. */
typedef struct {
    char name[LINDY_NAME_LEN];
    int nleg;
    lindy_leg_params_t leg[LINDY_MAX_LEGS];
    int nnacelle;
    lindy_nacelle_params_t nacelle[LINDY_MAX_NACELLE];
    int free_rotation;               /**< 1: the platform turns freely, pose [E, R] and twist (the Gough-Stewart);
                                          0: about z_e only, X4 */
    lindy_real_t xe0[3];             /**< x_e at theta = 0 (free rotation: x_o) */
    lindy_real_t ze[3];              /**< fixed rotation axis of the nacelle and tool (free rotation: z_e at home, z_o) */
    lindy_real_t amplification;      /**< kappa: tool angle beta = kappa theta */
    lindy_body_params_t tool;        /**< tool flange and amplifier output, spins at kappa theta-dot */
    lindy_real_t tool_com_m[3];      /**< its mass centre minus E, constant */
    lindy_real_t gravity[3];         /**< g, m/s^2 */
    lindy_real_t coulomb_band_radps; /**< Coulomb sign smoothing: s / sqrt(s^2 + band^2) */
    unsigned pose_mask;              /**< coordinates of X4 the robot moves in (LINDY_POSE_MASK_ALL: all) */
    lindy_real_t home[LINDY_NPOSE];  /**< documented home pose */
    lindy_real_t work_min[LINDY_NPOSE]; /**< workspace box (pose coordinates); free rotation: E, and in [3] minus
                                             the largest rotation angle from home */
    lindy_real_t work_max[LINDY_NPOSE];
    lindy_camera_params_t camera;       /**< the camera watching the legs */
} lindy_robot_params_t;

extern const lindy_robot_params_t lindy_params_quattro;
extern const lindy_robot_params_t lindy_params_delta;
extern const lindy_robot_params_t lindy_params_five_bar;
extern const lindy_robot_params_t lindy_params_three_rrr;
extern const lindy_robot_params_t lindy_params_orthoglide;
extern const lindy_robot_params_t lindy_params_gough_stewart;

/** Parameter set by name ("quattro", "delta", "five_bar", "three_rrr", "orthoglide", "gough_stewart");
 *  NULL when unknown. */
const lindy_robot_params_t *lindy_params_find(const char *name);

#endif /* LINDY_ROBOT_PARAMS_H */
