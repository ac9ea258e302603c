/* lindy plant: the MuJoCo 2.2 simulation of the real mechanism, the Quattro
 * (plant_mjcf.c), the Delta (plant_mjcf_delta.c), the 3-RRR and the
 * five-bar (plant_mjcf_planar.c), the Orthoglide (plant_mjcf_orthoglide.c)
 * or the Gough-Stewart (plant_mjcf_gough.c).
 *
 * One lindy_plant_t owns an mjModel/mjData pair built from a parameter set
 * and seeded perturbations (plant_geom.h). Time advances only through
 * lindy_plant_step(), with the joint torques held over the step, so the same
 * seed and the same torque sequence give bit-identical states.
 */
#ifndef LINDY_SIM_PLANT_H
#define LINDY_SIM_PLANT_H

#include "plant_geom.h"
#include "plant_mjcf.h"

typedef struct lindy_plant lindy_plant_t;

/** Defaults: dt 0.25 ms, loop time constant 0.5 ms, impedance 0.99 - 0.999. */
lindy_plant_mjcf_opts_t lindy_plant_default_opts(void);

/** Ground truth of the current state (base frame, SI units). */
typedef struct {
    double t_s;
    double pose[4], pose_d[4], pose_dd[4]; /**< [E, theta] and derivatives, theta = nacelle angle (Quattro),
                                                the tool's angle about z_e (Delta), the platform's (3-RRR;
                                                held at home by the others' mechanisms) */
    double q[LINDY_MAX_LEGS], qd[LINDY_MAX_LEGS], qdd[LINDY_MAX_LEGS]; /**< rad; a slide's in m (Orthoglide) */
    double xp[LINDY_MAX_LEGS][3];          /**< upper-arm directions; the Delta's screw leg: x4, P4 to E;
                                                a slider's: its slide axis */
    double xa[LINDY_MAX_LEGS][3];          /**< lower-leg directions (mean of the two rods); 0 for a screw leg */
    double xe[3];                          /**< nacelle direction x_e */
    double tau_applied[LINDY_MAX_LEGS];    /**< motor torques acting now, Nm; a slide's force, N */
    double loop_violation_m;               /**< largest loop-closure error */
    /* a free rotation (Gough-Stewart) only, zero otherwise: */
    double rot[9];                         /**< the platform's R, row-major, columns x_e, y_e, z_e */
    double twist[6], twist_d[6];           /**< [E-dot, omega] and [E-ddot, omega-dot], omega in the base frame */
} lindy_plant_state_t;

/**
 * Builds the plant. Returns NULL with a message in err on any failure
 * (bad noise, unsupported robot, MJCF rejected, loops not closed at qpos0).
 */
lindy_plant_t *lindy_plant_create(const lindy_robot_params_t *p, const lindy_plant_noise_t *noise,
                                  const lindy_plant_mjcf_opts_t *opts, char *err, int errsz);
void lindy_plant_destroy(lindy_plant_t *pl);

/** The MJCF the plant was built from (owned by the plant). */
const char *lindy_plant_mjcf_text(const lindy_plant_t *pl);

/** Physics step with joint torques tau (Nm). Returns 0, or -1 when MuJoCo
 *  reports an error or the state turns unstable (message in err). */
int lindy_plant_step(lindy_plant_t *pl, const double tau[LINDY_MAX_LEGS], char *err, int errsz);

/**
 * An external force on the platform (the world pushing the robot, fault
 * injection): force_n (N, base frame) acting at the TCP on the body that
 * carries it, from the next step or sample on until it is set again
 * (zeros remove it). Applied through MuJoCo's xfrc_applied, with the torque
 * of the TCP's lever arm about that body's centre of mass. The reference
 * torques do not model it. A plant whose force was never set steps exactly
 * as one without this call.
 */
void lindy_plant_set_ee_force(lindy_plant_t *pl, const double force_n[3]);

/**
 * Sets the payload on the tool (fault injection, payload_change): mass_kg on
 * its axis at the mass centre offset the plant was built with ([noise]
 * payload_com_z_m), izz_kgm2 about z_e, in place of the one it had, from the
 * next step on. The tool body's mass, mass centre and inertia in the mjModel
 * change and mj_setConst() recomputes the constants derived from them, so
 * the reference torques (lindy_plant_reference_torque(), from MuJoCo's own
 * M and bias) follow the new payload. Returns 0, or -1 with a message for a
 * non-finite or negative value, or an inertia the tool with it could not
 * have (A + B >= C, as MuJoCo's compiler checks); the payload is then kept.
 */
int lindy_plant_set_payload(lindy_plant_t *pl, double mass_kg, double izz_kgm2, char *err, int errsz);

/** The payload folded into the tool now. */
void lindy_plant_payload(const lindy_plant_t *pl, double *mass_kg, double *izz_kgm2);

/** Evaluates the current state with tau as the acting torques and reads the ground truth. */
int lindy_plant_sample(lindy_plant_t *pl, const double tau[LINDY_MAX_LEGS], lindy_plant_state_t *out);

/** The actuated joints' angles and rates after the last step, without evaluating anything. */
void lindy_plant_joints(const lindy_plant_t *pl, double q[LINDY_MAX_LEGS], double qd[LINDY_MAX_LEGS]);

/**
 * Exact reference torques for the state of the last lindy_plant_sample():
 * M qacc + bias - passive = B tau + J_eq^T lambda, solved in least squares
 * over tau and lambda: the torques an ideal IDM of the simulated mechanism
 * gives, with viscous but without dry friction (friction loss and the
 * Coulomb part of the wrist friction), which in stiction depends on the
 * other forces rather than on the motion. *resid gets the relative residual.
 */
int lindy_plant_reference_torque(lindy_plant_t *pl, double tau[LINDY_MAX_LEGS], double *resid);

/** Friction torques at the motor joints for the last sample (damping + friction loss), Nm. */
void lindy_plant_motor_friction(const lindy_plant_t *pl, double fric[LINDY_MAX_LEGS]);

/** A body as a capsule: the points within radius of the segment p0-p1 (base frame, m). */
typedef struct {
    double p0[3], p1[3];
    double radius;
} lindy_plant_capsule_t;

/** Capsules lindy_plant_capsules() gives at most: the Quattro's 8 rods, 4 arms, 4 nacelle bars
 *  (the Delta's 6 rods, 3 arms, shaft and 3 platform edges are fewer). */
#define LINDY_PLANT_MAX_CAPSULES (LINDY_MAX_LEGS * (LINDY_PLANT_RODS + 1) + 4)

/**
 * The bodies the camera sees at the current simulated time, as capsules:
 * rod i_r (joint centre to joint centre, its own radius) for every RSS leg
 * i, r = 0..1, then arm i (P_i to the elbow, radius 0.02), then on the
 * Quattro the nacelle bars L1, [C2 C3], L2, [C4 C1] (radius 0.01), on the
 * Delta the screw shaft P4 to E (the screw leg's rod_radius_m) and the
 * platform's edges B_i B_i+1 (radius 0.01): the same bodies and radii as the
 * MJCF (whose shaft geom, on the element, does not telescope). The planar
 * robots have one rod per leg (rod i, then arm i), the 3-RRR then its
 * platform's edges; the Orthoglide has rods i_0, i_1, then its sliders
 * (arm i: from the rail's end P_i to the carriage A_i at home, moving with
 * it), then its platform's edges; the Gough-Stewart has its pistons as rods
 * i_0 (inner end to B_i), its cylinders as arms i (A_i to the cylinder's
 * end, radius 0.02), then its platform's edges. Positions come from qpos through a private copy of the kinematics, so
 * the state, the last sample and the reference torques are untouched.
 * Allocation-free. Returns the number written, or -1 when cap is too small.
 */
int lindy_plant_capsules(lindy_plant_t *pl, lindy_plant_capsule_t *out, int cap);

/** Simulated time, s. */
double lindy_plant_time(const lindy_plant_t *pl);
/** Physics step, s. */
double lindy_plant_dt(const lindy_plant_t *pl);
/** Sizes of the simulated multibody, for reports. */
void lindy_plant_sizes(const lindy_plant_t *pl, int *nq, int *nv, int *neq_rows);

#endif
