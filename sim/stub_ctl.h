/* The stub controller shared by the plant's in-process source and
 * lindy-stub-ctl: core IDM gravity compensation at the measured pose plus a
 * joint PD toward the home joint angles. Both give the same torques for the
 * same measurement, so the in-process run is the LCM run without its round
 * trips and their logs agree bit for bit. */
#ifndef LINDY_SIM_STUB_CTL_H
#define LINDY_SIM_STUB_CTL_H

#include "dyn/idm.h"
#include "kin/kin.h"

/* About 70 rad/s and critical damping on the ~0.2 kg m^2 arm inertia. */
#define LINDY_STUB_KP 1000.0
#define LINDY_STUB_KD 30.0

typedef struct {
    lindy_model_t model;
    lindy_kin_t kin;
    lindy_idm_t idm;
    lindy_la_work_t work;
    double home[4];                  /**< home pose */
    double q_home[LINDY_MAX_LEGS];   /**< core IKM of the home pose */
    int nleg;
} lindy_stub_ctl_t;

/** Builds the model and the home joint angles; a lindy_status_t code. */
int lindy_stub_ctl_init(lindy_stub_ctl_t *c, const lindy_robot_params_t *p);

/** Torques for a measured pose and joint state; a lindy_status_t code. */
int lindy_stub_ctl_torque(lindy_stub_ctl_t *c, const double pose[4], const double q[LINDY_MAX_LEGS],
                          const double qd[LINDY_MAX_LEGS], double tau[LINDY_MAX_LEGS]);

#endif
