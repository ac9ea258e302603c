/* MJCF writer for the simulated Orthoglide (thesis A.4,
 * plant_geom_orthoglide.c).
 *
 * Tree: each leg's slider "arm<i>" on the actuated slide joint q<i> along
 * x_pi (ref q at home, so qpos is the core's q, in m; its armature is the
 * rotor and ball screw seen on the slide, kg), carrying the parallelogram's
 * two rods on universal joints (as the Quattro's: the rods' spin is a null
 * motion). The platform "tool" is a free body at E carrying the tool
 * element: its orientation is held only by the three parallelograms, as on
 * the robot (A.4.1), so its rotation is part of what the plant checks.
 * Closures: each rod's lower end on the platform (connect). The actuator
 * m<i> is a force on its slide (gear 1: N), so the reference torque of a
 * slide, from the generic least squares, is a force in N.
 * Friction: the slides' viscous and dry friction as damping and friction
 * loss, the rods' upper joints' viscous part as damping; the Coulomb parts
 * and the platform joints are applied by the plant (plant.c).
 */
#include <math.h>

#include "plant_mjcf_int.h"

/* The universal joint of rod i_r: the first hinge along the rods' spacing
 * direction made normal to the rod, the second normal to the rod and to it. */
static void rod_hinges(const lindy_plant_geom_t *g, int i, int r, double a1[3], double a2[3])
{
    const lindy_plant_rod_t *rod = &g->rod[i][r];
    const double *w = g->spacing[i];
    double u[3], d = 0, n = 0;
    for (int k = 0; k < 3; k++) u[k] = (rod->lower[k] - rod->upper[k]) / rod->length;
    for (int k = 0; k < 3; k++) d += w[k] * u[k];
    for (int k = 0; k < 3; k++) a1[k] = w[k] - d * u[k], n += a1[k] * a1[k];
    for (int k = 0; k < 3; k++) a1[k] /= sqrt(n);
    a2[0] = u[1] * a1[2] - u[2] * a1[1];
    a2[1] = u[2] * a1[0] - u[0] * a1[2];
    a2[2] = u[0] * a1[1] - u[1] * a1[0];
}

static void leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i)
{
    const double *p = g->base[i], *u = g->axis[i];
    double a[3], o[3];
    for (int k = 0; k < 3; k++) a[k] = p[k] + g->q_home[i] * u[k];
    lindy_mjcf_printf(s, "<body name=\"arm%d\" pos=\"" V3 "\">\n", i, A3(a));
    lindy_mjcf_printf(s,
                      "<joint name=\"q%d\" type=\"slide\" axis=\"" V3 "\" ref=\"%.17g\" armature=\"%.17g\" "
                      "damping=\"%.17g\" frictionloss=\"%.17g\"/>\n",
                      i, A3(u), g->q_home[i], g->armature[i], g->motor_fv[i], g->motor_fc[i]);
    lindy_mjcf_inertial(s, &g->arm[i], a);
    lindy_mjcf_capsule(s, p, a, a, 0.02); /* the slider's rail end to its carriage, at home */
    for (int r = 0; r < LINDY_PLANT_RODS; r++) {
        const lindy_plant_rod_t *rod = &g->rod[i][r];
        double a1[3], a2[3];
        lindy_mjcf_rel(o, rod->upper, a);
        lindy_mjcf_printf(s, "<body name=\"rod%d_%d\" pos=\"" V3 "\">\n", i, r, A3(o));
        rod_hinges(g, i, r, a1, a2);
        for (int h = 0; h < 2; h++)
            lindy_mjcf_printf(s, "<joint name=\"elbow%d_%d_%c\" type=\"hinge\" axis=\"" V3 "\" damping=\"%.17g\"/>\n",
                              i, r, h ? 'b' : 'a', A3(h ? a2 : a1), g->elbow_fv[i]);
        lindy_mjcf_inertial(s, &rod->body, rod->upper);
        lindy_mjcf_capsule(s, rod->upper, rod->lower, rod->upper, rod->radius);
        lindy_mjcf_printf(s, "</body>\n");
    }
    lindy_mjcf_printf(s, "</body>\n");
}

static void platform(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const double *e = g->e;
    lindy_mjcf_printf(s, "<body name=\"tool\" pos=\"" V3 "\">\n<freejoint name=\"platform\"/>\n", A3(e));
    lindy_mjcf_inertial(s, &g->tool, e);
    for (int i = 0; i < g->nrss; i++) lindy_mjcf_capsule(s, g->b[i], g->b[(i + 1) % g->nrss], e, 0.01);
    lindy_mjcf_printf(s, "<site name=\"tcp\" pos=\"0 0 0\" size=\"0.005\"/>\n</body>\n");
}

char *lindy_mjcf_orthoglide(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    lindy_mjcf_buf_t s;
    char soft[160];
    if (lindy_mjcf_open(&s, "lindy-orthoglide", g, o) != 0) return NULL;
    for (int i = 0; i < g->nrss; i++) leg(&s, g, i);
    platform(&s, g);
    lindy_mjcf_printf(&s, "</worldbody>\n");
    lindy_mjcf_soft(soft, sizeof soft, o);
    lindy_mjcf_printf(&s, "<equality>\n");
    for (int i = 0; i < g->nrss; i++)
        for (int r = 0; r < LINDY_PLANT_RODS; r++) lindy_mjcf_wrist(&s, g, i, r, "tool", soft);
    lindy_mjcf_printf(&s, "</equality>\n");
    return lindy_mjcf_close(&s, g);
}
