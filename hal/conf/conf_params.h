/* Dynamic parameter files (lindy-identify's DIR/params.ini, read by lindy-ctl and lindy-run
 * --params FILE): the parameter vector pi of core/dyn/regressor.h by name, so that the
 * controller's IDM runs on an identified set instead of the parameter set's nominal one.
 *
 *   [params]   robot = quattro          the parameter set the values belong to
 *   [leg1]     upper.M = 1.25           one section per owner: the part of the parameter's
 *              act.FV = 0.03 ...        name (lindy_regr_par_name) before its first '.',
 *   [nac2]     IZZ = ...                the rest as the key
 *   [tool]     MZ = ...
 *   [payload]  M = ...
 *
 * Every parameter of the robot's layout must be given exactly once; an unknown section or
 * key, a repeated key, a value that is no finite number, a mass, moment of inertia, rotor
 * inertia or friction coefficient below 0, any value beyond LINDY_CONF_PARAMS_ABS_MAX, or a
 * set the model cannot hold (lindy_regr_unpack: a mass centre off its element, a negative
 * central moment; lindy_model_init refusing it) is an error naming the file and, where there
 * is one, the line.
 */
#ifndef LINDY_HAL_CONF_PARAMS_H
#define LINDY_HAL_CONF_PARAMS_H

#include <stddef.h>
#include <stdio.h>

#include "dyn/regressor.h"
#include "robot/model.h"

/** Largest magnitude of any value (kg, kg m, kg m^2, Nm s/rad, Nm): far beyond any robot of the capacities. */
#define LINDY_CONF_PARAMS_ABS_MAX 1e4

/**
 * Reads FILE for the robot of model m (built from its nominal parameter set).
 * On success *p is m's parameter set with the file's dynamic parameters and *payload the
 * payload to set on the model built from it (lindy_model_set_payload). 0, or -1 with
 * "file[:line]: ..." in err.
 */
int lindy_conf_params_load(const lindy_model_t *m, const char *robot, const char *path, lindy_robot_params_t *p,
                           lindy_regr_payload_t *payload, char *err, size_t errsz);

/** The model of lindy_conf_params_load's result: lindy_model_init and the payload. 0, or -1 with err. */
int lindy_conf_params_model(lindy_model_t *out, const lindy_robot_params_t *p, const lindy_regr_payload_t *payload,
                            char *err, size_t errsz);

/** Writes pi (np values of m's layout) in the format above, comment (may be NULL) as a leading
 *  '; ' line. 0, or -1 (a write failed, a bad argument). */
int lindy_conf_params_write(FILE *f, const lindy_model_t *m, const char *robot, const lindy_real_t *pi, const char *comment);

#endif /* LINDY_HAL_CONF_PARAMS_H */
