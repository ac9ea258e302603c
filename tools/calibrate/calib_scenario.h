/* The scenario lindy-calibrate is given: the keys it takes itself, and the
 * sections it hands on to the run it derives (the calibration motion).
 *
 *   [scenario]     name, robot, seed; duration_s is the motion's own
 *   [calibration]  the poses (calib_poses.h) and intrinsics = auto | none |
 *                  all | a comma list of focal, center, k1 (calib_estimate.h)
 *   [noise]        copied; calib_rot_deg, calib_pos_m, calib_focal_frac,
 *                  calib_center_px, calib_k1 (sim/plant_config.h's ranges)
 *                  also make the camera believed before calibrating
 *   [controller], [observer]
 *                  kept after the calibration's own keys, except those the
 *                  calibration's run sets (space, degraded_max_s; roi_px,
 *                  fusion, div_count), whose reasons calib_scenario.c gives
 *   [trajectory]   replaced by the calibration motion
 *   [plant], [camera], [fault.N]
 *                  copied
 */
#ifndef LINDY_TOOLS_CALIB_SCENARIO_H
#define LINDY_TOOLS_CALIB_SCENARIO_H

#include <stddef.h>
#include <stdint.h>

#include "calib_poses.h"
#include "camera/camera_model.h"
#include "conf/conf_ini.h"
#include "conf/conf_text.h"

#define LINDY_CALIB_SCEN_TEXT_MAX (LINDY_CFG_FILE_MAX + 8192) /**< the sections handed on */

/** The user's scenario as read. */
typedef struct {
    char *copy;       /* the sections handed on, as INI text */
    size_t cap;
    char name[LINDY_CFG_NAME_MAX + 1], robot[32];
    uint64_t seed;
    lindy_cam_calib_err_t calib; /* [noise] calib_*: the camera believed before calibrating */
    unsigned free_intr;          /* [calibration] intrinsics: LINDY_CALIB_FREE_* refined beside the pose */
    int intr_auto;               /* intrinsics = auto: all refined, kept only when the poses say the believed are off */
    lindy_calib_plan_opts_t plan;
    char ctl[8192], obs[8192]; /* the user's [controller] and [observer] keys, after the calibration's own */
    int in_copy;      /* the current section is copied */
    char section[LINDY_INI_NAME_MAX + 1];
} lindy_calib_scen_t;

/** Reads path with the --set assignments applied (hal/conf/conf_set.h). 0, or -1 with the reason in err;
 *  lindy_calib_scen_free() in either case. */
int lindy_calib_scen_read(const char *path, const char *const *sets, int nsets, lindy_calib_scen_t *s, char *err, size_t errsz);

void lindy_calib_scen_free(lindy_calib_scen_t *s);

#endif /* LINDY_TOOLS_CALIB_SCENARIO_H */
