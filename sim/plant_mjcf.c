/* MJCF writer for the simulated Quattro mechanism, and the parts both
 * layouts share (plant_mjcf_int.h); the Delta's is plant_mjcf_delta.c, the
 * planar robots' plant_mjcf_planar.c, the Orthoglide's plant_mjcf_orthoglide.c,
 * the Gough-Stewart's plant_mjcf_gough.c.
 *
 * Tree: each motor hinge carries its upper arm, each arm the two rods of its
 * parallelogram on universal joints. The first lateral bar is a free body (its
 * orientation is held only by the legs, as on the robot); the central bar
 * [C2 C3] turns on it about z_e and carries E, the tool and, at C3, the second
 * lateral bar; the central bar [C4 C1] turns on the first lateral bar at C1.
 * Equalities close the loops: each rod's lower end on its lateral bar
 * (connect), C4 on the second lateral bar (connect), and the amplification
 * beta = kappa theta as a joint coupling of the tool to the nacelle angle.
 * Dry friction: friction loss on the motor hinges (with stiction); on the
 * passive joints the plant adds a smooth Coulomb law itself (plant.c), which
 * keeps the constraint problem small.
 */
#include "plant_mjcf.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "plant_mjcf_int.h"

void lindy_mjcf_printf(lindy_mjcf_buf_t *s, const char *fmt, ...)
{
    if (s->oom) return;
    for (;;) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(s->buf + s->len, s->cap - s->len, fmt, ap);
        va_end(ap);
        if (n < 0) {
            s->oom = 1;
            return;
        }
        if ((size_t)n < s->cap - s->len) {
            s->len += (size_t)n;
            return;
        }
        size_t ncap = s->cap * 2 + (size_t)n + 1;
        char *nb = realloc(s->buf, ncap);
        if (!nb) {
            s->oom = 1;
            return;
        }
        s->buf = nb;
        s->cap = ncap;
    }
}

void lindy_mjcf_rel(double r[3], const double a[3], const double b[3]) { for (int i = 0; i < 3; i++) r[i] = a[i] - b[i]; }

/* <inertial> of a body whose frame origin is at `origin` (world, home). */
void lindy_mjcf_inertial(lindy_mjcf_buf_t *s, const lindy_plant_body_t *b, const double origin[3])
{
    double p[3];
    lindy_mjcf_rel(p, b->com, origin);
    lindy_mjcf_printf(s, "<inertial pos=\"" V3 "\" mass=\"%.17g\" fullinertia=\"%.17g %.17g %.17g %.17g %.17g %.17g\"/>\n",
              A3(p), b->mass, b->inertia[0], b->inertia[1], b->inertia[2], b->inertia[3], b->inertia[4],
              b->inertia[5]);
}

void lindy_mjcf_capsule(lindy_mjcf_buf_t *s, const double a[3], const double b[3], const double origin[3], double radius)
{
    double pa[3], pb[3];
    lindy_mjcf_rel(pa, a, origin);
    lindy_mjcf_rel(pb, b, origin);
    lindy_mjcf_printf(s, "<geom type=\"capsule\" fromto=\"" V3 " " V3 "\" size=\"%.17g\"/>\n", A3(pa), A3(pb), radius);
}

void lindy_mjcf_leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i)
{
    const double *p = g->base[i];
    double elbow[3], arm_tip[3];
    for (int k = 0; k < 3; k++) elbow[k] = 0.5 * (g->rod[i][0].upper[k] + g->rod[i][1].upper[k]);
    memcpy(arm_tip, elbow, sizeof arm_tip);
    lindy_mjcf_printf(s, "<body name=\"arm%d\" pos=\"" V3 "\">\n", i, A3(p));
    lindy_mjcf_printf(s,
              "<joint name=\"q%d\" type=\"hinge\" axis=\"" V3 "\" ref=\"%.17g\" armature=\"%.17g\" "
              "damping=\"%.17g\" frictionloss=\"%.17g\"/>\n",
              i, A3(g->axis[i]), g->q_home[i], g->armature[i], g->motor_fv[i], g->motor_fc[i]);
    lindy_mjcf_inertial(s, &g->arm[i], p);
    lindy_mjcf_capsule(s, p, arm_tip, p, 0.02);
    for (int r = 0; r < LINDY_PLANT_RODS; r++) {
        const lindy_plant_rod_t *rod = &g->rod[i][r];
        double o[3];
        lindy_mjcf_rel(o, rod->upper, p);
        lindy_mjcf_printf(s, "<body name=\"rod%d_%d\" pos=\"" V3 "\">\n", i, r, A3(o));
        /* A universal joint: the rod's spin about its own axis is a null
         * motion of the parallelogram (internal mobility, thesis 2.5.2), so it
         * is left out rather than simulated as a free, nearly massless DOF. */
        double u[3], a1[3], a2[3], d = 0, n = 0;
        for (int k = 0; k < 3; k++) u[k] = (rod->lower[k] - rod->upper[k]) / rod->length;
        for (int k = 0; k < 3; k++) d += g->axis[i][k] * u[k];
        for (int k = 0; k < 3; k++) a1[k] = g->axis[i][k] - d * u[k], n += a1[k] * a1[k];
        for (int k = 0; k < 3; k++) a1[k] /= sqrt(n);
        a2[0] = u[1] * a1[2] - u[2] * a1[1];
        a2[1] = u[2] * a1[0] - u[0] * a1[2];
        a2[2] = u[0] * a1[1] - u[1] * a1[0];
        for (int h = 0; h < 2; h++)
            lindy_mjcf_printf(s, "<joint name=\"elbow%d_%d_%c\" type=\"hinge\" axis=\"" V3 "\" damping=\"%.17g\"/>\n", i, r,
                      h ? 'b' : 'a', A3(h ? a2 : a1), g->elbow_fv[i]);
        lindy_mjcf_inertial(s, &rod->body, rod->upper);
        lindy_mjcf_capsule(s, rod->upper, rod->lower, rod->upper, rod->radius);
        lindy_mjcf_printf(s, "</body>\n");
    }
    lindy_mjcf_printf(s, "</body>\n");
}

static void hinge_z(lindy_mjcf_buf_t *s, const char *name, double fv)
{
    lindy_mjcf_printf(s, "<joint name=\"%s\" type=\"hinge\" axis=\"0 0 1\" damping=\"%.17g\"/>\n", name, fv);
}

static void nacelle(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const double *o1 = g->lat1.com;
    double r[3];
    lindy_mjcf_printf(s, "<body name=\"lat1\" pos=\"" V3 "\">\n<freejoint name=\"nacelle\"/>\n", A3(o1));
    lindy_mjcf_inertial(s, &g->lat1, o1);
    lindy_mjcf_capsule(s, g->c[0], g->c[1], o1, 0.01);
    lindy_mjcf_rel(r, g->c[1], o1);
    lindy_mjcf_printf(s, "<body name=\"cen23\" pos=\"" V3 "\">\n", A3(r));
    hinge_z(s, "theta", g->pivot_fv);
    lindy_mjcf_inertial(s, &g->cen23, g->c[1]);
    lindy_mjcf_capsule(s, g->c[1], g->c[2], g->c[1], 0.01);
    lindy_mjcf_rel(r, g->e, g->c[1]);
    lindy_mjcf_printf(s, "<site name=\"tcp\" pos=\"" V3 "\" size=\"0.005\"/>\n", A3(r));
    lindy_mjcf_printf(s, "<body name=\"tool\" pos=\"" V3 "\">\n", A3(r));
    lindy_mjcf_printf(s, "<joint name=\"beta\" type=\"hinge\" axis=\"0 0 1\"/>\n");
    lindy_mjcf_inertial(s, &g->tool, g->e);
    lindy_mjcf_printf(s, "<geom type=\"cylinder\" pos=\"0 0 -0.02\" size=\"0.02 0.02\"/>\n</body>\n");
    lindy_mjcf_rel(r, g->c[2], g->c[1]);
    lindy_mjcf_printf(s, "<body name=\"lat2\" pos=\"" V3 "\">\n", A3(r));
    hinge_z(s, "c3", g->pivot_fv);
    lindy_mjcf_inertial(s, &g->lat2, g->c[2]);
    lindy_mjcf_capsule(s, g->c[2], g->c[3], g->c[2], 0.01);
    lindy_mjcf_printf(s, "</body>\n</body>\n");
    lindy_mjcf_rel(r, g->c[0], o1);
    lindy_mjcf_printf(s, "<body name=\"cen41\" pos=\"" V3 "\">\n", A3(r));
    /* [C4 C1] has one hinge in the tree, so it carries both of its pivots' friction */
    hinge_z(s, "c1", 2 * g->pivot_fv);
    lindy_mjcf_inertial(s, &g->cen41, g->c[0]);
    lindy_mjcf_capsule(s, g->c[0], g->c[3], g->c[0], 0.01);
    lindy_mjcf_printf(s, "</body>\n</body>\n");
}

void lindy_mjcf_soft(char *buf, size_t n, const lindy_plant_mjcf_opts_t *o)
{
    snprintf(buf, n, "solref=\"%.17g 1\" solimp=\"%.17g %.17g 0.001\"", o->loop_tc_s, o->loop_dmin, o->loop_dmax);
}

void lindy_mjcf_wrist(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i, int r, const char *body2, const char *soft)
{
    const lindy_plant_rod_t *rod = &g->rod[i][r];
    double a[3];
    lindy_mjcf_rel(a, rod->lower, rod->upper);
    lindy_mjcf_printf(s, "<connect name=\"wrist%d_%d\" body1=\"rod%d_%d\" body2=\"%s\" anchor=\"" V3 "\" %s/>\n", i, r, i, r,
                      body2, A3(a), soft);
}

static void equalities(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    char soft[160];
    lindy_mjcf_soft(soft, sizeof soft, o);
    lindy_mjcf_printf(s, "<equality>\n");
    /* legs 1, 2 end on the first lateral bar, legs 3, 4 on the second */
    for (int i = 0; i < g->nleg; i++)
        for (int r = 0; r < LINDY_PLANT_RODS; r++) lindy_mjcf_wrist(s, g, i, r, i < 2 ? "lat1" : "lat2", soft);
    double a[3];
    lindy_mjcf_rel(a, g->c[3], g->c[0]);
    lindy_mjcf_printf(s, "<connect name=\"c4\" body1=\"cen41\" body2=\"lat2\" anchor=\"" V3 "\" %s/>\n", A3(a), soft);
    /* beta = kappa theta: the tool turns by (kappa - 1) theta on the bar that turns by theta */
    lindy_mjcf_printf(s, "<joint name=\"amplifier\" joint1=\"beta\" joint2=\"theta\" polycoef=\"0 %.17g 0 0 0\" %s/>\n",
                      g->kappa - 1, soft);
    lindy_mjcf_printf(s, "</equality>\n");
}

int lindy_mjcf_open(lindy_mjcf_buf_t *s, const char *model, const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    s->buf = malloc(65536);
    s->len = 0;
    s->cap = 65536;
    s->oom = 0;
    if (!s->buf) return -1;
    lindy_mjcf_printf(s, "<mujoco model=\"%s\">\n<compiler angle=\"radian\" autolimits=\"true\"/>\n", model);
    lindy_mjcf_printf(s,
                      "<option timestep=\"%.17g\" integrator=\"Euler\" solver=\"Newton\" jacobian=\"dense\" "
                      "iterations=\"50\" tolerance=\"1e-6\" gravity=\"" V3 "\">\n<flag contact=\"disable\"/>\n</option>\n",
                      o->dt_s, A3(g->gravity));
    lindy_mjcf_printf(s, "<size njmax=\"256\" nconmax=\"16\"/>\n");
    lindy_mjcf_printf(s, "<default><geom contype=\"0\" conaffinity=\"0\" rgba=\"0.2 0.2 0.2 1\"/></default>\n");
    lindy_mjcf_printf(s, "<worldbody>\n");
    return 0;
}

char *lindy_mjcf_close(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    lindy_mjcf_printf(s, "<actuator>\n");
    for (int i = 0; i < g->nleg; i++) lindy_mjcf_printf(s, "<motor name=\"m%d\" joint=\"q%d\" gear=\"1\"/>\n", i, i);
    lindy_mjcf_printf(s, "</actuator>\n</mujoco>\n");
    if (s->oom) {
        free(s->buf);
        return NULL;
    }
    return s->buf;
}

char *lindy_plant_mjcf(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    if (g->layout == LINDY_PLANT_DELTA) return lindy_mjcf_delta(g, o);
    if (g->layout == LINDY_PLANT_PLANAR) return lindy_mjcf_planar(g, o);
    if (g->layout == LINDY_PLANT_ORTHOGLIDE) return lindy_mjcf_orthoglide(g, o);
    if (g->layout == LINDY_PLANT_GOUGH) return lindy_mjcf_gough(g, o);
    lindy_mjcf_buf_t s;
    if (lindy_mjcf_open(&s, "lindy-quattro", g, o) != 0) return NULL;
    for (int i = 0; i < g->nleg; i++) lindy_mjcf_leg(&s, g, i);
    nacelle(&s, g);
    lindy_mjcf_printf(&s, "</worldbody>\n");
    equalities(&s, g, o);
    return lindy_mjcf_close(&s, g);
}
