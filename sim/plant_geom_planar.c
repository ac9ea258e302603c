/* The planar layout's platform (plant_geom.h): the 3-RRR of thesis A.3 and
 * the five-bar (2BB) of chapter 2, resolved from the parameter set at the
 * home pose after their legs (plant_geom.c).
 *
 * The core describes these robots with R-(S-S)2 legs of one rod whose ball
 * joints, confined to the base's x-y plane by the pose_mask, act as pins
 * (A.3.2: the bars turn about z only). The plant builds the mechanism as it
 * is: every joint a hinge about z_e = z_o, the platform on two slides in the
 * plane and, for the 3-RRR, a hinge about z_e. The platform is the tool
 * element at E (A.3.2 splits it into virtual bars [B_i E] whose sum is the
 * same rigid body; the five-bar's is the holder at E, Fig. 2.6), with the
 * payload folded in.
 */
#include <math.h>

#include "plant_geom_int.h"

static double dot3(const lindy_real_t a[3], const lindy_real_t b[3])
{
    return (double)(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

int lindy_pg_planar_check(const lindy_model_t *m, char *err, int errsz)
{
    const lindy_robot_params_t *p = &m->p;
    static const lindy_real_t z0[3] = { 0, 0, 1 };
    const unsigned mask = p->pose_mask;
    if (mask != 0x3u && mask != 0xBu)
        return lindy_pg_fail(err, errsz, "the planar plant needs pose_mask x, y (five-bar) or x, y, theta (3-RRR)");
    if (p->nnacelle != 0)
        return lindy_pg_fail(err, errsz, "the planar plant models a platform without nacelle elements");
    if (!(dot3(p->ze, z0) > 1 - 1e-9)) return lindy_pg_fail(err, errsz, "the planar plant needs z_e = z_o");
    if (p->amplification != 1)
        return lindy_pg_fail(err, errsz, "the planar plant needs kappa = 1 (the platform is the tool)");
    /* gravity normal to the plane does no work there: the structure carries it */
    if (p->gravity[0] != 0 || p->gravity[1] != 0)
        return lindy_pg_fail(err, errsz, "the planar plant needs gravity along z_o, normal to its plane");
    for (int i = 0; i < p->nleg; i++) {
        const lindy_leg_params_t *l = &p->leg[i];
        if (l->rod_spacing_m != 0)
            return lindy_pg_fail(err, errsz, "the planar plant needs legs of one rod (rod_spacing 0)");
        if (!(fabs(dot3(l->axis, z0)) > 1 - 1e-9))
            return lindy_pg_fail(err, errsz, "the planar plant needs every motor axis along z_o");
        if (l->base_m[2] != p->leg[0].base_m[2] || l->attach_fix_m[2] != 0)
            return lindy_pg_fail(err, errsz, "the planar plant needs the legs' joints in one plane");
        if (!(mask & 0x8u) && (l->attach_rot_m[0] != 0 || l->attach_rot_m[1] != 0))
            return lindy_pg_fail(err, errsz,
                                 "the planar plant: a platform that does not turn carries no turning joints");
    }
    return 0;
}

int lindy_pg_planar(lindy_plant_geom_t *g, const lindy_model_t *m, const lindy_kin_t *k, const lindy_plant_noise_t *n,
                    lindy_pg_rng_t *rng)
{
    for (int c = 0; c < 3; c++) g->xe[c] = (double)k->xe[c], g->e[c] = (double)k->pose[c];
    g->turns = (m->p.pose_mask & 0x8u) != 0;
    lindy_pg_tool(g, &m->p, n, rng);
    g->kappa = 1;
    return 0;
}
