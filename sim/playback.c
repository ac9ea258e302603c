/* Playback motion source (see playback.h). */
#include "playback.h"

#include <string.h>

/* Joint-side inertia the gains are tuned for: about the Quattro's arm. */
#define GAIN_INERTIA_KGM2 0.2

int lindy_playback_init(lindy_playback_t *pb, const lindy_robot_params_t *p, double kp, double kd)
{
    memset(pb, 0, sizeof *pb);
    pb->kp = kp > 0 ? kp : 4000.0;
    pb->kd = kd > 0 ? kd : 60.0;
    int rc = lindy_model_init(&pb->model, p, NULL);
    if (rc != LINDY_OK) return rc;
    /* A screw leg's joint (the Delta's tool axis) moves a hundred times less
     * inertia than an arm: the arm's gains would make its loop, closed every
     * control period, unstable. It gets them scaled by its inertia about its
     * axis (rotor, screw element, tool), which keeps the arm's bandwidth and
     * damping ratio. */
    for (int i = 0; i < pb->model.nleg; i++) {
        double s = 1.0;
        if (p->leg[i].type == LINDY_LEG_SCREW)
            s = ((double)pb->model.act_inertia[i] + (double)p->leg[i].upper.inertia_kgm2[0] +
                 (double)p->tool.inertia_kgm2[2]) /
                GAIN_INERTIA_KGM2;
        pb->kp_joint[i] = s == 1.0 ? pb->kp : s * pb->kp;
        pb->kd_joint[i] = s == 1.0 ? pb->kd : s * pb->kd;
    }
    return LINDY_OK;
}

int lindy_playback_torque(lindy_playback_t *pb, const double x[4], const double xd[4], const double xdd[4],
                          const double q[LINDY_MAX_LEGS], const double qd[LINDY_MAX_LEGS], double tau[LINDY_MAX_LEGS])
{
    lindy_real_t X[4], V[4], A[4];
    for (int j = 0; j < 4; j++) X[j] = (lindy_real_t)x[j], V[j] = (lindy_real_t)xd[j], A[j] = (lindy_real_t)xdd[j];
    int rc = lindy_kin_state(&pb->model, X, V, A, &pb->kin);
    if (rc == LINDY_OK) rc = lindy_idm(&pb->model, &pb->kin, &pb->idm, &pb->work);
    if (rc != LINDY_OK) return rc;
    for (int i = 0; i < pb->model.nleg; i++) {
        pb->q_ref[i] = pb->kin.q[i];
        pb->qd_ref[i] = pb->kin.qd[i];
        tau[i] = pb->idm.tau[i] + pb->kp_joint[i] * (pb->q_ref[i] - q[i]) + pb->kd_joint[i] * (pb->qd_ref[i] - qd[i]);
    }
    return LINDY_OK;
}
