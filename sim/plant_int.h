/* The plant's private state, shared by plant.c, the Delta's parts in
 * plant_delta.c and the platform robots' in plant_platform.c. */
#ifndef LINDY_SIM_PLANT_INT_H
#define LINDY_SIM_PLANT_INT_H

#include <mujoco/mujoco.h>

#include "plant.h"

#define NLEG LINDY_MAX_LEGS

struct lindy_plant {
    mjModel *m;
    mjData *d;
    char *mjcf;
    lindy_plant_geom_t g;
    int qadr[NLEG], vadr[NLEG];
    int rod_body[NLEG][LINDY_PLANT_RODS], arm_body[NLEG], tcp;
    int bar_body[2], nbar;   /* the bodies the rods end on: lateral bars, or the platform */
    int leg_bar[NLEG];       /* which of them leg i ends on */
    int theta_body;          /* the body whose angle about z_e is theta: [C2 C3], or the tool */
    double xp_home[NLEG][3], rod_dir_home[NLEG][LINDY_PLANT_RODS][3];
    double theta_home;
    double tau[NLEG];
    double ee_force[3]; /* external force at the TCP, N */
    int ee_force_set;   /* ever set: until then xfrc_applied is left as mj_makeData zeroed it */
    int tool_body;
    double payload_kg, payload_izz, payload_com_z; /* the payload folded into the tool body now */
    /* Delta: the screw leg's shaft body and its telescoping dofs */
    int shaft_body, slide_dof[2];
    /* reference least squares, sized at creation */
    double *lsq_a, *lsq_b, *lsq_x, *lsq_w, *rhs;
    double *wrist_viscous; /* generalized force of the viscous part of the passive-joint friction */
    double *jac_rod, *jac_bar[2]; /* rotational Jacobians, 3 x nv */
    double *dof_coulomb;          /* smooth Coulomb coefficient of each passive hinge dof */
    int *lsq_perm;
    int lsq_cap_cols;
    /* capsules: each end in its body's frame at qpos0, and the kinematics scratch */
    mjData *dk;
    int ncap, cap_body[LINDY_PLANT_MAX_CAPSULES][2];
    double cap_local[LINDY_PLANT_MAX_CAPSULES][2][3], cap_radius[LINDY_PLANT_MAX_CAPSULES];
};

/** Body or site id by name, or -1 with "plant model lacks 'name'" in err. */
int lindy_plant_find(const mjModel *m, int type, const char *name, char *err, int errsz);
/** Sets the smooth Coulomb coefficient of a joint's dof. */
int lindy_plant_set_dof_coulomb(lindy_plant_t *pl, const char *joint, double fc, char *err, int errsz);
/** r = R v for MuJoCo's row-major xmat R. */
static inline void lindy_plant_rotate(double r[3], const mjtNum *xmat, const double v[3])
{
    for (int i = 0; i < 3; i++) r[i] = xmat[3 * i] * v[0] + xmat[3 * i + 1] * v[1] + xmat[3 * i + 2] * v[2];
}
/** The capsules of every robot's bodies at qpos0 (plant_capsules.c); 0, or -1 with a message in err. */
int lindy_plant_index_capsules(lindy_plant_t *pl, char *err, int errsz);
/** Stores a capsule from a (on body ba) to b (on body bb), world points at qpos0. */
void lindy_plant_add_capsule(lindy_plant_t *pl, int ba, const double a[3], int bb, const double b[3], double radius);

/** The Delta's bodies and dofs beyond the RSS legs (plant_delta.c). */
int lindy_plant_delta_index(lindy_plant_t *pl, char *err, int errsz);
/** The Delta's capsules after the rods and arms: the screw shaft, the platform's edges. */
void lindy_plant_delta_capsules(lindy_plant_t *pl);
/** The telescoping friction of the screw leg, on d4-dot, added to qfrc_applied and wrist_viscous. */
void lindy_plant_delta_slide_friction(lindy_plant_t *pl);

/** The elbow of RSS leg i at home: its one rod's upper joint centre, or the middle of its parallelogram's. */
void lindy_plant_elbow(const lindy_plant_geom_t *g, int i, double elbow[3]);
/** The bodies beyond the legs when the platform is the tool: 3-RRR, five-bar, Orthoglide (plant_platform.c). */
int lindy_plant_platform_index(lindy_plant_t *pl);
/** Their capsules after the rods and arms: the platform's edges (3-RRR, Orthoglide, Gough-Stewart). */
void lindy_plant_platform_capsules(lindy_plant_t *pl);
/** A free rotation's pose (Gough-Stewart): s->rot, s->twist, s->twist_d from the platform's frame and the TCP's
 *  velocity v and acceleration a of mj_objectVelocity / mj_objectAcceleration (world axes, [angular, linear]),
 *  after read_pose of plant.c filled E and its derivatives. */
void lindy_plant_free_pose(const lindy_plant_t *pl, lindy_plant_state_t *s, const double v[6], const double a[6]);

#endif
