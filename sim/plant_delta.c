/* The Delta's parts of the plant (plant_int.h): its bodies, the capsules the
 * camera sees beyond the legs, and the telescoping friction of the screw
 * leg (plant_mjcf_delta.c writes the model). */
#include <math.h>

#include "plant_int.h"

int lindy_plant_delta_index(lindy_plant_t *pl, char *err, int errsz)
{
    const mjModel *m = pl->m;
    /* every rod ends on the platform */
    pl->nbar = 1;
    if ((pl->bar_body[0] = lindy_plant_find(m, mjOBJ_BODY, "platform", err, errsz)) < 0) return -1;
    pl->bar_body[1] = pl->bar_body[0];
    for (int i = 0; i < pl->g.nrss; i++) pl->leg_bar[i] = 0;
    pl->theta_body = pl->tool_body;
    if ((pl->shaft_body = lindy_plant_find(m, mjOBJ_BODY, "shaft", err, errsz)) < 0) return -1;
    static const char *const slide[2] = { "telescope_a", "telescope_b" };
    for (int k = 0; k < 2; k++) {
        int j = lindy_plant_find(m, mjOBJ_JOINT, slide[k], err, errsz);
        if (j < 0) return -1;
        pl->slide_dof[k] = m->jnt_dofadr[j];
    }
    return 0;
}

/* Order after the rods and arms: the screw shaft from P4 (on the shaft's
 * joint frame) to E (on its lower end), radius that of the screw leg, then
 * the platform's edges B_i B_i+1 (radius 0.01, as in the MJCF). */
void lindy_plant_delta_capsules(lindy_plant_t *pl)
{
    const lindy_plant_geom_t *g = &pl->g;
    const int end = mj_name2id(pl->m, mjOBJ_BODY, "shaft_end");
    lindy_plant_add_capsule(pl, pl->shaft_body, g->screw.base, end, g->e, g->screw.radius);
    for (int i = 0; i < g->nrss; i++)
        lindy_plant_add_capsule(pl, pl->bar_body[0], g->b[i], pl->bar_body[0], g->b[(i + 1) % g->nrss], 0.01);
}

/* The friction of the screw leg's prismatic joint, (2.57) as the core's IDM
 * writes it on d4-dot: F = -(f_v d-dot + f_c d-dot / sqrt(d-dot^2 + band^2)).
 * d4 is the sum of the two telescoping slides, so d4-dot is the sum of their
 * rates. With telescope_b = r telescope_a (r = (1 - c) / c, the MJCF's
 * joint equality) F does the virtual work F (1 + r) on telescope_a and none
 * on telescope_b, so it is applied there whole: on telescope_b's near
 * massless joint frame, a force would pass through the soft closure at E
 * as a loop error of a millimetre. */
void lindy_plant_delta_slide_friction(lindy_plant_t *pl)
{
    const mjData *d = pl->d;
    const lindy_plant_screw_t *s = &pl->g.screw;
    const double band = pl->g.coulomb_band, lever = 1 / s->com_frac; /* 1 + r */
    const double v = d->qvel[pl->slide_dof[0]] + d->qvel[pl->slide_dof[1]];
    const double fv = -s->slide_fv * v, fc = -s->slide_fc * v / sqrt(v * v + band * band);
    pl->wrist_viscous[pl->slide_dof[0]] += lever * fv;
    pl->d->qfrc_applied[pl->slide_dof[0]] += lever * fc;
}
