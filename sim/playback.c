/* Playback motion source (see playback.h). */
#include "playback.h"

#include <string.h>

int lindy_playback_init(lindy_playback_t *pb, const lindy_robot_params_t *p, double kp, double kd)
{
    memset(pb, 0, sizeof *pb);
    pb->kp = kp > 0 ? kp : 4000.0;
    pb->kd = kd > 0 ? kd : 60.0;
    return lindy_model_init(&pb->model, p, NULL);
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
        tau[i] = pb->idm.tau[i] + pb->kp * (pb->q_ref[i] - q[i]) + pb->kd * (pb->qd_ref[i] - qd[i]);
    }
    return LINDY_OK;
}
