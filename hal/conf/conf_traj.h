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
 * (lindy_traj_init()), which names the key in its reason.
 */
#ifndef LINDY_HAL_CONF_TRAJ_H
#define LINDY_HAL_CONF_TRAJ_H

#include <stddef.h>

#include "traj/traj.h"

/** Sets one [trajectory] key from its text. 0, or -1 with "[trajectory] key = 'value': ..." in err. */
int lindy_traj_config_set(lindy_traj_spec_t *spec, const char *key, const char *value, char *err, size_t errsz);

/** Whether key is a [trajectory] key. */
int lindy_traj_config_key_known(const char *key);

#endif /* LINDY_HAL_CONF_TRAJ_H */
