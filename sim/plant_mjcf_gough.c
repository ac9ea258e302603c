/* MJCF writer for the simulated Gough-Stewart (thesis A.1,
 * plant_geom_gough.c).
 *
 * Tree: each leg's cylinder "arm<i>" on a ball joint at A_i (frictionless:
 * plant_geom_gough.c), carrying its piston "rod<i>_0" on the actuated slide
 * joint q<i> along the leg axis (ref the leg length at home, so qpos is the
 * core's q = |B_i - A_i|, in m; its armature is the rotor and ball screw
 * seen on the leg, kg, (2.157)). The platform "tool" is a free body at E
 * carrying the tool element, held only by the six legs. Closures: each
 * piston's outer end on the platform at B_i (connect), the ball joint there.
 * The actuator m<i> is a force on its slide (gear 1: N), so the reference
 * effort of a leg, from the generic least squares, is a force in N.
 * Friction: the actuator's viscous and dry friction as damping and friction
 * loss on the slide, as on the Orthoglide.
 */
#include "plant_mjcf_int.h"

/* The cylinder's capsule radius, as the other plants' arms. */
#define TUBE_RADIUS 0.02

static void leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, int i)
{
    const double *a = g->base[i];
    const lindy_plant_rod_t *rod = &g->rod[i][0];
    double o[3];
    lindy_mjcf_printf(s, "<body name=\"arm%d\" pos=\"" V3 "\">\n", i, A3(a));
    lindy_mjcf_printf(s, "<joint name=\"a%d\" type=\"ball\"/>\n", i);
    lindy_mjcf_inertial(s, &g->arm[i], a);
    lindy_mjcf_capsule(s, a, g->tube_end[i], a, TUBE_RADIUS);
    lindy_mjcf_rel(o, rod->upper, a);
    lindy_mjcf_printf(s, "<body name=\"rod%d_0\" pos=\"" V3 "\">\n", i, A3(o));
    lindy_mjcf_printf(s,
                      "<joint name=\"q%d\" type=\"slide\" axis=\"" V3 "\" ref=\"%.17g\" armature=\"%.17g\" "
                      "damping=\"%.17g\" frictionloss=\"%.17g\"/>\n",
                      i, A3(g->axis[i]), g->q_home[i], g->armature[i], g->motor_fv[i], g->motor_fc[i]);
    lindy_mjcf_inertial(s, &rod->body, rod->upper);
    lindy_mjcf_capsule(s, rod->upper, rod->lower, rod->upper, rod->radius);
    lindy_mjcf_printf(s, "</body>\n</body>\n");
}

static void platform(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const double *e = g->e;
    lindy_mjcf_printf(s, "<body name=\"tool\" pos=\"" V3 "\">\n<freejoint name=\"platform\"/>\n", A3(e));
    lindy_mjcf_inertial(s, &g->tool, e);
    for (int i = 0; i < g->nleg; i++) lindy_mjcf_capsule(s, g->b[i], g->b[(i + 1) % g->nleg], e, 0.01);
    lindy_mjcf_printf(s, "<site name=\"tcp\" pos=\"0 0 0\" size=\"0.005\"/>\n</body>\n");
}

char *lindy_mjcf_gough(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    lindy_mjcf_buf_t s;
    char soft[160];
    if (lindy_mjcf_open(&s, "lindy-gough-stewart", g, o) != 0) return NULL;
    for (int i = 0; i < g->nleg; i++) leg(&s, g, i);
    platform(&s, g);
    lindy_mjcf_printf(&s, "</worldbody>\n");
    lindy_mjcf_soft(soft, sizeof soft, o);
    lindy_mjcf_printf(&s, "<equality>\n");
    for (int i = 0; i < g->nleg; i++) lindy_mjcf_wrist(&s, g, i, 0, "tool", soft);
    lindy_mjcf_printf(&s, "</equality>\n");
    return lindy_mjcf_close(&s, g);
}
