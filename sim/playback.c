/* Playback motion source (see playback.h). */
#include "playback.h"

#include <string.h>

/* Joint-side inertia the gains are tuned for: about the Quattro's arm. */
#define GAIN_INERTIA_KGM2 0.2

/* The joint-side inertia of a leg of the smaller robots (3-RRR, five-bar,
 * Orthoglide), a rough figure for the gains: the rotor, and for an RSS leg
 * the arm about its axis with the lower bar's mass at the elbow; for a
 * slide (kg) the slider and the bar. The Quattro's and the Delta's arms,
 * the robots the gains were tuned on (all four pose coordinates), keep
 * them as they are. The platform's share is left out: it only adds. */
static double leg_inertia(const lindy_model_t *m, int i)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    double j = (double)m->act_inertia[i];
    if (l->type == LINDY_LEG_PRISM) return j + (double)l->upper.mass_kg + (double)l->lower.mass_kg;
    if (l->type == LINDY_LEG_SPS) return j + (double)l->lower.mass_kg; /* the piston slides, the cylinder swings */
    const double c = (double)(l->upper.com_frac * l->upper_len_m), a = (double)l->upper_len_m;
    return j + (double)l->upper.inertia_kgm2[2] + (double)l->upper.mass_kg * c * c + (double)l->lower.mass_kg * a * a;
}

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
        else if (p->pose_mask != LINDY_POSE_MASK_ALL || p->leg[i].type == LINDY_LEG_SPS)
            s = leg_inertia(&pb->model, i) / GAIN_INERTIA_KGM2;
        pb->kp_joint[i] = s == 1.0 ? pb->kp : s * pb->kp;
        pb->kd_joint[i] = s == 1.0 ? pb->kd : s * pb->kd;
    }
    return LINDY_OK;
}

static void joint_pd(lindy_playback_t *pb, const double q[LINDY_MAX_LEGS], const double qd[LINDY_MAX_LEGS],
                     double tau[LINDY_MAX_LEGS])
{
    for (int i = 0; i < pb->model.nleg; i++) {
        pb->q_ref[i] = pb->kin.q[i];
        pb->qd_ref[i] = pb->kin.qd[i];
        tau[i] = pb->idm.tau[i] + pb->kp_joint[i] * (pb->q_ref[i] - q[i]) + pb->kd_joint[i] * (pb->qd_ref[i] - qd[i]);
    }
}

int lindy_playback_torque_se3(lindy_playback_t *pb, const double e[3], const double rot[9], const double twist[6],
                              const double twist_d[6], const double q[LINDY_MAX_LEGS], const double qd[LINDY_MAX_LEGS],
                              double tau[LINDY_MAX_LEGS])
{
    lindy_real_t E[3], R[9], V[6], A[6];
    for (int j = 0; j < 3; j++) E[j] = (lindy_real_t)e[j];
    for (int j = 0; j < 9; j++) R[j] = (lindy_real_t)rot[j];
    for (int j = 0; j < 6; j++) V[j] = (lindy_real_t)twist[j], A[j] = (lindy_real_t)twist_d[j];
    int rc = lindy_kin_ikm_se3(&pb->model, E, R, &pb->kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(&pb->model, V, &pb->kin);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2_twist(&pb->model, A, &pb->kin);
    if (rc == LINDY_OK) rc = lindy_idm(&pb->model, &pb->kin, &pb->idm, &pb->work);
    if (rc != LINDY_OK) return rc;
    joint_pd(pb, q, qd, tau);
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
    joint_pd(pb, q, qd, tau);
    return LINDY_OK;
}
