/* The Gough-Stewart (thesis A.1), resolved from the parameter set at the
 * home pose [E, R = I]: six S-P-S legs, each a cylinder on a ball joint at
 * A_i and a piston that slides in it along the leg axis x_a and ends on a
 * ball joint at B_i = E + R b_i on the platform, the tool element at E.
 *
 * The core's two elements of a leg (A.19)-(A.22): the cylinder, a bar of
 * the leg's upper mass properties from A_i (its mass centre at com_frac l_c
 * from A_i), and the piston, a telescopic element of its lower ones whose
 * mass centre sits (1 - com_frac) l_p before B_i, so it moves with B_i
 * along the axis. The plant builds the piston as the one "rod" of the leg,
 * from its inner end B_i - l_p x_a to B_i (plant_geom.c's bar element: its
 * mass centre lands at the same point), and the cylinder as the leg's
 * "arm". The leg's spin about its own axis, left out of the core's state
 * (A.4), is a free dof of the plant's ball joint: with axisymmetric bodies
 * and no friction nothing drives it, so it stays at rest.
 */
#include <math.h>
#include <string.h>

#include "plant_geom_int.h"

static void cpy3(double r[3], const lindy_real_t a[3]) { for (int i = 0; i < 3; i++) r[i] = (double)a[i]; }

/* What the MJCF of plant_mjcf_gough.c relies on. */
static int check_layout(const lindy_model_t *m, char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    if (p->nnacelle != 0)
        return lindy_pg_fail(err, errsz, "the Gough-Stewart plant models a platform without nacelle elements");
    for (int i = 0; i < m->nleg; i++) {
        const lindy_leg_params_t *l = &p->leg[i];
        /* the core leaves the spin out of the state (A.4): friction in a ball joint would drive it */
        if (l->elbow.viscous != 0 || l->elbow.coulomb != 0 || l->wrist.viscous != 0 || l->wrist.coulomb != 0 ||
            l->slide.viscous != 0 || l->slide.coulomb != 0)
            return lindy_pg_fail(err, errsz,
                                 "the Gough-Stewart plant models frictionless ball joints (the actuator's friction "
                                 "acts on q-dot)");
    }
    return 0;
}

/* Leg i: A_i and B_i (each moved by geometry_m), the cylinder from A_i, the
 * piston ending at B_i, the slide at their distance. */
static void leg(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, int i,
                const lindy_plant_noise_t *n, lindy_pg_rng_t *rng)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    double x[3], y[3], z[3], com[3], ik[3], d = 0;
    cpy3(g->base[i], l->base_m);
    cpy3(g->b[i], k->b[i]);
    for (int c = 0; c < 3; c++) {
        g->base[i][c] += n->geometry_m * lindy_pg_rng_unit(rng);
        g->b[i][c] += n->geometry_m * lindy_pg_rng_unit(rng);
    }
    for (int c = 0; c < 3; c++) x[c] = g->b[i][c] - g->base[i][c], d += x[c] * x[c];
    d = sqrt(d);
    for (int c = 0; c < 3; c++) x[c] /= d;
    lindy_pg_complete_frame(x, y, z);
    memcpy(g->axis[i], x, sizeof x);
    g->q_home[i] = d;
    g->armature[i] = (double)m->act_inertia[i]; /* rotor and screw on the leg, J N^2 in kg */
    g->motor_fv[i] = l->act.friction.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->motor_fc[i] = l->act.friction.coulomb * lindy_pg_scale(rng, n->friction_frac);
    const double lc = (double)l->upper_len_m, lp = (double)l->lower_len_m;
    for (int c = 0; c < 3; c++) {
        com[c] = g->base[i][c] + (double)l->upper.com_frac * lc * x[c];
        g->tube_end[i][c] = g->base[i][c] + lc * x[c];
    }
    cpy3(ik, l->upper.inertia_kgm2);
    lindy_pg_body_from(&g->arm[i], l->upper.mass_kg, com, ik, x, y, z, lindy_pg_scale(rng, n->mass_frac));
    lindy_plant_rod_t *rod = &g->rod[i][0];
    for (int c = 0; c < 3; c++) {
        rod->lower[c] = g->b[i][c];
        rod->upper[c] = g->b[i][c] - lp * x[c];
    }
    rod->radius = l->rod_radius_m + n->rod_radius_m * lindy_pg_rng_unit(rng);
    lindy_pg_bar_body(rod, &l->lower, lindy_pg_scale(rng, n->mass_frac));
}

int lindy_pg_gough(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng, char *err, int errsz)
{
    if (check_layout(m, err, errsz) != 0) return -1;
    for (int i = 0; i < m->nleg; i++) leg(g, m, k, i, n, rng);
    cpy3(g->xe, k->xe);
    cpy3(g->e, k->pose);
    lindy_pg_tool(g, &m->p, n, rng);
    g->kappa = 1;
    return 0;
}
