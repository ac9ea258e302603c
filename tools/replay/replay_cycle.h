/* The replayed stages of lindy-ctl's cycle on a recorded run, shared by
 * lindy-replay (the observer estimated again) and lindy-video (the camera
 * video with the fits drawn on it), so that neither can drift from the
 * other or from the cycle.
 *
 * lindy_replay_configure() builds the controller's model and cycle model
 * from RUNDIR/metrics.json's scenario_file, the --set options ([observer]
 * keys only) and RUNDIR/camera.ini, as lindy-ctl does; lindy_replay_load()
 * reads RUNDIR/run.lcmlog (replay_log.h) and checks that every cycle's
 * telemetry is there. Each cycle is then stepped in order:
 * lindy_replay_inputs() rebuilds its inputs from its telemetry and the
 * frames it took, lindy_replay_step() runs the edge fit, the observer and
 * the ROI prediction (core/cycle/cycle.h lindy_cycle_vision,
 * lindy_cycle_roi_prediction) with the rest of the cycle's state taken from
 * the telemetry. Errors are printed on stderr after the tool's name.
 */
#ifndef LINDY_TOOLS_REPLAY_CYCLE_H
#define LINDY_TOOLS_REPLAY_CYCLE_H

#include "../ctl/ctl_config.h"
#include "cycle/cycle.h"
#include "replay_log.h"
#include "robot/robot_params.h"

typedef struct {
    const char *tool;             /**< the name errors are printed after */
    lindy_ctl_config_t cfg;
    const lindy_robot_params_t *p;
    lindy_model_t model;
    lindy_camera_t cam;           /**< the camera the controller believed in */
    lindy_traj_t traj;
    lindy_cycle_model_t cm;
    lindy_replay_log_t log;
    char scenario[1024];
    lindy_cycle_t cy;             /**< the replayed stages' state: the part of lindy_cycle_t they use */
} lindy_replay_run_t;

/** The run's scenario, camera and models. 0, or 1 with the reason printed. */
int lindy_replay_configure(lindy_replay_run_t *r, const char *tool, const char *dir, const char **sets, int nsets);

/** DIR/run.lcmlog, with telemetry and ground truth, every cycle's telemetry present. 0, or 1 printed. */
int lindy_replay_load(lindy_replay_run_t *r, const char *dir);

/** The index of the request of seq in the log's requests (sent in seq order), -1 when none. */
long lindy_replay_request_index(const lindy_replay_log_t *l, int64_t seq);

/** Cycle k's inputs: q its encoders, in its time, encoders, rates and frames. 0, or 1 printed
 *  (a frame the cycle took is not in the log: the run cannot be replayed). */
int lindy_replay_inputs(const lindy_replay_run_t *r, long k, lindy_cycle_in_t *in, lindy_real_t q[LINDY_NQ_MAX]);

/** Cycle k's replayed stages on in (from lindy_replay_inputs()); out gets their outputs. */
void lindy_replay_step(lindy_replay_run_t *r, long k, const lindy_cycle_in_t *in, const lindy_real_t q[LINDY_NQ_MAX],
                       lindy_cycle_out_t *out);

#endif
