/* MJCF writer for the planar layout (plant_geom_planar.c): the 3-RRR
 * (thesis A.3) and the five-bar (2BB, Fig. 2.6).
 *
 * Tree: each leg's motor hinge q<i> about its axis (along z_o) carries the
 * upper bar arm<i>, the elbow hinge elbow<i>_0_a about the same axis the
 * lower bar rod<i>_0. The platform "tool" is one body at E on two slides in
 * the x-y plane ("px", "py") and, on the 3-RRR, a hinge "theta" about z_e:
 * the mechanism is planar in MuJoCo itself, so gravity along -z_o does no
 * work on any joint and no constraint carries it (the core drops the z row
 * of (2.174) through its pose_mask; the plant has no z dof at all).
 * Closures: each lower bar's end on the platform at B_i (connect). A
 * connect's z row has a zero Jacobian here (nothing moves along z); its
 * force is zero and the reference least squares drops it as rank deficient.
 * Friction: the motor hinges as on the Quattro (damping, friction loss),
 * the elbow hinges' viscous part as damping (on the relative rate, as the
 * core's (2.162)); the Coulomb parts and the wrists are applied by the
 * plant (plant.c); the platform's joints have none.
 */
#include <string.h>

#include "plant_mjcf_int.h"

static void leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i)
{
    const double *p = g->base[i];
    const lindy_plant_rod_t *rod = &g->rod[i][0];
    double o[3];
    lindy_mjcf_printf(s, "<body name=\"arm%d\" pos=\"" V3 "\">\n", i, A3(p));
    lindy_mjcf_printf(s,
                      "<joint name=\"q%d\" type=\"hinge\" axis=\"" V3 "\" ref=\"%.17g\" armature=\"%.17g\" "
                      "damping=\"%.17g\" frictionloss=\"%.17g\"/>\n",
                      i, A3(g->axis[i]), g->q_home[i], g->armature[i], g->motor_fv[i], g->motor_fc[i]);
    lindy_mjcf_inertial(s, &g->arm[i], p);
    lindy_mjcf_capsule(s, p, rod->upper, p, 0.02);
    lindy_mjcf_rel(o, rod->upper, p);
    lindy_mjcf_printf(s, "<body name=\"rod%d_0\" pos=\"" V3 "\">\n", i, A3(o));
    lindy_mjcf_printf(s, "<joint name=\"elbow%d_0_a\" type=\"hinge\" axis=\"" V3 "\" damping=\"%.17g\"/>\n", i,
                      A3(g->axis[i]), g->elbow_fv[i]);
    lindy_mjcf_inertial(s, &rod->body, rod->upper);
    lindy_mjcf_capsule(s, rod->upper, rod->lower, rod->upper, rod->radius);
    lindy_mjcf_printf(s, "</body>\n</body>\n");
}

static void platform(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const double *e = g->e;
    lindy_mjcf_printf(s, "<body name=\"tool\" pos=\"" V3 "\">\n", A3(e));
    lindy_mjcf_printf(s, "<joint name=\"px\" type=\"slide\" axis=\"1 0 0\"/>\n");
    lindy_mjcf_printf(s, "<joint name=\"py\" type=\"slide\" axis=\"0 1 0\"/>\n");
    if (g->turns) lindy_mjcf_printf(s, "<joint name=\"theta\" type=\"hinge\" axis=\"0 0 1\"/>\n");
    lindy_mjcf_inertial(s, &g->tool, e);
    if (g->nrss >= 3)
        for (int i = 0; i < g->nrss; i++) lindy_mjcf_capsule(s, g->b[i], g->b[(i + 1) % g->nrss], e, 0.01);
    lindy_mjcf_printf(s, "<site name=\"tcp\" pos=\"0 0 0\" size=\"0.005\"/>\n</body>\n");
}

char *lindy_mjcf_planar(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    lindy_mjcf_buf_t s;
    char soft[160];
    if (lindy_mjcf_open(&s, g->turns ? "lindy-three-rrr" : "lindy-five-bar", g, o) != 0) return NULL;
    for (int i = 0; i < g->nrss; i++) leg(&s, g, i);
    platform(&s, g);
    lindy_mjcf_printf(&s, "</worldbody>\n");
    lindy_mjcf_soft(soft, sizeof soft, o);
    lindy_mjcf_printf(&s, "<equality>\n");
    for (int i = 0; i < g->nrss; i++) lindy_mjcf_wrist(&s, g, i, 0, "tool", soft);
    lindy_mjcf_printf(&s, "</equality>\n");
    return lindy_mjcf_close(&s, g);
}
