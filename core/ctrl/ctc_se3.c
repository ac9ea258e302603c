/* LCS-CTC of a freely turning platform (ctc_se3.h). */
#include "ctc_se3.h"

#include "../kin/pose_se3.h"
#include "../lindy_vec.h"

#if LINDY_WITH_FREE_ROTATION

int lindy_ctc_se3_step(const lindy_model_t *m, const lindy_ctc_se3_opts_t *o, const lindy_se3_motion_t *ref,
                       const lindy_se3_motion_t *est, lindy_kin_t *k, lindy_idm_t *idm, lindy_la_work_t *w,
                       lindy_ctc_se3_out_t *out)
{
    if (m == NULL || o == NULL || ref == NULL || est == NULL || k == NULL || idm == NULL || w == NULL || out == NULL)
        return LINDY_ERR_ARG;
    if (!LINDY_FREE_ROT(m) || !(o->omega_radps > 0) || !(o->zeta > 0) || !(o->torque_scale > 0 && o->torque_scale <= 1))
        return LINDY_ERR_ARG;
    lindy_zero(out->tau, LINDY_NQ_MAX);
    lindy_zero(out->tau_idm, LINDY_NQ_MAX);
    out->nsaturated = 0;
    /* (3.75) on SE(3) and (3.76) */
    real_t err[6], om[6];
    lindy_v3_sub(err, ref->e, est->e);
    lindy_se3_rot_log(ref->rot, est->rot, err + 3);
    const real_t kp = o->omega_radps * o->omega_radps, kd = 2 * o->zeta * o->omega_radps;
    for (int j = 0; j < 6; j++) om[j] = ref->twist_d[j] + kp * err[j] + kd * (ref->twist[j] - est->twist[j]);
    out->err_m = lindy_v3_norm(err);
    out->err_rad = lindy_v3_norm(err + 3);
    /* (3.77): the second-order kinematics of the estimated state with zeta-dot = omega, then (3.71) */
    int rc = lindy_kin_ikm_se3(m, est->e, est->rot, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm1_twist(m, est->twist, k);
    if (rc == LINDY_OK) rc = lindy_kin_dkm2_twist(m, om, k);
    if (rc == LINDY_OK) rc = lindy_idm(m, k, idm, w);
    if (rc != LINDY_OK) return rc;
    for (int i = 0; i < m->nleg; i++) {
        const lindy_actuator_params_t *a = &m->p.leg[i].act;
        const real_t lim = o->torque_scale * a->peak_torque_nm * a->gear_ratio;
        out->tau_idm[i] = idm->tau[i];
        out->tau[i] = idm->tau[i] > lim ? lim : idm->tau[i] < -lim ? -lim : idm->tau[i];
        out->nsaturated += out->tau[i] != idm->tau[i];
    }
    return LINDY_OK;
}

#endif /* LINDY_WITH_FREE_ROTATION */
