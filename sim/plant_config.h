/* Configuration of the plant process (lindy-plant): defaults, the scenario
 * INI file (DESIGN §5) and the command-line overrides.
 *
 * Keys the plant reads, with their defaults (a missing key keeps it):
 *   [scenario] name (free text of at most LINDY_CFG_NAME_MAX characters, not used),
 *              robot = quattro, duration_s = 3.0 (0, LINDY_CFG_RUN_MAX_S] (the
 *              --duration option: (0, LINDY_PLANT_DURATION_MAX_S]), seed = 1
 *              [0, 2^64 - 1]
 *   [trajectory] every key of DESIGN §5 and the added bounds, parsed by
 *              hal/conf/conf_traj.h into a lindy_traj_spec_t with the defaults of
 *              lindy_traj_spec_defaults() (the thesis circle). The playback
 *              source plays exactly that motion (traj_source.h), as lindy-ctl
 *              and lindy-observe do; the spec is planned at load and by
 *              lindy_plant_config_check() whatever the source, so a path the
 *              planner refuses is an error naming the key's line, and one that
 *              leaves the robot's workspace box or reach an error naming the
 *              section's (hal/conf/conf_traj.h lindy_traj_config_check_motion()).
 *              --traj NAME replaces the whole section by a thesis motion.
 *   [noise]    geometry_m = 0 [0, 0.01], mass_frac = 0 [0, 0.99], and the
 *              plant's own keys (plant_geom.h):
 *                friction_frac = 0 [0, 0.99]     joint friction scale error
 *                rod_radius_m = 0 [0, 0.005]     rod radius error
 *                payload_kg = 0 [0, 20]          payload on the tool axis
 *                payload_izz_kgm2 = 0 [0, 1]     its inertia about z_e
 *                payload_com_z_m = 0 [-0.5, 0.5] its mass centre along z_e from the tool's
 *              image_px = 0 [0, 1e6] the camera's edge jitter (render.h), used
 *              when the camera is on; calib_rot_deg [0, 180], calib_pos_m [0, 10],
 *              calib_focal_frac [0, 0.5], calib_center_px [0, 1000], calib_k1 [0, 1]
 *              (all 0) perturb the camera the controller is handed, its mounting and
 *              its intrinsics (lindy-run writes it, sim/camera/camera_model.h
 *              lindy_cam_believed()); ee_noise_m = 1e-4 [0, 0.01] and
 *              ee_noise_deg = 0.01 [0, 10], the end-effector sensor's uniform noise on
 *              position and angle, and ee_latency_s = 0.004 [0, 0.02], its latency from
 *              a sample's instant to its delivery (the plant's sensor, sim/ee_sensor.h,
 *              published on LINDY_RIG_IO: a pose and its instant, no velocity).
 *   [plant]    dt_s = 0.00025 (0, 0.002], dividing the 2 ms control period
 *              mode = lockstep | sync | realtime: lockstep steps as fast as the inputs come,
 *              waiting for each (the tick's ack, the SYNC, the camera request); sync, with
 *              source can only, starts each period at the master's SYNC and waits for
 *              nothing else, as a real rig does (lindy-run --realtime), and runs on by
 *              its own clock while the master is silent (sim/lindy_plant.c
 *              SYNC_LOST_MS); realtime paces the
 *              periods to the plant's own wall clock
 *              source = lcm | playback | stub | can (the emulated CiA 402 drives,
                       sim/drive_bus.h; in lockstep the master's SYNC starts each period)
              can_bus = auto | loopback[:GROUP:PORT] | socketcan:IF (hal/can.h), source can
 *              lcm_url = udpm://239.255.76.67:7667?ttl=0
 *              log = (none) file that receives every encoded ground-truth message
 *              ack_timeout_s = 5 [0.001, 3600] wall-clock wait for a lockstep ack (or SYNC)
 *   [camera]   enabled = off | on: the emulated ROI camera (sim/camera_link.h)
 *              serving roi_request_t on LINDY_ROI_REQUEST with roi_frame_t on
 *              LINDY_ROI_FRAME; off keeps the plant free of its 17 MB ray table
 *              transfer_us = 100 [0, 2000] exposure end to frame publish, within
 *              the cycle (DESIGN §1), before the readout
 *              pixel_rate_mpx_s = 80 [1, 10000] the readout of the windows of one
 *              exposure, one after the other (sim/camera_link.h)
 *   [fault.N]  N = 1, 2, ...: kind, at_s, duration_s, target, rate, with the
 *              rules of sim/fault_spec.h (at most LINDY_FAULT_MAX sections,
 *              each at most once per file). Injected by the plant
 *              (sim/faults.h); nan_torque reaches the controller through the
 *              rig's fault-injection line (rig_io_t, published each period).
 *   [controller], [observer] belong to the controller side (hal/conf/conf_text.h
 *   lindy_cfg_section_owner()): skipped unread.
 * The file's syntax is hal/conf/conf_ini.h's. Any other section or key, a
 * value that does not parse, or one outside its range is an error naming
 * file:line, section, key and the accepted values.
 */
#ifndef LINDY_SIM_PLANT_CONFIG_H
#define LINDY_SIM_PLANT_CONFIG_H

#include <stddef.h>
#include <stdio.h>

#include "camera/camera_model.h"
#include "fault_spec.h"
#include "plant_geom.h"
#include "traj/traj.h"

#define LINDY_PLANT_CFG_STR 256          /**< longest string value, NUL included */
#define LINDY_PLANT_DURATION_MAX_S 86400.0 /**< --duration: the plant alone keeps nothing of a run in memory */

typedef enum { LINDY_PLANT_LOCKSTEP = 0, LINDY_PLANT_REALTIME, LINDY_PLANT_SYNC } lindy_plant_mode_t;
typedef enum { LINDY_PLANT_SRC_LCM = 0, LINDY_PLANT_SRC_PLAYBACK, LINDY_PLANT_SRC_STUB, LINDY_PLANT_SRC_CAN } lindy_plant_src_t;

typedef struct {
    char robot[32];
    double duration_s;                   /**< simulated seconds */
    lindy_plant_noise_t noise;           /**< [noise] plus [scenario] seed */
    lindy_traj_spec_t traj;              /**< [trajectory] */
    double dt_s;                         /**< physics step */
    lindy_plant_mode_t mode;
    lindy_plant_src_t source;
    char lcm_url[LINDY_PLANT_CFG_STR];
    char log_path[LINDY_PLANT_CFG_STR];  /**< empty: no log */
    double ack_timeout_s;
    char can_bus[LINDY_PLANT_CFG_STR];   /**< CAN bus spec, source can */
    int quiet;                           /**< CLI only: no start-up banner */
    int rt_prio;                         /**< CLI only: SCHED_FIFO priority, 0 none (hal/rt_sched.h) */
    int cpu;                             /**< CLI only: CPU to pin to, -1 none */
    int camera;                          /**< [camera] enabled */
    double camera_transfer_us;           /**< [camera] transfer_us */
    double camera_pixel_rate_mpx_s;      /**< [camera] pixel_rate_mpx_s */
    double camera_image_px;              /**< [noise] image_px */
    lindy_cam_calib_err_t calib;         /**< [noise] calib_*: the error of the camera the controller is given */
    double ee_noise_m, ee_noise_deg;     /**< [noise]: the end-effector sensor's (uniform, per sample) */
    double ee_latency_s;                 /**< [noise]: its latency, sample instant to delivery (sim/ee_sensor.h) */
    int nfaults;                         /**< [fault.N] sections, in order of appearance */
    lindy_fault_spec_t faults[LINDY_FAULT_MAX];
} lindy_plant_config_t;

/** The documented defaults. */
void lindy_plant_config_defaults(lindy_plant_config_t *c);

/**
 * Sets one key from its text value. Returns 0, 1 when the key belongs to
 * another process and was skipped, or -1 with a message naming the section,
 * key and accepted values in err (unknown section or key, bad value, a
 * [fault.N] key set twice or a 17th fault section). The checks that need a
 * whole [fault.N] section (kind given, keys that apply to it) are made by
 * lindy_plant_config_load_string() at the end of the text and by
 * lindy_plant_config_check().
 */
int lindy_plant_config_set(lindy_plant_config_t *c, const char *section, const char *key, const char *value, char *err,
                           size_t errsz);

/** Whether a section name is part of the scenario contract. */
int lindy_plant_config_section_known(const char *section);

/**
 * Applies an INI text; name labels messages ("name:line: ..."). Stops at the
 * first error. Returns 0 or -1 with the message in err.
 */
int lindy_plant_config_load_string(lindy_plant_config_t *c, const char *text, const char *name, char *err, size_t errsz);

/** Reads and applies a scenario file. Returns 0 or -1 with the message in err. */
int lindy_plant_config_load_file(lindy_plant_config_t *c, const char *path, char *err, size_t errsz);

/** Checks the combination of keys (robot known, [trajectory] plannable,
 *  dt dividing the period, every [fault.N] complete and consistent). Returns 0
 *  or -1 with the message in err. */
int lindy_plant_config_check(const lindy_plant_config_t *c, char *err, size_t errsz);

/**
 * The command line: --config FILE is applied first, then every other option
 * overrides its key, then lindy_plant_config_check(). Returns 0, 1 when
 * --help was given, 2 when --version was, or -1 with the message in err.
 * Resets getopt's state, so it may be called more than once in one process.
 */
int lindy_plant_config_from_args(lindy_plant_config_t *c, int argc, char **argv, char *err, size_t errsz);

/** Usage text for the command line, on f (stdout for --help). */
void lindy_plant_config_usage(FILE *f, const char *prg);

/** The fault of section number N, or NULL. */
const lindy_fault_spec_t *lindy_plant_config_fault(const lindy_plant_config_t *c, int number);

const char *lindy_plant_mode_name(lindy_plant_mode_t m);
const char *lindy_plant_src_name(lindy_plant_src_t s);

#endif
