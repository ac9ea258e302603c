/* Resolution of the simulated mechanism from a parameter set and seeded
 * perturbations (see plant_geom.h): the legs and the Quattro's nacelle here,
 * the Delta's platform and screw leg in plant_geom_delta.c, the planar
 * platform in plant_geom_planar.c, the Gough-Stewart in plant_geom_gough.c. */
#include "plant_geom.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "kin/kin.h"
#include "plant_geom_int.h"
#include "robot/model.h"

/* xorshift64*: the same seed gives the same mechanism on every machine */
double lindy_pg_rng_unit(lindy_pg_rng_t *r)
{
    r->s ^= r->s >> 12;
    r->s ^= r->s << 25;
    r->s ^= r->s >> 27;
    uint64_t v = r->s * 2685821657736338717ull;
    return 2.0 * ((double)(v >> 11) * (1.0 / 9007199254740992.0)) - 1.0; /* [-1, 1) */
}

static void add3(double r[3], const double a[3], const double b[3]) { for (int i = 0; i < 3; i++) r[i] = a[i] + b[i]; }
static void sub3(double r[3], const double a[3], const double b[3]) { for (int i = 0; i < 3; i++) r[i] = a[i] - b[i]; }
static void addscl3(double r[3], const double a[3], double s) { for (int i = 0; i < 3; i++) r[i] += a[i] * s; }
static double norm3(const double a[3]) { return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }
static void cpy3(double r[3], const lindy_real_t a[3]) { for (int i = 0; i < 3; i++) r[i] = (double)a[i]; }

/* Inertia sum_k I_k e_k e_k^T about the mass centre for the orthonormal frame (x, y, z). */
static void frame_inertia(double out[6], const double ik[3], const double x[3], const double y[3], const double z[3])
{
    const double *ax[3] = { x, y, z };
    double m[3][3] = { { 0 } };
    for (int k = 0; k < 3; k++)
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) m[r][c] += ik[k] * ax[k][r] * ax[k][c];
    out[0] = m[0][0], out[1] = m[1][1], out[2] = m[2][2];
    out[3] = m[0][1], out[4] = m[0][2], out[5] = m[1][2];
}

void lindy_pg_complete_frame(const double x[3], double y[3], double z[3])
{
    double e[3] = { 0, 0, 0 };
    int i = 0;
    for (int j = 1; j < 3; j++) if (fabs(x[j]) < fabs(x[i])) i = j;
    e[i] = 1;
    double d = x[0] * e[0] + x[1] * e[1] + x[2] * e[2];
    for (int k = 0; k < 3; k++) y[k] = e[k] - d * x[k];
    double n = norm3(y);
    for (int k = 0; k < 3; k++) y[k] /= n;
    z[0] = x[1] * y[2] - x[2] * y[1];
    z[1] = x[2] * y[0] - x[0] * y[2];
    z[2] = x[0] * y[1] - x[1] * y[0];
}

double lindy_pg_scale(lindy_pg_rng_t *r, double frac) { return 1.0 + frac * lindy_pg_rng_unit(r); }

void lindy_pg_body_from(lindy_plant_body_t *b, double mass, const double com[3], const double ik[3], const double x[3],
                      const double y[3], const double z[3], double s)
{
    double sk[3] = { ik[0] * s, ik[1] * s, ik[2] * s };
    b->mass = mass * s;
    memcpy(b->com, com, sizeof b->com);
    frame_inertia(b->inertia, sk, x, y, z);
}


/* Thin-walled tube of mass m, radius r, length l along x: axial m r^2, transverse m (r^2/2 + l^2/12). */
void lindy_pg_rod_body(lindy_plant_rod_t *rod, double mass, double s)
{
    double x[3], y[3], z[3], com[3];
    sub3(x, rod->lower, rod->upper);
    rod->length = norm3(x);
    for (int k = 0; k < 3; k++) x[k] /= rod->length;
    lindy_pg_complete_frame(x, y, z);
    double r = rod->radius, l = rod->length;
    double ik[3] = { mass * r * r, mass * (r * r / 2 + l * l / 12), mass * (r * r / 2 + l * l / 12) };
    memcpy(com, rod->upper, sizeof com);
    addscl3(com, x, l / 2);
    lindy_pg_body_from(&rod->body, mass, com, ik, x, y, z, s);
}

/* A bar element (thesis (2.20)) from upper to lower: its mass centre at
 * com_frac of its length, its central moments about (x along the bar, y,
 * z) from the parameter set (Iy = Iz, so y and z may be any normals). */
void lindy_pg_bar_body(lindy_plant_rod_t *rod, const lindy_body_params_t *b, double s)
{
    double x[3], y[3], z[3], com[3], ik[3];
    sub3(x, rod->lower, rod->upper);
    rod->length = norm3(x);
    for (int k = 0; k < 3; k++) x[k] /= rod->length;
    lindy_pg_complete_frame(x, y, z);
    memcpy(com, rod->upper, sizeof com);
    addscl3(com, x, (double)b->com_frac * rod->length);
    cpy3(ik, b->inertia_kgm2);
    lindy_pg_body_from(&rod->body, (double)b->mass_kg, com, ik, x, y, z, s);
}

int lindy_pg_fail(char *err, int errsz, const char *msg)
{
    if (err && errsz > 0) snprintf(err, (size_t)errsz, "%s", msg);
    return -1;
}

static void legs(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                 lindy_pg_rng_t *rng)
{
    for (int i = 0; i < g->nrss; i++) {
        const lindy_leg_params_t *l = &m->p.leg[i];
        const lindy_ke_state_t *up = &k->ke[m->leg_ke[i][0]];
        double xp[3], yp[3], zp[3], com[3], elbow[3], bpt[3];
        cpy3(xp, up->x), cpy3(yp, up->y), cpy3(zp, up->z);
        cpy3(g->base[i], l->base_m);
        cpy3(g->axis[i], l->axis);
        g->q_home[i] = k->q[i];
        g->armature[i] = m->act_inertia[i];
        g->motor_fv[i] = l->act.friction.viscous * lindy_pg_scale(rng, n->friction_frac);
        g->motor_fc[i] = l->act.friction.coulomb * lindy_pg_scale(rng, n->friction_frac);
        /* each rod carries its share of the leg's joint friction: half of a parallelogram's */
        const double share = 1.0 / g->rods;
        g->elbow_fv[i] = share * l->elbow.viscous * lindy_pg_scale(rng, n->friction_frac);
        g->elbow_fc[i] = share * l->elbow.coulomb * lindy_pg_scale(rng, n->friction_frac);
        g->wrist_fv[i] = share * l->wrist.viscous * lindy_pg_scale(rng, n->friction_frac);
        g->wrist_fc[i] = share * l->wrist.coulomb * lindy_pg_scale(rng, n->friction_frac);
        memcpy(com, g->base[i], sizeof com);
        addscl3(com, xp, l->upper.com_frac * l->upper_len_m);
        double ik[3] = { l->upper.inertia_kgm2[0], l->upper.inertia_kgm2[1], l->upper.inertia_kgm2[2] };
        lindy_pg_body_from(&g->arm[i], l->upper.mass_kg, com, ik, xp, yp, zp, lindy_pg_scale(rng, n->mass_frac));
        cpy3(elbow, k->ke[m->leg_ke[i][1]].a);
        cpy3(bpt, k->b[i]);
        memcpy(g->b[i], bpt, sizeof g->b[i]);
        /* a planar leg's joint centres move in its plane only */
        const int ndim = g->layout == LINDY_PLANT_PLANAR ? 2 : 3;
        for (int s = 0; s < g->rods; s++) {
            lindy_plant_rod_t *rod = &g->rod[i][s];
            double off = g->rods == 1 ? 0.0 : (s == 0 ? 0.5 : -0.5) * l->rod_spacing_m;
            memcpy(rod->upper, elbow, sizeof rod->upper);
            memcpy(rod->lower, bpt, sizeof rod->lower);
            addscl3(rod->upper, g->axis[i], off);
            addscl3(rod->lower, g->axis[i], off);
            for (int c = 0; c < ndim; c++) {
                rod->upper[c] += n->geometry_m * lindy_pg_rng_unit(rng);
                rod->lower[c] += n->geometry_m * lindy_pg_rng_unit(rng);
            }
            rod->radius = l->rod_radius_m + n->rod_radius_m * lindy_pg_rng_unit(rng);
            if (g->rods == 1)
                lindy_pg_bar_body(rod, &l->lower, lindy_pg_scale(rng, n->mass_frac));
            else
                lindy_pg_rod_body(rod, 0.5 * l->lower.mass_kg, lindy_pg_scale(rng, n->mass_frac));
        }
    }
}

/* The tool with its payload on its axis: masses add, the mass centre moves
 * along z_e. Needs g->e and g->xe. */
void lindy_pg_tool(lindy_plant_geom_t *g, const lindy_robot_params_t *p, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng)
{
    double z0[3] = { 0, 0, 1 }, ye[3], com[3], ik[3];
    ye[0] = -g->xe[1], ye[1] = g->xe[0], ye[2] = 0;
    double st = lindy_pg_scale(rng, n->mass_frac), mt = p->tool.mass_kg * st, mp = n->payload_kg, tc[3];
    cpy3(tc, p->tool_com_m);
    add3(com, g->e, tc);
    if (mt + mp > 0) com[2] += mp * n->payload_com_z / (mt + mp);
    for (int c = 0; c < 3; c++) ik[c] = p->tool.inertia_kgm2[c];
    lindy_pg_body_from(&g->tool, p->tool.mass_kg, com, ik, g->xe, ye, z0, st);
    g->tool.mass += mp;
    g->tool.inertia[2] += n->payload_izz;
}

/* Nacelle of thesis Fig. 2.8 as laid out in params_quattro.c: nacelle
 * elements 0 and 2 are the lateral bars (translating), 1 is [C2 C3] with
 * x_b = -x_e, 3 is [C4 C1] with x_b = +x_e. */
static int nacelle(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                   lindy_pg_rng_t *rng, char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    if (p->nnacelle != 4 || p->nacelle[0].dir_sign != 0 || p->nacelle[2].dir_sign != 0 || p->nacelle[1].dir_sign != -1 ||
        p->nacelle[3].dir_sign != 1)
        return lindy_pg_fail(err, errsz, "the plant models the Quattro nacelle only (two lateral, two central bars)");
    int base = m->nke - 1 - p->nnacelle; /* nacelle elements follow the legs, the tool is last */
    const lindy_ke_state_t *b1 = &k->ke[base + 0], *b2 = &k->ke[base + 1], *b3 = &k->ke[base + 2], *b4 = &k->ke[base + 3];
    cpy3(g->xe, k->xe);
    cpy3(g->e, k->pose);
    cpy3(g->c[1], b2->a); /* C2 */
    cpy3(g->c[3], b4->a); /* C4 */
    memcpy(g->c[2], g->c[1], sizeof g->c[2]);
    addscl3(g->c[2], g->xe, -p->nacelle[1].length_m); /* C3 = C2 - h x_e */
    memcpy(g->c[0], g->c[3], sizeof g->c[0]);
    addscl3(g->c[0], g->xe, p->nacelle[3].length_m); /* C1 = C4 + h x_e */
    double x0[3] = { 1, 0, 0 }, y0[3] = { 0, 1, 0 }, z0[3] = { 0, 0, 1 }, ye[3], com[3], ik[3];
    ye[0] = -g->xe[1], ye[1] = g->xe[0], ye[2] = 0;
    const lindy_nacelle_params_t *nl = &p->nacelle[0];
    for (int c = 0; c < 3; c++) ik[c] = nl->body.inertia_kgm2[c];
    cpy3(com, b1->s);
    lindy_pg_body_from(&g->lat1, nl->body.mass_kg, com, ik, x0, y0, z0, lindy_pg_scale(rng, n->mass_frac));
    cpy3(com, b3->s);
    lindy_pg_body_from(&g->lat2, p->nacelle[2].body.mass_kg, com, ik, x0, y0, z0, lindy_pg_scale(rng, n->mass_frac));
    const lindy_nacelle_params_t *nc = &p->nacelle[1];
    for (int c = 0; c < 3; c++) ik[c] = nc->body.inertia_kgm2[c];
    cpy3(com, b2->s);
    lindy_pg_body_from(&g->cen23, nc->body.mass_kg, com, ik, g->xe, ye, z0, lindy_pg_scale(rng, n->mass_frac));
    cpy3(com, b4->s);
    lindy_pg_body_from(&g->cen41, p->nacelle[3].body.mass_kg, com, ik, g->xe, ye, z0, lindy_pg_scale(rng, n->mass_frac));
    lindy_pg_tool(g, p, n, rng);
    g->kappa = p->amplification;
    g->pivot_fv = 0.5 * nc->joint.viscous * lindy_pg_scale(rng, n->friction_frac);
    g->pivot_fc = 0.5 * nc->joint.coulomb * lindy_pg_scale(rng, n->friction_frac);
    return 0;
}

/* The Gough-Stewart: a free rotation, so its home is [E, R = I] (the model
 * requires R = I at home) through the se3 IKM, which lindy_kin_ikm refuses. */
static int gough(lindy_plant_geom_t *g, const lindy_model_t *m, lindy_kin_t *k, const lindy_plant_noise_t *n,
                 char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    const lindy_real_t e[3] = { p->home[0], p->home[1], p->home[2] }, rot[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    int krc = lindy_kin_ikm_se3(m, e, rot, k);
    if (krc != LINDY_OK) {
        if (err) snprintf(err, (size_t)errsz, "home pose: IKM failed (%s)", lindy_status_name(krc));
        return -1;
    }
    memset(g, 0, sizeof *g);
    g->layout = LINDY_PLANT_GOUGH;
    g->nleg = g->nrss = m->nleg;
    g->rods = 1;
    cpy3(g->gravity, p->gravity);
    g->coulomb_band = p->coulomb_band_radps;
    lindy_pg_rng_t rng = { n->seed ? n->seed : 0x9E3779B97F4A7C15ull };
    return lindy_pg_gough(g, m, k, n, &rng, err, errsz);
}

int lindy_plant_geom_build(lindy_plant_geom_t *g, const lindy_robot_params_t *p, const lindy_plant_noise_t *noise,
                           char *err, int errsz)
{
    static const lindy_plant_noise_t none;
    const lindy_plant_noise_t *n = noise ? noise : &none;
    if (!(n->geometry_m >= 0 && n->mass_frac >= 0 && n->mass_frac < 1 && n->friction_frac >= 0 &&
          n->friction_frac < 1 && n->rod_radius_m >= 0 && n->payload_kg >= 0 && n->payload_izz >= 0 &&
          isfinite(n->payload_com_z)))
        return lindy_pg_fail(err, errsz, "noise: amplitudes must be >= 0 (fractions < 1) and finite");
    lindy_model_t *m = malloc(sizeof *m);
    lindy_kin_t *k = malloc(sizeof *k);
    int rc = -1;
    if (!m || !k) {
        lindy_pg_fail(err, errsz, "out of memory");
        goto out;
    }
    lindy_model_err_t me;
    if (lindy_model_init(m, p, &me) != LINDY_OK) {
        if (err) snprintf(err, (size_t)errsz, "parameter set rejected: %s", me.what);
        goto out;
    }
    if (LINDY_FREE_ROT(m)) {
        rc = gough(g, m, k, n, err, errsz);
        goto out;
    }
    int nrss = 0;
    while (nrss < m->nleg && p->leg[nrss].type == LINDY_LEG_RSS) nrss++;
    const int delta = nrss == m->nleg - 1 && p->leg[nrss].type == LINDY_LEG_SCREW;
    int nprism = 0;
    while (nprism < m->nleg && p->leg[nprism].type == LINDY_LEG_PRISM) nprism++;
    const int ortho = nprism == m->nleg;
    /* a robot that moves in the x-y plane only (pose_mask without z): the planar layout */
    const int planar = !delta && nrss == m->nleg && !(p->pose_mask & 0x4u);
    if (nrss != m->nleg && !delta && !ortho) {
        lindy_pg_fail(err, errsz,
                      "the plant models R-(S-S)2 legs, optionally followed by one screw leg (Delta), or prismatic "
                      "legs (Orthoglide) only");
        goto out;
    }
    if (ortho && m->nleg != 3) {
        lindy_pg_fail(err, errsz, "the Orthoglide plant needs three prismatic legs");
        goto out;
    }
    if ((delta && nrss < 3) || (!delta && !planar && !ortho && nrss != 4)) {
        lindy_pg_fail(err, errsz, delta ? "the Delta plant needs at least three R-(S-S)2 legs"
                               : "the Quattro plant needs four R-(S-S)2 legs");
        goto out;
    }
    int krc = lindy_kin_ikm(m, p->home, k);
    if (krc != LINDY_OK) {
        if (err) snprintf(err, (size_t)errsz, "home pose: IKM failed (%s)", lindy_status_name(krc));
        goto out;
    }
    memset(g, 0, sizeof *g);
    g->layout = delta    ? LINDY_PLANT_DELTA
                : planar ? LINDY_PLANT_PLANAR
                : ortho  ? LINDY_PLANT_ORTHOGLIDE
                         : LINDY_PLANT_QUATTRO;
    g->nleg = m->nleg;
    g->nrss = ortho ? m->nleg : nrss;
    g->rods = planar ? 1 : LINDY_PLANT_RODS;
    if (planar && lindy_pg_planar_check(m, err, errsz) != 0) goto out;
    cpy3(g->gravity, p->gravity);
    g->coulomb_band = p->coulomb_band_radps;
    lindy_pg_rng_t rng = { n->seed ? n->seed : 0x9E3779B97F4A7C15ull };
    if (ortho) {
        rc = lindy_pg_orthoglide(g, m, k, n, &rng, err, errsz);
        goto out;
    }
    legs(g, m, k, n, &rng);
    rc = delta    ? lindy_pg_delta(g, m, k, n, &rng, err, errsz)
         : planar ? lindy_pg_planar(g, m, k, n, &rng)
                  : nacelle(g, m, k, n, &rng, err, errsz);
out:
    free(m);
    free(k);
    return rc;
}
