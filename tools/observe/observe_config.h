/* Configuration of lindy-observe: the scenario file of DESIGN §5 as the plant
 * reads it (sim/plant_config.h, which also holds [noise] calib_*, the error
 * of the camera (mounting and intrinsics) the observer is given:
 * sim/camera/camera_model.h lindy_cam_believed()), and the [observer] section
 * (hal/conf/conf_observer.h), read as the controller reads it.
 */
#ifndef LINDY_TOOLS_OBSERVE_CONFIG_H
#define LINDY_TOOLS_OBSERVE_CONFIG_H

#include <stddef.h>

#include "conf/conf_observer.h"
#include "conf/conf_text.h"
#include "plant_config.h"

typedef struct {
    lindy_plant_config_t plant;
    lindy_conf_observer_t ob; /**< [observer] */
    char name[LINDY_CFG_NAME_MAX + 1]; /**< [scenario] name (its length is the plant's loader's) */
} lindy_observe_config_t;

/** Defaults (the plant's, the observer's, camera on, source playback). */
void lindy_observe_config_defaults(lindy_observe_config_t *c);

/** Reads the scenario file with the nsets --set assignments applied to its text (hal/conf/conf_set.h).
 *  Returns 0, or -1 with "file:line: ..." in err. */
int lindy_observe_config_load(lindy_observe_config_t *c, const char *path, const char *const *sets, int nsets, char *err,
                              size_t errsz);

/** Cross-checks the whole configuration against the robot and camera. 0 or -1 with err. */
int lindy_observe_config_check(const lindy_observe_config_t *c, char *err, size_t errsz);

#endif
