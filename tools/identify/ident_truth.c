/* The plant's true dynamic parameters (ident_truth.h). */
#include "ident_truth.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "conf/conf_params.h"

static void scale_body(lindy_body_params_t *b, double s)
{
    b->mass_kg = (lindy_real_t)(b->mass_kg * s);
    for (int c = 0; c < 3; c++) b->inertia_kgm2[c] = (lindy_real_t)(b->inertia_kgm2[c] * s);
}

static double ratio(double a, double b) { return b > 0 ? a / b : 1; }

static void scale_friction(lindy_friction_params_t *f, double fv, double fc)
{
    f->viscous = (lindy_real_t)fv;
    f->coulomb = (lindy_real_t)fc;
}

int ident_truth(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_plant_noise_t *noise, double *pi,
                char *err, int errsz)
{
    lindy_plant_geom_t *g = malloc(sizeof *g);
    lindy_model_t *mt = malloc(sizeof *mt);
    if (!g || !mt) {
        free(g);
        free(mt);
        snprintf(err, (size_t)errsz, "out of memory");
        return -1;
    }
    int rc = lindy_plant_geom_build(g, &m->p, noise, err, errsz);
    lindy_robot_params_t p = m->p;
    if (rc == 0) {
        for (int i = 0; i < m->nleg; i++) {
            lindy_leg_params_t *lg = &p.leg[i];
            scale_body(&lg->upper, ratio(g->arm[i].mass, m->p.leg[i].upper.mass_kg));
            scale_body(&lg->lower, ratio(g->rod[i][0].body.mass + g->rod[i][1].body.mass, m->p.leg[i].lower.mass_kg));
            scale_friction(&lg->act.friction, g->motor_fv[i], g->motor_fc[i]);
            scale_friction(&lg->elbow, 2 * g->elbow_fv[i], 2 * g->elbow_fc[i]);
            scale_friction(&lg->wrist, 2 * g->wrist_fv[i], 2 * g->wrist_fc[i]);
        }
        /* sim/plant_geom.c: nacelle elements 0 and 2 the lateral bars, 1 [C2 C3], 3 [C4 C1] */
        const lindy_plant_body_t *nb[4] = { &g->lat1, &g->cen23, &g->lat2, &g->cen41 };
        for (int e = 0; e < 4 && e < p.nnacelle; e++) {
            scale_body(&p.nacelle[e].body, ratio(nb[e]->mass, m->p.nacelle[e].body.mass_kg));
            if (p.nacelle[e].dir_sign != 0) scale_friction(&p.nacelle[e].joint, 2 * g->pivot_fv, 2 * g->pivot_fc);
        }
        scale_body(&p.tool, ratio(g->tool.mass - noise->payload_kg, m->p.tool.mass_kg));
        char why[256];
        const lindy_regr_payload_t pl = { (lindy_real_t)noise->payload_kg, (lindy_real_t)noise->payload_izz,
                                          (lindy_real_t)noise->payload_com_z };
        lindy_real_t v[LINDY_REGR_MAX_NP];
        if (lindy_conf_params_model(mt, &p, &pl, why, sizeof why) || lindy_regr_pack(mt, l, v) != LINDY_OK) {
            snprintf(err, (size_t)errsz, "the plant's parameters: %s", why);
            rc = -1;
        } else {
            for (int j = 0; j < l->np; j++) pi[j] = v[j];
        }
    }
    free(g);
    free(mt);
    return rc;
}
