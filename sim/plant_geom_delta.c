/* The Delta's platform, screw leg and tool (thesis A.2), resolved from the
 * parameter set at the home pose after its RSS legs (plant_geom.c).
 *
 * Platform: the nacelle elements of a Delta are virtual translating parts
 * of one rigid platform (2.9.1, (A.43)), so the plant simulates a single
 * body carrying their summed mass properties. Screw leg [P4 E]: the element
 * of (A.44), mass centre at com_frac d4 from P4, its central inertia
 * constant. The tool turns with the screw, theta4 = theta (A.71), kappa 1.
 */
#include <math.h>
#include <string.h>

#include "plant_geom_int.h"

static void cpy3(double r[3], const lindy_real_t a[3]) { for (int i = 0; i < 3; i++) r[i] = (double)a[i]; }
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* What the Delta plant relies on, checked once: anything else would need a
 * different closure than plant_mjcf_delta.c writes. */
static int check_layout(const lindy_model_t *m, int sl, char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    for (int j = 0; j < p->nnacelle; j++)
        if (p->nacelle[j].dir_sign != 0)
            return lindy_pg_fail(err, errsz, "the Delta plant models translating nacelle elements only");
    if (p->amplification != 1)
        return lindy_pg_fail(err, errsz, "the Delta plant needs kappa = 1 (the screw turns the tool, A.71)");
    const lindy_leg_params_t *l = &p->leg[sl];
    double ax[3], ze[3];
    cpy3(ax, l->axis);
    cpy3(ze, p->ze);
    /* the motor and the tool turn about parallel axes, so the shaft's two
     * universal joints in phase transmit the angle exactly (theta = q4) */
    if (!(dot3(ax, ze) > 1 - 1e-9))
        return lindy_pg_fail(err, errsz, "the Delta plant needs the screw motor axis equal to z_e");
    if (!(l->upper.com_frac > 0 && l->upper.com_frac < 1))
        return lindy_pg_fail(err, errsz,
                             "the Delta plant needs the screw element's mass centre inside it (0 < com_frac < 1)");
    return 0;
}

static void screw_leg(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, int sl,
                      const lindy_plant_noise_t *n, lindy_pg_rng_t *rng)
{
    const lindy_leg_params_t *l = &m->p.leg[sl];
    const lindy_ke_state_t *e = &k->ke[m->leg_ke[sl][0]];
    lindy_plant_screw_t *s = &g->screw;
    cpy3(g->base[sl], l->base_m);
    cpy3(g->axis[sl], l->axis);
    g->q_home[sl] = k->q[sl];
    g->armature[sl] = m->act_inertia[sl];
    g->motor_fv[sl] = l->act.friction.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->motor_fc[sl] = l->act.friction.coulomb * lindy_pg_scale(rng, n->friction_frac);
    cpy3(s->base, l->base_m);
    cpy3(s->dir, e->x);
    s->length = (double)e->d;
    s->com_frac = l->upper.com_frac;
    s->radius = l->rod_radius_m;
    s->slide_fv = l->slide.viscous * lindy_pg_scale(rng, n->friction_frac);
    s->slide_fc = l->slide.coulomb * lindy_pg_scale(rng, n->friction_frac);
    double y[3], z[3], com[3], ik[3];
    lindy_pg_complete_frame(s->dir, y, z);
    for (int c = 0; c < 3; c++) com[c] = s->base[c] + s->dir[c] * s->com_frac * s->length;
    cpy3(ik, l->upper.inertia_kgm2);
    lindy_pg_body_from(&s->body, l->upper.mass_kg, com, ik, s->dir, y, z, lindy_pg_scale(rng, n->mass_frac));
}

/* Half of the platform's mass moves to the shaft's lower end as a point
 * mass at E (plant_mjcf_delta.c explains why). That end only translates
 * with E, as the platform does, so the sum keeps the platform's mass, mass
 * centre and inertia: the remainder's mass centre and inertia are what is
 * left once the point mass is taken out (parallel axes). */
static void split_platform(lindy_plant_geom_t *g)
{
    lindy_plant_body_t *b = &g->platform;
    const double mt = b->mass, me = 0.5 * mt, mr = mt - me;
    double c[3], dr[3], de[3];
    memcpy(c, b->com, sizeof c);
    for (int r = 0; r < 3; r++) {
        b->com[r] = (mt * c[r] - me * g->e[r]) / mr;
        dr[r] = b->com[r] - c[r];
        de[r] = g->e[r] - c[r];
    }
    const double nr = dot3(dr, dr), ne = dot3(de, de);
    b->inertia[0] -= mr * (nr - dr[0] * dr[0]) + me * (ne - de[0] * de[0]);
    b->inertia[1] -= mr * (nr - dr[1] * dr[1]) + me * (ne - de[1] * de[1]);
    b->inertia[2] -= mr * (nr - dr[2] * dr[2]) + me * (ne - de[2] * de[2]);
    b->inertia[3] += mr * dr[0] * dr[1] + me * de[0] * de[1];
    b->inertia[4] += mr * dr[0] * dr[2] + me * de[0] * de[2];
    b->inertia[5] += mr * dr[1] * dr[2] + me * de[1] * de[2];
    b->mass = mr;
    g->screw.end_mass = me;
}

/* The nacelle elements summed into one body: masses add, the inertias move
 * to the common mass centre by parallel axes (they all sit at E in
 * params_delta.c, where that is a plain sum). */
static void platform(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                     lindy_pg_rng_t *rng)
{
    const lindy_robot_params_t *p = &m->p;
    const int base = m->nke - 1 - p->nnacelle; /* nacelle elements follow the legs, the tool is last */
    lindy_plant_body_t part[LINDY_MAX_NACELLE], *b = &g->platform;
    double mass = 0, com[3] = { 0, 0, 0 };
    for (int j = 0; j < p->nnacelle; j++) {
        const lindy_ke_state_t *e = &k->ke[base + j];
        double x[3], y[3], z[3], c[3], ik[3];
        cpy3(x, e->x), cpy3(y, e->y), cpy3(z, e->z), cpy3(c, e->s);
        cpy3(ik, p->nacelle[j].body.inertia_kgm2);
        lindy_pg_body_from(&part[j], p->nacelle[j].body.mass_kg, c, ik, x, y, z, 1.0);
        mass += part[j].mass;
        for (int r = 0; r < 3; r++) com[r] += part[j].mass * c[r];
    }
    const double s = lindy_pg_scale(rng, n->mass_frac);
    memset(b, 0, sizeof *b);
    for (int r = 0; r < 3; r++) b->com[r] = mass > 0 ? com[r] / mass : g->e[r];
    for (int j = 0; j < p->nnacelle; j++) {
        double d[3], mj = part[j].mass;
        for (int r = 0; r < 3; r++) d[r] = part[j].com[r] - b->com[r];
        const double dd = dot3(d, d);
        b->inertia[0] += part[j].inertia[0] + mj * (dd - d[0] * d[0]);
        b->inertia[1] += part[j].inertia[1] + mj * (dd - d[1] * d[1]);
        b->inertia[2] += part[j].inertia[2] + mj * (dd - d[2] * d[2]);
        b->inertia[3] += part[j].inertia[3] - mj * d[0] * d[1];
        b->inertia[4] += part[j].inertia[4] - mj * d[0] * d[2];
        b->inertia[5] += part[j].inertia[5] - mj * d[1] * d[2];
    }
    b->mass = mass * s;
    for (int r = 0; r < 6; r++) b->inertia[r] *= s;
    split_platform(g);
}

int lindy_pg_delta(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng, char *err, int errsz)
{
    const int sl = g->nrss;
    if (check_layout(m, sl, err, errsz) != 0) return -1;
    cpy3(g->xe, k->xe);
    cpy3(g->e, k->pose);
    screw_leg(g, m, k, sl, n, rng);
    platform(g, m, k, n, rng);
    lindy_pg_tool(g, &m->p, n, rng);
    g->kappa = m->p.amplification;
    return 0;
}
