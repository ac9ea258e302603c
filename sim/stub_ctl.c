/* Stub controller (see stub_ctl.h). */
#include "stub_ctl.h"

#include <string.h>

int lindy_stub_ctl_init(lindy_stub_ctl_t *c, const lindy_robot_params_t *p)
{
    memset(c, 0, sizeof *c);
    int rc = lindy_model_init(&c->model, p, NULL);
    if (rc != LINDY_OK) return rc;
    rc = lindy_kin_ikm(&c->model, c->model.p.home, &c->kin);
    if (rc != LINDY_OK) return rc;
    c->nleg = c->model.nleg;
    for (int j = 0; j < 4; j++) c->home[j] = c->model.p.home[j];
    for (int i = 0; i < c->nleg; i++) c->q_home[i] = c->kin.q[i];
    return LINDY_OK;
}

int lindy_stub_ctl_torque(lindy_stub_ctl_t *c, const double pose[4], const double q[LINDY_MAX_LEGS],
                          const double qd[LINDY_MAX_LEGS], double tau[LINDY_MAX_LEGS])
{
    lindy_real_t x[4], zero[4] = { 0, 0, 0, 0 };
    for (int j = 0; j < 4; j++) x[j] = (lindy_real_t)pose[j];
    int rc = lindy_kin_state(&c->model, x, zero, zero, &c->kin);
    if (rc == LINDY_OK) rc = lindy_idm(&c->model, &c->kin, &c->idm, &c->work);
    if (rc != LINDY_OK) return rc;
    for (int i = 0; i < c->nleg; i++)
        tau[i] = c->idm.tau[i] + LINDY_STUB_KP * (c->q_home[i] - q[i]) - LINDY_STUB_KD * qd[i];
    return LINDY_OK;
}
