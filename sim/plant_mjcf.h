/* MJCF text of the simulated mechanism (MuJoCo 2.2 schema). */
#ifndef LINDY_SIM_PLANT_MJCF_H
#define LINDY_SIM_PLANT_MJCF_H

#include "plant_geom.h"

typedef struct {
    double dt_s;          /**< physics step */
    double loop_tc_s;     /**< solref time constant of the loop closures */
    double loop_dmin, loop_dmax; /**< solimp impedance range of the loop closures */
} lindy_plant_mjcf_opts_t;

/**
 * Writes the MJCF of the mechanism g into a heap buffer (caller frees).
 * Every body frame is parallel to the base frame at the home configuration,
 * the motor hinges carry ref = q_home so that qpos is the joint angle of the
 * core's convention, and every loop is closed at qpos0.
 * Returns NULL when out of memory.
 */
char *lindy_plant_mjcf(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o);

#endif
