/* The firmware's core for the Quattro: one lindy_cycle_model_t with the
 * robot, camera and trajectory it points to, and the caller-owned
 * lindy_cycle_t it steps, built from plain option values as lindy-ctl builds
 * them from a scenario (tools/lindy_ctl.c). The footprint image, the golden
 * vectors and a processor-in-the-loop image all start from port_fw_init();
 * each then steps lindy_cycle_step(&fw->cm, &fw->cy, ...) with the inputs
 * its HAL gives it. */
#ifndef LINDY_PORT_FW_H
#define LINDY_PORT_FW_H

#include <stdint.h>

#include "cycle/cycle.h"

/** Option values, with the defaults of port_fw_defaults(). */
typedef struct {
    lindy_traj_spec_t traj;         /**< the [trajectory] section (the thesis circle of scenarios/circle-2mps.ini) */
    int space;                      /**< lindy_ctc_space_t (LCS) */
    lindy_real_t omega_radps, zeta; /**< the law's gains (60, 1) */
    lindy_real_t torque_frac;       /**< of the drives' peak torque (1) */
    int window;                     /**< observer window K (4) */
    int fusion;                     /**< 1: encoder rows in the observer (1) */
    lindy_real_t image_sigma_px;    /**< contour noise the observer weights with (0.3) */
    lindy_real_t encoder_sigma_rad; /**< <= 0: the encoders' quantisation, one count / sqrt 12 (0) */
    int64_t period_us;              /**< SYNC period (LINDY_PERIOD_US) */
    int64_t lead_us;                /**< the law's instant after the cycle's (3200, LCS's) */
    int64_t exposure_us;            /**< of each ROI (500) */
    int64_t duration_us;            /**< from READY to the end of the run (2.4 s) */
    lindy_real_t settle_s, hold_s;  /**< before and after the trajectory (0.2, 0.2) */
    lindy_real_t approach_min_s;    /**< shortest blend to the trajectory's start (0.05) */
    lindy_real_t approach_accel;    /**< its largest acceleration, m/s^2 (5) */
} port_fw_opts_t;

/** The firmware's core state: the cycle model and everything it points to, and the cycle. */
typedef struct {
    lindy_model_t model;
    lindy_camera_t cam;
    lindy_traj_t traj;
    lindy_cycle_model_t cm; /**< constant after port_fw_init() */
    lindy_cycle_t cy;
} port_fw_t;

/** The defaults listed above: lindy-ctl's on scenarios/circle-2mps.ini. */
void port_fw_defaults(port_fw_opts_t *o);

/**
 * Builds fw for lindy_params_quattro and its camera, plans o->traj around
 * its home pose and sets the cycle up; the cycle is left in BOOT, and the
 * caller reports the drives booted with lindy_cycle_booted(). Nothing is
 * allocated. LINDY_OK, or the first stage's error, with *why (when not NULL)
 * naming what was rejected.
 */
int port_fw_init(port_fw_t *fw, const port_fw_opts_t *o, const char **why);

#endif
