/* MJCF writer for the simulated Delta (thesis A.2).
 *
 * Tree: each RSS leg as on the Quattro (motor hinge, arm, two rods on
 * universal joints). The platform is a free body at E carrying the summed
 * nacelle elements; its orientation is held only by the parallelograms, as
 * on the robot. The tool turns on it about z_e (hinge "tool").
 *
 * Screw leg [P4 E]: at P4 the motor hinge q<n> about z_e, then the upper
 * universal joint (hinge u_a fixed in the motor's output, hinge u_b fixed in
 * the shaft), all three in the body "shaft". The screw element of (A.44) is
 * a body of constant central inertia whose mass centre stays at com_frac d4
 * from P4 while d4 varies: two slides along the shaft, "telescope_a" from
 * P4 to the element and "telescope_b" from it to E, held in the ratio
 * (1 - com_frac) / com_frac by a joint equality. That is the thesis's
 * element exactly (its kinetic energy M |S-dot|^2 / 2 + w^T I w / 2 with S
 * at com_frac d4 and w the shaft's), which one rigid telescoping tube on
 * one slide is not: its mass centre would not follow d4.
 *
 * Closures: each rod's lower end on the platform (connect); the shaft's end
 * on the platform at E (connect: the lower universal joint's centre); and
 * the tool's angle equal to the motor's, tool = q<n> (joint equality). The
 * last one stands for the lower universal joint: two universal joints in
 * phase between parallel axes (motor axis z_e, tool axis z_e, the platform
 * only translates) transmit the angle exactly, so theta = q4 (A.71) is the
 * mechanism's own relation, and one scalar row replaces the two hinges and
 * the three rotational rows a weld would need. The shaft's spin follows q4
 * through the upper universal joint, as on the robot.
 *
 * The shaft's lower end carries half of the platform's mass as a point
 * mass at E (the platform keeps the rest, plant_geom_delta.c): both move
 * with E, so the dynamics are the same, and the closure at E acts between
 * two bodies of comparable mass. MuJoCo softens a connect by the mean of
 * its bodies' inverse masses; on a near massless end, moving along the
 * shaft on its slide, the closure would yield by a millimetre sideways.
 * MuJoCo refuses moving bodies without mass, so the upper joint frame
 * "shaft" (at the fixed point P4) carries 1e-6 kg, 1e-12 kg m^2, which the
 * reference torques see and the core's model does not.
 *
 * Friction: motor hinges as on the Quattro (damping, friction loss); the
 * rods' joints and the telescoping are applied by the plant (plant.c); the
 * universal joints and the tool hinge have none, as in the core's model.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "plant_mjcf_int.h"

#define JOINT_FRAME_MASS "<inertial pos=\"0 0 0\" mass=\"1e-6\" diaginertia=\"1e-12 1e-12 1e-12\"/>\n"

/* The upper universal joint's axes: u_a normal to the motor axis and to the
 * shaft at home, u_b normal to the shaft and to u_a. */
static void cardan_axes(const double axis[3], const double x[3], double ua[3], double ub[3])
{
    double n = 0;
    ua[0] = axis[1] * x[2] - axis[2] * x[1];
    ua[1] = axis[2] * x[0] - axis[0] * x[2];
    ua[2] = axis[0] * x[1] - axis[1] * x[0];
    for (int k = 0; k < 3; k++) n += ua[k] * ua[k];
    if (n < 1e-12) {
        /* the shaft along the motor axis: any normal of it */
        int i = 0;
        for (int j = 1; j < 3; j++) if (fabs(x[j]) < fabs(x[i])) i = j;
        double e[3] = { 0, 0, 0 }, d;
        e[i] = 1;
        d = e[0] * x[0] + e[1] * x[1] + e[2] * x[2];
        n = 0;
        for (int k = 0; k < 3; k++) ua[k] = e[k] - d * x[k], n += ua[k] * ua[k];
    }
    for (int k = 0; k < 3; k++) ua[k] /= sqrt(n);
    ub[0] = x[1] * ua[2] - x[2] * ua[1];
    ub[1] = x[2] * ua[0] - x[0] * ua[2];
    ub[2] = x[0] * ua[1] - x[1] * ua[0];
}

static void platform(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const double *e = g->e;
    const int sl = g->nrss;
    lindy_mjcf_printf(s, "<body name=\"platform\" pos=\"" V3 "\">\n<freejoint name=\"platform\"/>\n", A3(e));
    lindy_mjcf_inertial(s, &g->platform, e);
    for (int i = 0; i < g->nrss; i++) lindy_mjcf_capsule(s, g->b[i], g->b[(i + 1) % g->nrss], e, 0.01);
    lindy_mjcf_printf(s, "<site name=\"tcp\" pos=\"0 0 0\" size=\"0.005\"/>\n");
    lindy_mjcf_printf(s, "<body name=\"tool\" pos=\"0 0 0\">\n");
    lindy_mjcf_printf(s, "<joint name=\"tool\" type=\"hinge\" axis=\"" V3 "\"/>\n", A3(g->axis[sl]));
    lindy_mjcf_inertial(s, &g->tool, e);
    lindy_mjcf_printf(s, "<geom type=\"cylinder\" pos=\"0 0 -0.02\" size=\"0.02 0.02\"/>\n</body>\n</body>\n");
}

static void screw_leg(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g)
{
    const lindy_plant_screw_t *sc = &g->screw;
    const int sl = g->nrss;
    const double *x = sc->dir, c = sc->com_frac, d = sc->length;
    double ua[3], ub[3], end[3];
    cardan_axes(g->axis[sl], x, ua, ub);
    for (int k = 0; k < 3; k++) end[k] = sc->base[k] + d * x[k];
    lindy_mjcf_printf(s, "<body name=\"shaft\" pos=\"" V3 "\">\n", A3(sc->base));
    lindy_mjcf_printf(s,
                      "<joint name=\"q%d\" type=\"hinge\" axis=\"" V3 "\" ref=\"%.17g\" armature=\"%.17g\" "
                      "damping=\"%.17g\" frictionloss=\"%.17g\"/>\n",
                      sl, A3(g->axis[sl]), g->q_home[sl], g->armature[sl], g->motor_fv[sl], g->motor_fc[sl]);
    lindy_mjcf_printf(s, "<joint name=\"u_a\" type=\"hinge\" axis=\"" V3 "\"/>\n", A3(ua));
    lindy_mjcf_printf(s, "<joint name=\"u_b\" type=\"hinge\" axis=\"" V3 "\"/>\n", A3(ub));
    lindy_mjcf_printf(s, JOINT_FRAME_MASS);
    lindy_mjcf_printf(s, "<body name=\"screw\" pos=\"%.17g %.17g %.17g\">\n", c * d * x[0], c * d * x[1], c * d * x[2]);
    lindy_mjcf_printf(s, "<joint name=\"telescope_a\" type=\"slide\" axis=\"" V3 "\"/>\n", A3(x));
    lindy_mjcf_inertial(s, &sc->body, sc->body.com);
    lindy_mjcf_capsule(s, sc->base, end, sc->body.com, sc->radius);
    const double e = (1 - c) * d;
    lindy_mjcf_printf(s, "<body name=\"shaft_end\" pos=\"%.17g %.17g %.17g\">\n", e * x[0], e * x[1], e * x[2]);
    lindy_mjcf_printf(s, "<joint name=\"telescope_b\" type=\"slide\" axis=\"" V3 "\"/>\n", A3(x));
    lindy_mjcf_printf(s, "<inertial pos=\"0 0 0\" mass=\"%.17g\" diaginertia=\"1e-12 1e-12 1e-12\"/>\n", sc->end_mass);
    lindy_mjcf_printf(s, "</body>\n</body>\n</body>\n");
}

static void equalities(lindy_mjcf_buf_t *s, const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    char soft[160];
    const double c = g->screw.com_frac;
    lindy_mjcf_soft(soft, sizeof soft, o);
    lindy_mjcf_printf(s, "<equality>\n");
    for (int i = 0; i < g->nrss; i++)
        for (int r = 0; r < LINDY_PLANT_RODS; r++) lindy_mjcf_wrist(s, g, i, r, "platform", soft);
    lindy_mjcf_printf(s, "<connect name=\"screw_end\" body1=\"shaft_end\" body2=\"platform\" anchor=\"0 0 0\" %s/>\n",
                      soft);
    /* the element stays at com_frac d4: telescope_b = (1 - c) / c telescope_a */
    lindy_mjcf_printf(s,
                      "<joint name=\"telescope\" joint1=\"telescope_b\" joint2=\"telescope_a\" "
                      "polycoef=\"0 %.17g 0 0 0\" %s/>\n",
                      (1 - c) / c, soft);
    lindy_mjcf_printf(s, "<joint name=\"tool_drive\" joint1=\"tool\" joint2=\"q%d\" polycoef=\"0 1 0 0 0\" %s/>\n",
                      g->nrss, soft);
    lindy_mjcf_printf(s, "</equality>\n");
}

char *lindy_mjcf_delta(const lindy_plant_geom_t *g, const lindy_plant_mjcf_opts_t *o)
{
    lindy_mjcf_buf_t s;
    if (lindy_mjcf_open(&s, "lindy-delta", g, o) != 0) return NULL;
    for (int i = 0; i < g->nrss; i++) lindy_mjcf_leg(&s, g, i);
    platform(&s, g);
    screw_leg(&s, g);
    lindy_mjcf_printf(&s, "</worldbody>\n");
    equalities(&s, g, o);
    return lindy_mjcf_close(&s, g);
}
