/* The MJCF writer's parts both layouts share (plant_mjcf.c, plant_mjcf_delta.c). */
#ifndef LINDY_SIM_PLANT_MJCF_INT_H
#define LINDY_SIM_PLANT_MJCF_INT_H

#include <stddef.h>

#include "plant_mjcf.h"

#define V3 "%.17g %.17g %.17g"
#define A3(v) (v)[0], (v)[1], (v)[2]

/** A growing text buffer; oom latches the first allocation failure. */
typedef struct {
    char *buf;
    size_t len, cap;
    int oom;
} lindy_mjcf_buf_t;

void lindy_mjcf_printf(lindy_mjcf_buf_t *s, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
/** r = a - b */
void lindy_mjcf_rel(double r[3], const double a[3], const double b[3]);
/** <inertial> of body b in a body frame whose origin is at `origin` (world, home). */
void lindy_mjcf_inertial(lindy_mjcf_buf_t *s, const lindy_plant_body_t *b, const double origin[3]);
/** A capsule geom from a to b (world, home) in a body frame with origin `origin`. */
void lindy_mjcf_capsule(lindy_mjcf_buf_t *s, const double a[3], const double b[3], const double origin[3],
                       double radius);
/** RSS leg i: motor hinge q<i>, arm<i>, rods rod<i>_<r> on universal joints. */
void lindy_mjcf_leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i);
/** The loop closures' solref / solimp attributes. */
void lindy_mjcf_soft(char *buf, size_t n, const lindy_plant_mjcf_opts_t *o);
/** The connect closing rod i_r on body2 at its lower joint centre. */
void lindy_mjcf_wrist(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i, int r, const char *body2,
                      const char *soft);
/** Allocates the buffer and writes everything up to <worldbody>; -1 when out of memory. */
int lindy_mjcf_open(lindy_mjcf_buf_t *s, const char *model, const lindy_plant_geom_t *g,
                    const lindy_plant_mjcf_opts_t *o);
/** Writes the motors m<i> on q<i> and the end; the text, or NULL (buffer freed) when out of memory. */
char *lindy_mjcf_close(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g);
/** The Delta's MJCF (plant_mjcf_delta.c). */
char *lindy_mjcf_delta(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o);
/** The planar layout's MJCF: 3-RRR, five-bar (plant_mjcf_planar.c). */
char *lindy_mjcf_planar(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o);
/** The Orthoglide's MJCF (plant_mjcf_orthoglide.c). */
char *lindy_mjcf_orthoglide(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o);

/** The Gough-Stewart's MJCF (plant_mjcf_gough.c). */
char *lindy_mjcf_gough(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o);

#endif
