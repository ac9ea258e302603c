/* The real mechanism the plant simulates: the shared parameter set plus
 * seeded perturbations, resolved into joint centres, rod lengths and body
 * mass properties at the home configuration.
 *
 * Three layouts, told apart by the parameter set's structure:
 *   Quattro  four R-(S-S)2 legs and the articulated nacelle of thesis
 *            Fig. 2.8 (two lateral bars, two central bars, kappa theta)
 *   Delta    R-(S-S)2 legs on a translating platform split in translating
 *            nacelle elements, plus one screw leg [P4 E] that turns the
 *            tool, theta4 = theta (thesis A.2, (A.71), kappa = 1)
 *   planar   RSS legs with one rod (rod_spacing 0), motor axes along z_e =
 *            z_o, on a platform that moves in the x-y plane: the 3-RRR
 *            (thesis A.3, the platform turns, pose_mask x, y, theta) and
 *            the five-bar (2BB, Fig. 2.6, both bars end at E, pose_mask
 *            x, y); plant_geom_planar.c
 *   Orthoglide three prismatic legs, each a slider along a fixed axis and
 *            a parallelogram of two rods to a translating platform, the
 *            tool (thesis A.4); plant_geom_orthoglide.c
 *   Gough-Stewart six S-P-S legs, each a cylinder on a ball joint at A_i
 *            and a piston sliding in it to a ball joint at B_i on a
 *            platform that turns freely, the tool (thesis A.1);
 *            plant_geom_gough.c
 *
 * Perturbations follow the scenario [noise] section (DESIGN §5):
 *   geometry_m     each ball-joint centre of every lower-leg rod moves by a
 *                  uniform offset in [-g, g] per coordinate (thesis 3.3.4.2
 *                  perturbs the extremities A_i1, B_i1 by 100 um); the rods
 *                  take the length between their perturbed centres
 *   mass_frac      every body's mass and inertia scale by (1 + f u), u in [-1, 1]
 *   friction_frac  every joint friction coefficient scales by (1 + f u)
 *   rod_radius_m   every rod radius changes by r u (its inertia follows)
 * On the Delta these apply to the RSS legs as on the Quattro; mass_frac and
 * friction_frac also scale the platform, the tool, the screw element and the
 * slide. rod_radius_m leaves the screw shaft alone (its inertia is a
 * parameter of its own, not a tube's) and geometry_m leaves P4 alone (the
 * shaft's length follows E, so an offset of its joints changes nothing but
 * where it starts).
 * On the planar layout geometry_m moves the joint centres in x and y only
 * (the mechanism stays in its plane), each leg's one bar takes the whole
 * lower-leg mass, inertia and joint friction of the parameter set, and
 * rod_radius_m changes only the bars' capsules: their inertia is the
 * element's own (A.3.2), not a tube's.
 * On the Orthoglide the perturbations apply to the parallelograms as on the
 * Quattro; mass_frac and friction_frac also scale the sliders and the slide
 * friction. Its slides' axes and P_i stay nominal: geometry_m moves the
 * rods' joint centres, which is where a parallelogram's error lies.
 * On the Gough-Stewart geometry_m moves every A_i and B_i (the leg takes
 * the length between them, and its slide reads that length), mass_frac and
 * friction_frac scale the cylinders, the pistons, the platform and the
 * actuators' friction, rod_radius_m the pistons' capsules only (their
 * inertia is the parameter set's).
 * The home configuration stays the nominal one: arms at the IKM angles of the
 * home pose, nacelle at the home pose, rods from their (perturbed) upper to
 * their (perturbed) lower joint centre, so every loop is closed at qpos0.
 */
#ifndef LINDY_SIM_PLANT_GEOM_H
#define LINDY_SIM_PLANT_GEOM_H

#include <stdint.h>

#include "robot/robot_params.h"

#define LINDY_PLANT_RODS 2 /* rods per parallelogram */

typedef struct {
    double geometry_m;
    double mass_frac;
    double friction_frac;
    double rod_radius_m;
    uint64_t seed;
    double payload_kg;    /**< on the tool, on its axis */
    double payload_izz;   /**< kg m^2 about z_e */
    double payload_com_z; /**< m along z_e from the tool mass centre */
} lindy_plant_noise_t;

/** Mass properties of one body: mass, mass centre and full inertia, base frame at home. */
typedef struct {
    double mass;
    double com[3];   /**< world position of the mass centre at home */
    double inertia[6]; /**< ixx iyy izz ixy ixz iyz about the mass centre, world axes */
} lindy_plant_body_t;

typedef struct {
    double upper[3];  /**< ball-joint centre on the arm, world at home */
    double lower[3];  /**< ball-joint centre on the lateral bar or platform, world at home */
    double length;
    double radius;
    lindy_plant_body_t body;
} lindy_plant_rod_t;

/** Which mechanism the parameter set describes. */
typedef enum {
    LINDY_PLANT_QUATTRO = 0, /**< 4 RSS legs, nacelle of two lateral and two central bars */
    LINDY_PLANT_DELTA = 1,   /**< RSS legs on a translating platform, one screw leg last */
    LINDY_PLANT_PLANAR = 2,  /**< one-rod RSS legs in the x-y plane on a planar platform (3-RRR, five-bar) */
    LINDY_PLANT_ORTHOGLIDE = 3, /**< prismatic legs with parallelograms on a translating platform (A.4) */
    LINDY_PLANT_GOUGH = 4       /**< six S-P-S legs on a platform that turns freely (A.1) */
} lindy_plant_layout_t;

/** The Delta's screw leg [P4 E] (thesis A.2.2): a telescopic shaft turned about its axis. */
typedef struct {
    double base[3];           /**< P4, the upper universal joint */
    double dir[3];            /**< x4 at home, from P4 to E */
    double length;            /**< d4 at home */
    double com_frac;          /**< mass centre at com_frac d4 from P4 (A.44) */
    double radius;            /**< shaft radius (the camera's capsule) */
    double slide_fv, slide_fc; /**< telescoping friction on d4-dot, N s/m and N */
    lindy_plant_body_t body;  /**< the element at home */
    double end_mass;          /**< share of the platform's mass carried at E by the shaft's lower end */
} lindy_plant_screw_t;

typedef struct {
    lindy_plant_layout_t layout;
    int nleg;
    int nrss;                  /**< legs with rods, 0 .. nrss-1: the RSS legs, or the Orthoglide's */
    int rods;                  /**< rods per RSS leg: 2 (parallelogram) or 1 (planar bar) */
    int turns;                 /**< planar layout: the platform turns about z_e (theta in pose_mask) */
    double gravity[3];
    double q_home[LINDY_MAX_LEGS];
    double base[LINDY_MAX_LEGS][3];     /**< P_i */
    double axis[LINDY_MAX_LEGS][3];     /**< z_pi; the Orthoglide: x_pi, the slide */
    double spacing[LINDY_MAX_LEGS][3];  /**< the Orthoglide: the direction its parallelogram's rods are apart */
    double tube_end[LINDY_MAX_LEGS][3]; /**< the Gough-Stewart: the cylinder's far end, A_i + l_c x_a at home */
    double armature[LINDY_MAX_LEGS];    /**< I_m N^2 */
    double motor_fv[LINDY_MAX_LEGS], motor_fc[LINDY_MAX_LEGS];
    double elbow_fv[LINDY_MAX_LEGS], elbow_fc[LINDY_MAX_LEGS]; /**< per rod ball joint */
    double wrist_fv[LINDY_MAX_LEGS], wrist_fc[LINDY_MAX_LEGS]; /**< per rod lower ball joint */
    lindy_plant_body_t arm[LINDY_MAX_LEGS]; /**< upper arm; the Orthoglide: its slider; the Gough-Stewart: its cylinder */
    lindy_plant_rod_t rod[LINDY_MAX_LEGS][LINDY_PLANT_RODS];
    /* nacelle (thesis Fig. 2.8): lateral bars L1 (legs 1, 2) and L2 (legs 3, 4),
     * central bars [C2 C3] (carries E and the tool) and [C4 C1] */
    double c[4][3];                   /**< C1..C4 at home */
    double e[3];                      /**< E at home */
    double xe[3];                     /**< x_e at home */
    double kappa;
    double pivot_fv, pivot_fc;        /**< central-bar revolute joints */
    lindy_plant_body_t lat1, lat2, cen23, cen41, tool;
    /* Delta (thesis A.2): one translating platform carrying E and the tool */
    double b[LINDY_MAX_LEGS][3];      /**< B_i at home, the parallelograms' platform ends */
    lindy_plant_body_t platform;      /**< the nacelle elements together, less screw.end_mass at E */
    lindy_plant_screw_t screw;        /**< leg nleg-1 */
    double coulomb_band;
} lindy_plant_geom_t;

/**
 * Resolves the mechanism: the Quattro layout (4 RSS legs, nacelle elements
 * lateral, central -x_e, lateral, central +x_e) or the Delta layout (at
 * least three RSS legs, then one screw leg whose motor axis is z_e, only
 * translating nacelle elements, kappa = 1), the planar, Orthoglide or
 * Gough-Stewart layout (a free rotation). Returns -1 with a message for
 * any other structure, or when the home pose is not reachable.
 */
int lindy_plant_geom_build(lindy_plant_geom_t *g, const lindy_robot_params_t *p, const lindy_plant_noise_t *noise,
                           char *err, int errsz);

#endif
