/* The Orthoglide (thesis A.4), resolved from the parameter set at the home
 * pose: three P-R-Pa-R legs, each a slider driven along the fixed axis x_pi
 * from P_i (q, the slide, A.129) and a parallelogram bar [A_i B_i] to the
 * platform's joint B_i = E + c_i, the platform being the tool element at E.
 *
 * The core models each parallelogram as one bar element (A.4.3) of the
 * leg's lower mass properties; the plant builds its two rods, rod_spacing
 * apart, each a tube of half that mass (plant_geom.c), as on the Quattro:
 * two parallel rods between two translating bodies carry the kinetic energy
 * of one bar at their middle line. The core leaves open along which normal
 * of the slide the rods lie apart; the plant takes the next leg's slide
 * axis, x_p(i+2 mod 3), for leg i (the Orthoglide's orthogonal rails give
 * three different directions, so that the three parallelograms together
 * hold every rotation of the platform: A.4.1, the platform only translates).
 */
#include <math.h>
#include <string.h>

#include "plant_geom_int.h"

static void cpy3(double r[3], const lindy_real_t a[3]) { for (int i = 0; i < 3; i++) r[i] = (double)a[i]; }
static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

/* What the closures of plant_mjcf_orthoglide.c rely on. */
static int check_layout(const lindy_model_t *m, char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    if (p->pose_mask != 0x7u)
        return lindy_pg_fail(err, errsz, "the Orthoglide plant needs pose_mask x, y, z (a translating platform)");
    if (p->nnacelle != 0)
        return lindy_pg_fail(err, errsz, "the Orthoglide plant models a platform without nacelle elements");
    for (int i = 0; i < 3; i++) {
        const lindy_leg_params_t *l = &p->leg[i];
        double u[3], w[3];
        cpy3(u, l->axis);
        cpy3(w, p->leg[(i + 2) % 3].axis);
        if (fabs(dot3(u, w)) > 1e-9)
            return lindy_pg_fail(err, errsz, "the Orthoglide plant needs its three slide axes orthogonal");
        if (!(l->rod_spacing_m > 0))
            return lindy_pg_fail(err, errsz, "the Orthoglide plant needs parallelograms (rod_spacing > 0)");
        if (l->attach_rot_m[0] != 0 || l->attach_rot_m[1] != 0)
            return lindy_pg_fail(err, errsz, "the Orthoglide plant: a translating platform carries no turning joints");
    }
    return 0;
}

/* Leg i: the slider at A_i = P_i + q x_p (its mass centre, com_frac 1, moves
 * with it), the two rods from A_i +- s/2 w to B_i +- s/2 w. The draws from
 * the seed follow legs() of plant_geom.c. */
static void leg(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, int i,
                const lindy_plant_noise_t *n, lindy_pg_rng_t *rng)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    double u[3], w[3], v[3], a[3], ik[3];
    cpy3(u, l->axis);
    cpy3(w, m->p.leg[(i + 2) % 3].axis);
    cross3(v, u, w);
    memcpy(g->axis[i], u, sizeof u);
    memcpy(g->spacing[i], w, sizeof w);
    cpy3(g->base[i], l->base_m);
    g->q_home[i] = (double)k->q[i];
    g->armature[i] = (double)m->act_inertia[i]; /* rotor and screw on the slide, kg (2.157) */
    g->motor_fv[i] = l->act.friction.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->motor_fc[i] = l->act.friction.coulomb * lindy_pg_scale(rng, n->friction_frac);
    g->elbow_fv[i] = 0.5 * l->elbow.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->elbow_fc[i] = 0.5 * l->elbow.coulomb * lindy_pg_scale(rng, n->friction_frac);
    g->wrist_fv[i] = 0.5 * l->wrist.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->wrist_fc[i] = 0.5 * l->wrist.coulomb * lindy_pg_scale(rng, n->friction_frac);
    for (int c = 0; c < 3; c++) a[c] = g->base[i][c] + g->q_home[i] * u[c];
    cpy3(ik, l->upper.inertia_kgm2);
    lindy_pg_body_from(&g->arm[i], l->upper.mass_kg, a, ik, u, w, v, lindy_pg_scale(rng, n->mass_frac));
    cpy3(g->b[i], k->b[i]);
    for (int s = 0; s < LINDY_PLANT_RODS; s++) {
        lindy_plant_rod_t *rod = &g->rod[i][s];
        const double off = (s == 0 ? 0.5 : -0.5) * l->rod_spacing_m;
        for (int c = 0; c < 3; c++) {
            rod->upper[c] = a[c] + off * w[c];
            rod->lower[c] = g->b[i][c] + off * w[c];
        }
        for (int c = 0; c < 3; c++) {
            rod->upper[c] += n->geometry_m * lindy_pg_rng_unit(rng);
            rod->lower[c] += n->geometry_m * lindy_pg_rng_unit(rng);
        }
        rod->radius = l->rod_radius_m + n->rod_radius_m * lindy_pg_rng_unit(rng);
        lindy_pg_rod_body(rod, 0.5 * l->lower.mass_kg, lindy_pg_scale(rng, n->mass_frac));
    }
}

int lindy_pg_orthoglide(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k,
                        const lindy_plant_noise_t *n, lindy_pg_rng_t *rng, char *err, int errsz)
{
    if (check_layout(m, err, errsz) != 0) return -1;
    for (int i = 0; i < 3; i++) leg(g, m, k, i, n, rng);
    cpy3(g->xe, k->xe);
    cpy3(g->e, k->pose);
    lindy_pg_tool(g, &m->p, n, rng);
    g->kappa = 1;
    return 0;
}
