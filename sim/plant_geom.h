/* The real mechanism the plant simulates: the shared parameter set plus
 * seeded perturbations, resolved into joint centres, rod lengths and body
 * mass properties at the home configuration.
 *
 * Perturbations follow the scenario [noise] section (DESIGN §5):
 *   geometry_m     each ball-joint centre of every lower-leg rod moves by a
 *                  uniform offset in [-g, g] per coordinate (thesis 3.3.4.2
 *                  perturbs the extremities A_i1, B_i1 by 100 um); the rods
 *                  take the length between their perturbed centres
 *   mass_frac      every body's mass and inertia scale by (1 + f u), u in [-1, 1]
 *   friction_frac  every joint friction coefficient scales by (1 + f u)
 *   rod_radius_m   every rod radius changes by r u (its inertia follows)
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
    double lower[3];  /**< ball-joint centre on the lateral bar, world at home */
    double length;
    double radius;
    lindy_plant_body_t body;
} lindy_plant_rod_t;

typedef struct {
    int nleg;
    double gravity[3];
    double q_home[LINDY_MAX_LEGS];
    double base[LINDY_MAX_LEGS][3];     /**< P_i */
    double axis[LINDY_MAX_LEGS][3];     /**< z_pi */
    double armature[LINDY_MAX_LEGS];    /**< I_m N^2 */
    double motor_fv[LINDY_MAX_LEGS], motor_fc[LINDY_MAX_LEGS];
    double elbow_fv[LINDY_MAX_LEGS], elbow_fc[LINDY_MAX_LEGS]; /**< per rod ball joint */
    double wrist_fv[LINDY_MAX_LEGS], wrist_fc[LINDY_MAX_LEGS]; /**< per rod lower ball joint */
    lindy_plant_body_t arm[LINDY_MAX_LEGS];
    lindy_plant_rod_t rod[LINDY_MAX_LEGS][LINDY_PLANT_RODS];
    /* nacelle (thesis Fig. 2.8): lateral bars L1 (legs 1, 2) and L2 (legs 3, 4),
     * central bars [C2 C3] (carries E and the tool) and [C4 C1] */
    double c[4][3];                   /**< C1..C4 at home */
    double e[3];                      /**< E at home */
    double xe[3];                     /**< x_e at home */
    double kappa;
    double pivot_fv, pivot_fc;        /**< central-bar revolute joints */
    lindy_plant_body_t lat1, lat2, cen23, cen41, tool;
    double coulomb_band;
} lindy_plant_geom_t;

/**
 * Resolves the mechanism. Only the Quattro layout (two lateral bars, two
 * central bars) is supported: returns -1 with a message otherwise, or when
 * the home pose is not reachable.
 */
int lindy_plant_geom_build(lindy_plant_geom_t *g, const lindy_robot_params_t *p, const lindy_plant_noise_t *noise,
                           char *err, int errsz);

#endif
