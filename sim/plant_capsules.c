/* The bodies the plant camera sees, as capsules (plant.h, lindy_plant_capsules): each
 * stored once in its body's frame at qpos0, and exported through the kinematics of the
 * current qpos on a private mjData, so that the state and the last sample are untouched. */
#include <stdio.h>

#include <mujoco/mujoco.h>

#include "plant_int.h"

void lindy_plant_add_capsule(lindy_plant_t *pl, int ba, const double a[3], int bb, const double b[3], double radius)
{
    const mjData *d = pl->d;
    int n = pl->ncap++;
    for (int e = 0; e < 2; e++) {
        const int body = e ? bb : ba;
        const mjtNum *x = d->xpos + 3 * body, *R = d->xmat + 9 * body;
        const double *p = e ? b : a;
        double v[3] = { p[0] - x[0], p[1] - x[1], p[2] - x[2] };
        for (int i = 0; i < 3; i++) pl->cap_local[n][e][i] = R[i] * v[0] + R[3 + i] * v[1] + R[6 + i] * v[2];
        pl->cap_body[n][e] = body;
    }
    pl->cap_radius[n] = radius;
}

static void add_capsule(lindy_plant_t *pl, int body, const double a[3], const double b[3], double radius)
{
    lindy_plant_add_capsule(pl, body, a, body, b, radius);
}

/* The geometry is known in world coordinates at qpos0 (plant_geom.h), where
 * the kinematics of the creation-time evaluation hold: each capsule is
 * stored in its body's frame once, so exporting is a rigid transform. */
int lindy_plant_index_capsules(lindy_plant_t *pl, char *err, int errsz)
{
    const lindy_plant_geom_t *g = &pl->g;
    int lat2 = mj_name2id(pl->m, mjOBJ_BODY, "lat2"), cen41 = mj_name2id(pl->m, mjOBJ_BODY, "cen41");
    if (g->layout == LINDY_PLANT_QUATTRO && (lat2 < 0 || cen41 < 0))
        return snprintf(err, (size_t)errsz, "plant model lacks the nacelle bars"), -1;
    pl->ncap = 0;
    for (int i = 0; i < g->nrss; i++)
        for (int r = 0; r < g->rods; r++)
            add_capsule(pl, pl->rod_body[i][r], g->rod[i][r].upper, g->rod[i][r].lower, g->rod[i][r].radius);
    for (int i = 0; i < g->nrss; i++) {
        double elbow[3];
        lindy_plant_elbow(g, i, elbow);
        add_capsule(pl, pl->arm_body[i], g->base[i], elbow, 0.02);
    }
    if (g->layout == LINDY_PLANT_DELTA) {
        lindy_plant_delta_capsules(pl);
    } else if (g->layout == LINDY_PLANT_PLANAR || g->layout == LINDY_PLANT_ORTHOGLIDE || g->layout == LINDY_PLANT_GOUGH) {
        lindy_plant_platform_capsules(pl);
    } else {
        add_capsule(pl, pl->bar_body[0], g->c[0], g->c[1], 0.01);
        add_capsule(pl, pl->theta_body, g->c[1], g->c[2], 0.01);
        add_capsule(pl, lat2, g->c[2], g->c[3], 0.01);
        add_capsule(pl, cen41, g->c[0], g->c[3], 0.01);
    }
    pl->dk = mj_makeData(pl->m);
    if (!pl->dk) return snprintf(err, (size_t)errsz, "out of memory"), -1;
    return 0;
}

int lindy_plant_capsules(lindy_plant_t *pl, lindy_plant_capsule_t *out, int cap)
{
    if (!pl || !out || cap < pl->ncap) return -1;
    mjData *k = pl->dk;
    mju_copy(k->qpos, pl->d->qpos, pl->m->nq);
    mj_kinematics(pl->m, k);
    for (int n = 0; n < pl->ncap; n++) {
        double *dst[2] = { out[n].p0, out[n].p1 };
        for (int e = 0; e < 2; e++) {
            const mjtNum *x = k->xpos + 3 * pl->cap_body[n][e], *R = k->xmat + 9 * pl->cap_body[n][e];
            lindy_plant_rotate(dst[e], R, pl->cap_local[n][e]);
            for (int i = 0; i < 3; i++) dst[e][i] += x[i];
        }
        out[n].radius = pl->cap_radius[n];
    }
    return pl->ncap;
}
