/* The firmware's core state and cycle (see port_cases.h), shared by the
 * golden-vector images and the footprint image. */
#include <string.h>

#include "port_cases.h"

int port_fw_init(port_fw_t *fw, const lindy_real_t q0[LINDY_NQ_MAX], int fusion)
{
    int rc = lindy_model_init(&fw->model, &lindy_params_quattro, NULL);
    if (rc == LINDY_OK) rc = lindy_camera_init(&fw->cam, &lindy_params_quattro.camera);
    lindy_obs_opts_t oo;
    lindy_obs_defaults(&oo);
    oo.fusion = fusion;
    lindy_ctc_opts_t co;
    lindy_ctc_defaults(&co);
    lindy_edge_defaults(&fw->eo);
    if (rc == LINDY_OK) rc = lindy_obs_init(&fw->obs, &fw->model, &fw->cam, &oo, &fw->scratch);
    if (rc == LINDY_OK) rc = lindy_obs_start(&fw->obs, 0, q0, NULL, fw->model.p.home);
    if (rc == LINDY_OK) rc = lindy_ctc_init(&fw->ctc, &fw->model, &fw->cam, &co, &fw->scratch);
    return rc;
}

int port_fw_cycle(port_fw_t *fw, const port_cycle_in_t *in, lindy_ctc_out_t *out)
{
    int rc = lindy_edge_fit(&fw->cam, &in->roi, (const lindy_real_t(*)[3])in->pred, &fw->eo, &fw->fit);
    if (rc == LINDY_OK) rc = lindy_obs_push(&fw->obs, in->leg, 0, in->t_us, &fw->fit);
    const lindy_obs_input_t oin = { in->q, in->t_us, NULL };
    if (rc == LINDY_OK) rc = lindy_obs_update(&fw->obs, &oin);
    lindy_ctc_meas_t meas;
    memset(&meas, 0, sizeof meas);
    /* The torque applies half a cycle plus the CAN latency after the exposure. */
    lindy_obs_predict(&fw->obs, in->t_us + 4500, NULL, meas.x, meas.xd);
    const int rc2 = lindy_ctc_step(&fw->ctc, &in->ref, &meas, out);
    return rc != LINDY_OK ? rc : rc2;
}
