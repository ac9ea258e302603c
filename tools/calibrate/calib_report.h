/* lindy-calibrate's report: DIR/calibration.json (README "Vision",
 * calibration: the estimate's errors against the plant's true camera, which
 * is read only to report, the residuals, the condition numbers, the
 * intrinsics, the coarse-to-fine correction, and every pose) and the summary
 * on stdout.
 */
#ifndef LINDY_TOOLS_CALIB_REPORT_H
#define LINDY_TOOLS_CALIB_REPORT_H

#include "calib_c2f.h"
#include "calib_collect.h"
#include "calib_estimate.h"
#include "calib_poses.h"
#include "calib_scenario.h"

/** Writes path; set_entries is the estimate's set's pose count. 0, or -1 when it cannot be written. */
int lindy_calib_write_json(const char *path, const char *scenario_file, const lindy_calib_scen_t *sc, int set_entries,
                           const lindy_calib_plan_t *plan, const lindy_calib_collect_t *c1, const lindy_calib_collect_t *col,
                           const lindy_calib_est_t *e1, const lindy_calib_est_t *e, const lindy_camera_params_t *truth,
                           const lindy_camera_params_t *believed, int rc_c2f, const lindy_calib_c2f_t *off,
                           const lindy_camera_params_t *fine, double wall_s);

/** The summary lines on stdout. */
void lindy_calib_print_summary(const lindy_calib_collect_t *col, const lindy_calib_est_t *e, const lindy_camera_params_t *truth,
                               const lindy_camera_params_t *believed, int intr_auto, const char *out);

#endif /* LINDY_TOOLS_CALIB_REPORT_H */
