/* The [trajectory] section of a scenario file (DESIGN.md section 5), parsed
 * into the core's lindy_traj_spec_t (core/traj/traj.h).
 *
 * The one reader of these keys: the plant (its playback source, through
 * sim/plant_config.h), lindy-observe and the controller (tools/ctl/
 * ctl_config.h) all take the spec from it, so that a file means the same
 * motion to every tool. It lives in hal/conf/ because both the plant and the
 * firmware read it, the firmware may not link the plant, and the core reads
 * no text.
 *
 * Keys, with the defaults of lindy_traj_spec_defaults():
 *   type = circle         circle | halfcircle | square | lissajous | waypoints | hold
 *   size_m = 0.2          number (the planner requires > 0)
 *   planes = xy xz yz     1..LINDY_TRAJ_MAX_PLANES of xy, xz, yz, blank separated
 *   rotate_x_deg = 0, peak_speed_mps = 2.0, peak_accel_mps2 = 39.24, theta_amp_rad = 0,
 *   jerk_mps3 = 3924, theta_speed_radps = 10, theta_accel_radps2 = 200,
 *   theta_jerk_radps3 = 20000, hold_s = 0      numbers
 *   offset_m = 0 0 0      three numbers
 *   freq_ratio = 1 2      two integers >= 1
 *   waypoints = x y z th; x y z th; ...   up to LINDY_TRAJ_MAX_WAYPOINTS rows of 4 numbers
 *                         (no blank before a ';': the INI reader takes " ;" as the start of a comment)
 *   repeat = 1            integer in [1, LINDY_TRAJ_MAX_REPEAT]
 * A key is judged by its syntax here; the ranges that depend on other keys
 * (limits the path cannot keep, too few waypoints) are the planner's
 * (lindy_traj_init()), which names the key in its reason, and where the path
 * goes is lindy_traj_config_check_motion()'s: a planned motion that leaves the
 * robot's workspace, or outlasts the longest run, is refused before anything
 * moves.
 */
#ifndef LINDY_HAL_CONF_TRAJ_H
#define LINDY_HAL_CONF_TRAJ_H

#include <stddef.h>

#include "robot/model.h"
#include "traj/traj.h"

#define LINDY_TRAJ_CONFIG_NKEYS 16 /**< [trajectory] keys */

/** Sets one [trajectory] key from its text. 0, or -1 with "[trajectory] key = 'value': ..." in err. */
int lindy_traj_config_set(lindy_traj_spec_t *spec, const char *key, const char *value, char *err, size_t errsz);

/** Whether key is a [trajectory] key. */
int lindy_traj_config_key_known(const char *key);

/** Where a file's [trajectory] section and its keys are, so that the planner's verdict is
 *  reported at the line of the key its reason names ("size_m: must be > 0"). */
typedef struct {
    int header;                          /**< line of [trajectory], 0 when the file has none */
    int key[LINDY_TRAJ_CONFIG_NKEYS];    /**< line of each key, 0 when absent */
} lindy_traj_lines_t;

/** Notes the line of a [trajectory] key (unknown keys are ignored). */
void lindy_traj_lines_note(lindy_traj_lines_t *l, const char *key, int line);

/** The line of the key a planner's reason starts with ("key: ..."), else the section's header;
 *  0 when the file has no [trajectory]. */
int lindy_traj_lines_find(const lindy_traj_lines_t *l, const char *why);

/**
 * Whether the planned motion t is one the robot of model m can make in a run: it lasts at
 * most LINDY_CFG_RUN_MAX_S (conf_text.h), and its pose at every
 * LINDY_PERIOD_S from 0 and at its end lies in the parameter set's workspace box (work_min,
 * work_max, position and theta) widened by the safety monitor's default margin, the box it
 * stops the robot outside of (core/ctrl/safety.h: 0.02 m, 0.2 rad), and the IKM reaches it
 * (core/kin/kin.h). 0, or -1 with the
 * first instant and pose at fault in err ("leaves the workspace at t = 0.250 s of the motion:
 * ..."), for the caller to put after "file:line: [trajectory]: ".
 */
int lindy_traj_config_check_motion(const lindy_traj_t *t, const lindy_model_t *m, char *err, size_t errsz);

#endif /* LINDY_HAL_CONF_TRAJ_H */
