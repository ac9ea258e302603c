/* Helpers shared by the two layouts' geometry (plant_geom.c, plant_geom_delta.c). */
#ifndef LINDY_SIM_PLANT_GEOM_INT_H
#define LINDY_SIM_PLANT_GEOM_INT_H

#include "kin/kin.h"
#include "plant_geom.h"
#include "robot/model.h"

typedef struct {
    uint64_t s;
} lindy_pg_rng_t;

/** Uniform in [-1, 1), xorshift64*. */
double lindy_pg_rng_unit(lindy_pg_rng_t *r);
/** 1 + frac u, u uniform in [-1, 1). */
double lindy_pg_scale(lindy_pg_rng_t *r, double frac);
/** Any orthonormal frame (x, y, z) completing a unit x. */
void lindy_pg_complete_frame(const double x[3], double y[3], double z[3]);
/** Body of mass `mass` s at com with principal moments ik s about the frame (x, y, z). */
void lindy_pg_body_from(lindy_plant_body_t *b, double mass, const double com[3], const double ik[3], const double x[3],
                        const double y[3], const double z[3], double s);
/** Writes msg to err; returns -1. */
int lindy_pg_fail(char *err, int errsz, const char *msg);
/** The tool and the payload folded into it (needs g->e, g->xe). */
void lindy_pg_tool(lindy_plant_geom_t *g, const lindy_robot_params_t *p, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng);
/** The Delta's platform, screw leg and tool, after the RSS legs (plant_geom_delta.c). */
int lindy_pg_delta(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng, char *err, int errsz);

/** The rod as a thin-walled tube of mass `mass` scaled by s, from rod->upper to rod->lower (sets its length). */
void lindy_pg_rod_body(lindy_plant_rod_t *rod, double mass, double s);
/** The Orthoglide's legs and platform (plant_geom_orthoglide.c). */
int lindy_pg_orthoglide(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k,
                        const lindy_plant_noise_t *n, lindy_pg_rng_t *rng, char *err, int errsz);
/** A bar element of the parameter set's mass properties b, scaled by s, from rod->upper to rod->lower. */
void lindy_pg_bar_body(lindy_plant_rod_t *rod, const lindy_body_params_t *b, double s);
/** What the planar layout relies on (one-rod legs, motor axes along z_e = z_o, ...), or -1 with a message. */
int lindy_pg_planar_check(const lindy_model_t *m, char *err, int errsz);
/** The planar platform (the tool at E) after the legs (plant_geom_planar.c). */
int lindy_pg_planar(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                    lindy_pg_rng_t *rng);

/** The Gough-Stewart's legs and platform (plant_geom_gough.c); k from lindy_kin_ikm_se3 at home. */
int lindy_pg_gough(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng, char *err, int errsz);

#endif
