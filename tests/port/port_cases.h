/* The golden-vector cases, one source for the host reference and the target:
 * each case runs the core on the inputs of port_inputs.h and reports every
 * result through port_emit(), which the host writes out as the expected
 * values and the target compares with them. */
#ifndef LINDY_PORT_CASES_H
#define LINDY_PORT_CASES_H

#include "ctrl/ctc.h"
#include "kin/kin.h"
#include "lindy_types.h"
#include "vision/camera.h"
#include "vision/edge_fit.h"
#include "vision/observer.h"

typedef enum {
    PORT_CASE_IKM,
    PORT_CASE_FKM,
    PORT_CASE_DKM,
    PORT_CASE_IDM,
    PORT_CASE_EDGE,
    PORT_CASE_VVS,
    PORT_CASE_CTC,
    PORT_CASE_CYCLE,
    PORT_NCASES
} port_case_t;

/** Cases that involve only correctly rounded operations (+ - * / sqrt): bit-identical in double. */
#define PORT_CASE_EXACT(c) ((c) == PORT_CASE_EDGE)

/**
 * Reports one result vector of case c; status-like integers are passed as
 * reals. Provided by the host generator and by the target checker.
 */
void port_emit(int c, const lindy_real_t *v, int n);

/** Called at each full cycle's start and end (the target counts instructions and stack between them). */
void port_cycle_begin(void);
void port_cycle_end(void);

/** The firmware's state: model, camera, observer, controller, caller-owned as in lindy-ctl. */
typedef struct {
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_obs_t obs;
    lindy_ctc_t ctc;
    lindy_scratch_t scratch; /**< kin, LA work and stage arrays: shared by obs and ctc, which never run at once */
    lindy_edge_opts_t eo;
    lindy_edge_result_t fit;
} port_fw_t;

/** One cycle's inputs as lindy-ctl gets them from the HAL. */
typedef struct {
    lindy_roi_t roi;
    int leg;
    lindy_real_t pred[2][3];
    int64_t t_us;
    lindy_real_t q[LINDY_NQ_MAX];
    lindy_ctc_ref_t ref;
} port_cycle_in_t;

/** Initialises the firmware state for the Quattro (fusion on), observer started from q0 at t = 0. */
int port_fw_init(port_fw_t *fw, const lindy_real_t q0[LINDY_NQ_MAX], int fusion);

/**
 * The full core cycle, as tests/bench/observer/bench_cycle.c and lindy-ctl
 * run it: edge fit, observer push and update (with the encoders when fusion
 * is on), prediction to the torque instant, LCS-CTC step.
 */
int port_fw_cycle(port_fw_t *fw, const port_cycle_in_t *in, lindy_ctc_out_t *out);

/** Runs every case on fw (reinitialised per case). Returns the number of cases run. */
int port_run_cases(port_fw_t *fw);

#endif
