/* lindy-ctl's side of the processor in the loop (README "Processor in the
 * loop"): `lindy-ctl --pil cortex-m7` steps the cycle on the emulated
 * Cortex-M7 instead of the host.
 *
 * lindy_pil_open() starts qemu-system-arm (mps2-an500) with the PIL image
 * (build/pil/cortex-m7/pil.elf, tests/pil/) and the instruction-count plugin,
 * its semihosting channel on two pipes, and sends the cycle model (the wire
 * format of pil_wire.h); the target builds its own model from it and its
 * compiled-in parameter set, and refuses a set whose digest differs.
 * lindy_pil_step() takes the place of lindy_cycle_step() in the cycle: it
 * sends the inputs, steps the host's own copy of the cycle on the same inputs
 * while the target computes (the shadow: lindy-ctl's lindy_cycle_t, which the
 * app keeps reading for its bookkeeping), and returns the target's outputs,
 * which go to the drives and the camera; every cycle it records how far the
 * two differ. What the app does to the shadow's supervisor between steps
 * (lindy_cycle_booted, lindy_sm_raise) is replayed on the target before its
 * next step, so both supervisors see the same history.
 * A malformed, refused or missing reply (2 s) fails the link: from that
 * cycle on the outputs are the shadow's with zero torque, and the shadow's
 * supervisor is stopped (LINDY_CAUSE_OPERATOR: the stop comes from outside
 * the cycle), which disables the drives after its stop window and ends SAFE;
 * the error is kept and counted.
 * lindy_pil_finish() ends the target (QUIT, its stack figure) and reads the
 * per-cycle instruction counts; lindy_pil_json() writes the "pil" block of
 * ctl.json.
 * Test hook: LINDY_PIL_INJECT=KIND:CYCLE injects a fault at that cycle:
 * corrupt, stall, exit (the target's, tests/pil/pil_main.c), host-corrupt (a
 * STEP with a bad CRC), host-digest (a wrong parameter digest in the model).
 */
#ifndef LINDY_TOOLS_PIL_HOST_H
#define LINDY_TOOLS_PIL_HOST_H

#include <stdio.h>
#include <sys/types.h>

#include "pil_wire.h"

/** A reply's wall-time limit: a step takes about 1 ms under QEMU, and the plant waits 5 s for
 *  the next SYNC ([plant] ack_timeout_s), which must not run out first; nor must lindy-run's
 *  stall bound (1.5 s without a message, tools/run/run_supervise.h), so that a silent target
 *  is the controller's own named fault rather than a stalled lindy-ctl. */
#define LINDY_PIL_STEP_TIMEOUT_MS 1000
#define LINDY_PIL_OPEN_TIMEOUT_MS 30000 /**< QEMU's start and the target's model set-up */

/** lindy_pil_step()'s results. */
enum { LINDY_PIL_OK = 0, LINDY_PIL_FAILED = 1, LINDY_PIL_DOWN = 2 };

/** Target against shadow, over the cycles the target answered. */
typedef struct {
    long cycles;                 /**< cycles compared */
    long identical;              /**< ... with bit-identical torques and estimates */
    long first_diff_cycle;       /**< the first that is not, -1 */
    double tau_max_nm;           /**< max |tau_target - tau_host| over the motors */
    long tau_max_cycle;
    double pos_max_m, rot_max_rad; /**< max |delta E| and |delta theta| of the estimate (meas.x) */
    double vel_max_mps;          /**< max |delta E-dot| */
    long state_cycles;           /**< action or supervisor states differ */
    long roi_cycles;             /**< the ROI request differs (sent, placed, window, start) */
    long fit_cycles;             /**< the frame fit differs (fitted, rc, leg, sides) */
    long rc_cycles;              /**< law or observer status, or the NaN guard, differ */
} lindy_pil_diff_t;

typedef struct {
    int active;                  /**< the target accepted the model */
    int failed;                  /**< the link failed: the torque stays off */
    const char *target, *board;
    pid_t qemu;                  /**< -1 once reaped */
    int to_fd, from_fd;          /**< the host's ends of the two pipes */
    uint32_t seq;
    double t_open_s, wall_s;
    char dir[1024];              /**< where pil.log and pil_icount.bin go */
    int tmp_dir;                 /**< dir is a temporary one: removed at the end */
    lindy_sm_state_t last_state; /**< the shadow's supervisor after the last step */
    long last_causes[LINDY_CAUSE_COUNT];
    lindy_pil_diff_t d;
    int err_code;                /**< pil_err_t of the failure */
    long err_cycle;
    char err[384];
    long errors[PIL_E_COUNT];
    int inject_kind;             /**< test hook (see above), 0 none */
    long inject_cycle;
    pil_wire_ack_t ack;
    double undist_diff, traj_end_diff_s, start_pose_diff; /**< the target's model against the host's */
    long bye_cycles, stack_used; /**< from the target's BYE, -1 without */
    int target_exit;             /**< QEMU's exit status, -1 unknown */
    long windows;                /**< instruction-count windows recorded */
    unsigned long long instr_max, instr_p50;
    uint8_t tx[PIL_WIRE_MAX_MSG], rx[PIL_WIRE_MAX_MSG];
} lindy_pil_t;

/** 1 when `target` names a PIL target ("cortex-m7"). */
int lindy_pil_known(const char *target);

/**
 * Starts the target for `target` ("cortex-m7") and hands it the model: the parameter set
 * (by name and digest), the believed camera cm->cam->p, the trajectory spec, the options
 * and timing of cm. out_dir (or a temporary directory when NULL) gets pil.log (QEMU's and
 * the target's output) and pil_icount.bin. 0, or -1 with err.
 */
int lindy_pil_open(lindy_pil_t *p, const char *target, const char *out_dir, const lindy_robot_params_t *params,
                   const lindy_cycle_model_t *cm, const lindy_traj_spec_t *traj, char *err, size_t errsz);

/** One cycle on the target with the shadow beside it (see above). LINDY_PIL_OK; LINDY_PIL_FAILED
 *  in the cycle the link failed (p->err); LINDY_PIL_DOWN after. */
int lindy_pil_step(lindy_pil_t *p, const lindy_cycle_model_t *cm, lindy_cycle_t *shadow, const lindy_cycle_in_t *in,
                   lindy_cycle_out_t *out);

/** Ends the target and QEMU and reads the instruction counts. */
void lindy_pil_finish(lindy_pil_t *p);

/** The `"pil": {...}` member (no separator) of ctl.json. */
void lindy_pil_json(const lindy_pil_t *p, FILE *f);

//---- pil_report.c: the comparison and the figures

/** Adds one cycle's target output o against the shadow's so to d. */
void lindy_pil_compare(lindy_pil_diff_t *d, long k, const lindy_cycle_out_t *o, const lindy_cycle_out_t *so);

/** Reads the plugin's per-window counts (8-byte little-endian each): their number, max and
 *  median. -1 when the file cannot be read. */
long lindy_pil_read_counts(const char *path, unsigned long long *max, unsigned long long *p50);

#endif
