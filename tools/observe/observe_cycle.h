/* The cycle lindy-observe steps: core/cycle's lindy_cycle_model_t built from
 * the observer side's configuration (tools/observe/observe_config.h: edge
 * fit, ROI prediction, [observer], the exposure) and, for what lindy-observe
 * does not configure, what lindy-ctl runs when a scenario leaves
 * [controller] out: the control law's and the supervisor's defaults with the
 * robot's workspace, lindy-ctl's settle, hold and approach, and the latency
 * model's lead of LCS (lindy_ctl_model_lead_s). So the observer is judged in
 * the cycle the controller runs, with the same plan and the same prior.
 */
#ifndef LINDY_TOOLS_OBSERVE_CYCLE_H
#define LINDY_TOOLS_OBSERVE_CYCLE_H

#include "cycle/cycle.h"
#include "observe_config.h"

/**
 * Fills cm for the robot p, on the caller's model, camera (the one the
 * observer believes in) and trajectory, which cm keeps by pointer. The
 * encoders' noise is their quantisation unless the file set
 * encoder_sigma_rad. No timer. Returns LINDY_OK, or LINDY_ERR_ARG on NULL
 * or a robot without LINDY_CYCLE_NQ legs; lindy_cycle_init() checks the rest.
 */
int lindy_observe_cycle_model(const lindy_observe_config_t *c, const lindy_robot_params_t *p,
                              const lindy_model_t *model, const lindy_camera_t *cam, const lindy_traj_t *traj,
                              lindy_cycle_model_t *cm);

#endif
