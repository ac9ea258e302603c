/* The parts of the plant (plant_int.h) of the robots whose legs all end on
 * the platform, the tool body: the 3-RRR (thesis A.3) and the five-bar
 * (2BB), planar (plant_mjcf_planar.c writes them), the Orthoglide (A.4,
 * plant_mjcf_orthoglide.c) and the Gough-Stewart (A.1, plant_mjcf_gough.c);
 * and the elbow point all layouts share. */
#include <string.h>

#include "plant_int.h"

void lindy_plant_elbow(const lindy_plant_geom_t *g, int i, double elbow[3])
{
    /* a Gough-Stewart leg's "arm" is its cylinder, which ends beyond the piston's inner end */
    if (g->layout == LINDY_PLANT_GOUGH) {
        memcpy(elbow, g->tube_end[i], 3 * sizeof elbow[0]);
        return;
    }
    for (int k = 0; k < 3; k++)
        elbow[k] = g->rods == 1 ? g->rod[i][0].upper[k] : 0.5 * (g->rod[i][0].upper[k] + g->rod[i][1].upper[k]);
}

int lindy_plant_platform_index(lindy_plant_t *pl)
{
    /* every bar ends on the platform, which carries E and turns by theta (3-RRR) */
    pl->nbar = 1;
    pl->bar_body[0] = pl->bar_body[1] = pl->tool_body;
    for (int i = 0; i < pl->g.nrss; i++) pl->leg_bar[i] = 0;
    pl->theta_body = pl->tool_body;
    return 0;
}

/* After the bars and arms: the platform's edges B_i B_i+1 (radius 0.01, as
 * in the MJCF) of the 3-RRR, the Orthoglide and the Gough-Stewart; the five-bar's bars meet at
 * E, which has none. */
void lindy_plant_platform_capsules(lindy_plant_t *pl)
{
    const lindy_plant_geom_t *g = &pl->g;
    if (g->nrss < 3) return;
    for (int i = 0; i < g->nrss; i++)
        lindy_plant_add_capsule(pl, pl->tool_body, g->b[i], pl->tool_body, g->b[(i + 1) % g->nrss], 0.01);
}

/* The platform body's frame is the base frame at home (plant_mjcf_gough.c
 * writes it without a rotation), so its xmat is R, row-major with the
 * columns x_e, y_e, z_e, the core's form. The velocities come from
 * mj_objectVelocity in world axes rather than from the free joint's qvel,
 * whose angular part MuJoCo gives in the body's own frame; MuJoCo's spatial
 * angular acceleration is the classical one, omega-dot. */
void lindy_plant_free_pose(const lindy_plant_t *pl, lindy_plant_state_t *s, const double v[6], const double a[6])
{
    const mjtNum *R = pl->d->xmat + 9 * pl->tool_body;
    for (int k = 0; k < 9; k++) s->rot[k] = R[k];
    for (int k = 0; k < 3; k++) {
        s->twist[k] = s->pose_d[k];
        s->twist[3 + k] = v[k];
        s->twist_d[k] = s->pose_dd[k];
        s->twist_d[3 + k] = a[k];
    }
}
