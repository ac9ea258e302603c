/* Kinematics of the kinematic elements themselves (thesis 2.6, 2.11, 2.13):
 * mass centres, rotational velocities and the kinematic coordinates
 * (Kane's partial velocities) of every element with respect to the
 * motion-basis components, Tables 2.3 and A.3-A.4. */
#include "element.h"
#include "ke_coords.h"

#include "../lindy_vec.h"

/* Any frame completing an axisymmetric element's x: its inertia does not
 * depend on the choice. */
static void perp_frame(real_t y[3], real_t z[3], const real_t x[3])
{
    int i = 0;
    for (int j = 1; j < 3; j++) if (LINDY_FABS(x[j]) < LINDY_FABS(x[i])) i = j;
    real_t e[3] = { 0, 0, 0 };
    e[i] = 1;
    lindy_copy(y, e, 3);
    lindy_v3_addscl(y, x, -lindy_v3_dot(e, x));
    lindy_v3_scl(y, y, 1 / lindy_v3_norm(y));
    lindy_v3_cross(z, x, y);
}

static void fixed_axis_frame(real_t y[3], real_t z[3], const real_t x[3], const real_t axis[3])
{
    lindy_copy(z, axis, 3);
    lindy_v3_cross(y, z, x);
}

/* Sum over the chain elements of a leg before position `upto` of d_j x_j
 * (2.68) and of its first and second derivatives (2.70), (2.74). */
static void chain_point(const lindy_model_t *m, const lindy_kin_t *k, int leg, int upto, int order, real_t p[3])
{
    lindy_zero(p, 3);
    if (order == 0) lindy_copy(p, m->p.leg[leg].base_m, 3);
    for (int c = 0; c < upto && c < m->leg_nchain[leg]; c++) {
        const lindy_ke_state_t *e = &k->ke[m->leg_ke[leg][c]];
        if (order == 0) {
            lindy_v3_addscl(p, e->x, e->d);
        } else if (order == 1) {
            lindy_v3_addscl(p, e->x, e->dd);
            lindy_v3_addscl(p, e->xd, e->d);
        } else {
            lindy_v3_addscl(p, e->x, e->ddd);
            lindy_v3_addscl(p, e->xd, 2 * e->dd);
            lindy_v3_addscl(p, e->xdd, e->d);
        }
    }
}

void lindy_ke_positions(const lindy_model_t *m, lindy_kin_t *k)
{
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        lindy_ke_state_t *e = &k->ke[i];
        switch (kd->role) {
        case LINDY_ROLE_UPPER:
        case LINDY_ROLE_LOWER:
        case LINDY_ROLE_SCREW:
        case LINDY_ROLE_SLIDER:
        case LINDY_ROLE_CYLINDER:
        case LINDY_ROLE_PISTON:
            if (kd->ref_axis) fixed_axis_frame(e->y, e->z, e->x, kd->ref);
            else perp_frame(e->y, e->z, e->x);
            lindy_copy(e->s, e->a, 3); /* (2.27) with e = 0 */
            lindy_v3_addscl(e->s, e->x, kd->com_frac * e->d + kd->com_off);
            break;
        case LINDY_ROLE_NACELLE:
            /* (2.127)-(2.128): the leg end plus a constant offset, plus the
             * part along x_b = delta x_e for the rotating central bars */
            if (kd->dir_sign != 0) lindy_v3_scl(e->x, k->xe, (real_t)kd->dir_sign);
            else lindy_copy(e->x, m->p.xe0, 3);
            fixed_axis_frame(e->y, e->z, e->x, kd->ref);
            chain_point(m, k, kd->leg, LINDY_MAX_CHAIN, 0, e->a);
            lindy_v3_add(e->a, e->a, kd->start);
            e->d = kd->length;
            lindy_copy(e->s, e->a, 3);
            if (kd->dir_sign != 0) lindy_v3_addscl(e->s, e->x, kd->com_frac * kd->length);
            break;
        case LINDY_ROLE_TOOL:
            lindy_copy(e->x, k->xe, 3);
            lindy_copy(e->y, k->ye, 3);
            lindy_copy(e->z, k->ze, 3);
            lindy_copy(e->a, k->pose, 3);
            if (LINDY_FREE_ROT(m)) {
                /* a freely turning platform carries its mass centre with it: start is in its frame */
                lindy_copy(e->s, k->pose, 3);
                lindy_v3_addscl(e->s, k->xe, kd->start[0]);
                lindy_v3_addscl(e->s, k->ye, kd->start[1]);
                lindy_v3_addscl(e->s, k->ze, kd->start[2]);
                e->th = 0;
                break;
            }
            lindy_v3_add(e->s, k->pose, kd->start);
            e->th = m->p.amplification * k->pose[3];
            break;
        }
    }
}

static int add_block(lindy_ke_coords_t *kc, int comp)
{
    int b = kc->n++;
    kc->comp[b] = comp;
    lindy_zero(kc->kv[b], 9);
    lindy_zero(kc->kw[b], 9);
    return b;
}

/* Blocks contributed to an element by an element j that precedes it in the
 * chain: d_j I on x_j-dot and x_j on d_j-dot (Table 2.3 rows p, a; Table A.4). */
static void add_preceding(const lindy_ke_desc_t *jd, const lindy_ke_state_t *js, lindy_ke_coords_t *kc)
{
    if (jd->comp_x >= 0) {
        int b = add_block(kc, jd->comp_x);
        lindy_m3_eye(kc->kv[b], js->d);
    }
    if (jd->comp_d >= 0) {
        int b = add_block(kc, jd->comp_d);
        for (int r = 0; r < 3; r++) kc->kv[b][r] = js->x[r];
    }
}

/* Blocks of an element on its own motion variables: com d I and [x]x on
 * x-dot, com x on d-dot, x on theta-dot ((2.30), (2.37)). */
static void add_own(const lindy_ke_desc_t *kd, const lindy_ke_state_t *e, real_t arm, lindy_ke_coords_t *kc)
{
    if (kd->comp_x >= 0) {
        int b = add_block(kc, kd->comp_x);
        lindy_m3_eye(kc->kv[b], arm);
        lindy_m3_skew(kc->kw[b], e->x);
    }
    if (kd->comp_d >= 0) {
        int b = add_block(kc, kd->comp_d);
        for (int r = 0; r < 3; r++) kc->kv[b][r] = kd->com_frac * e->x[r];
    }
    if (kd->comp_th >= 0) {
        int b = add_block(kc, kd->comp_th);
        for (int r = 0; r < 3; r++) kc->kw[b][r] = e->x[r];
    }
}

void lindy_ke_coordinates(const lindy_model_t *m, const lindy_kin_t *k, int i, lindy_ke_coords_t *kc)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    const lindy_ke_state_t *e = &k->ke[i];
    kc->n = 0;
    if (kd->role == LINDY_ROLE_TOOL && LINDY_FREE_ROT(m)) {
        /* S-dot = E-dot + omega x (S - E), and omega itself: the twist's component (3.36) */
        int b = add_block(kc, m->comp_pos);
        lindy_m3_eye(kc->kv[b], 1);
        b = add_block(kc, m->comp_xe);
        real_t r[3];
        lindy_v3_sub(r, e->s, k->pose);
        lindy_m3_skew(kc->kv[b], r);
        for (int j = 0; j < 9; j++) kc->kv[b][j] = -kc->kv[b][j];
        lindy_m3_eye(kc->kw[b], 1);
        return;
    }
    if (kd->role == LINDY_ROLE_TOOL) {
        /* S-dot = E-dot; omega = kappa x_e x x_e-dot = kappa theta-dot z_e */
        int b = add_block(kc, m->comp_pos);
        lindy_m3_eye(kc->kv[b], 1);
        b = add_block(kc, m->comp_xe);
        lindy_m3_skew(kc->kw[b], k->xe);
        for (int r = 0; r < 9; r++) kc->kw[b][r] *= m->p.amplification;
        return;
    }
    int leg = kd->leg;
    int upto = kd->role == LINDY_ROLE_NACELLE ? m->leg_nchain[leg] : kd->chain_pos;
    for (int c = 0; c < upto; c++) {
        int j = m->leg_ke[leg][c];
        add_preceding(&m->ke[j], &k->ke[j], kc);
    }
    add_own(kd, e, kd->com_frac * e->d + kd->com_off, kc);
}

const lindy_real_t *lindy_actuator_axis(const lindy_model_t *m, const lindy_kin_t *k, int i)
{
    return m->p.leg[i].type == LINDY_LEG_RSS ? m->p.leg[i].axis : k->ke[m->act_ke[i]].x;
}

static void set_rates(const lindy_model_t *m, lindy_kin_t *k, int order)
{
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        lindy_ke_state_t *e = &k->ke[i];
        real_t *xv = order == 1 ? e->xd : e->xdd;
        real_t *dv = order == 1 ? &e->dd : &e->ddd;
        real_t *tv = order == 1 ? &e->thd : &e->thdd;
        if (kd->role == LINDY_ROLE_TOOL && LINDY_FREE_ROT(m)) {
            /* x_e-dot = omega x x_e, x_e-ddot = omega-dot x x_e + omega x x_e-dot; no spin of its own */
            lindy_v3_cross(xv, k->pose6_d + 3, e->x);
            if (order == 2) {
                lindy_v3_cross(xv, k->pose6_dd + 3, e->x);
                lindy_v3_addcross(xv, k->pose6_d + 3, e->xd);
            }
            *tv = 0;
            *dv = 0;
            continue;
        }
        if (kd->role == LINDY_ROLE_TOOL) {
            lindy_copy(xv, (order == 1 ? k->pose6_d : k->pose6_dd) + 3, 3);
            *tv = m->p.amplification * (order == 1 ? k->pose_d[3] : k->pose_dd[3]);
            *dv = 0;
            continue;
        }
        if (kd->comp_x >= 0) lindy_copy(xv, order == 1 ? k->comp[kd->comp_x].u : k->comp[kd->comp_x].ud, 3);
        else lindy_zero(xv, 3);
        *dv = kd->comp_d >= 0 ? (order == 1 ? k->comp[kd->comp_d].u[0] : k->comp[kd->comp_d].ud[0]) : 0;
        *tv = kd->comp_th >= 0 ? (order == 1 ? k->comp[kd->comp_th].u[0] : k->comp[kd->comp_th].ud[0]) : 0;
    }
}

/* Input-point derivative of element i: the chain sum (2.70)/(2.74), the leg
 * end for nacelle elements, E for the tool. */
static void input_rate(const lindy_model_t *m, const lindy_kin_t *k, int i, int order, real_t r[3])
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    if (kd->role == LINDY_ROLE_TOOL) {
        lindy_copy(r, order == 1 ? k->pose_d : k->pose_dd, 3);
        return;
    }
    int upto = kd->role == LINDY_ROLE_NACELLE ? LINDY_MAX_CHAIN : kd->chain_pos;
    chain_point(m, k, kd->leg, upto, order, r);
}

void lindy_ke_velocities(const lindy_model_t *m, lindy_kin_t *k)
{
    set_rates(m, k, 1);
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        lindy_ke_state_t *e = &k->ke[i];
        input_rate(m, k, i, 1, e->sd);
        if (kd->role == LINDY_ROLE_TOOL && LINDY_FREE_ROT(m)) {
            real_t r[3];
            lindy_copy(e->w, k->pose6_d + 3, 3);
            lindy_v3_sub(r, e->s, k->pose);
            lindy_v3_addcross(e->sd, e->w, r);
            continue;
        }
        if (kd->role == LINDY_ROLE_TOOL) {
            lindy_v3_cross(e->w, e->x, e->xd);
            lindy_v3_scl(e->w, e->w, m->p.amplification);
            continue;
        }
        real_t arm = kd->role == LINDY_ROLE_NACELLE ? kd->com_frac * kd->length : kd->com_frac * e->d + kd->com_off;
        lindy_v3_addscl(e->sd, e->xd, arm); /* (2.30) */
        lindy_v3_addscl(e->sd, e->x, kd->com_frac * e->dd);
        lindy_v3_cross(e->w, e->x, e->xd); /* (2.37) */
        lindy_v3_addscl(e->w, e->x, e->thd);
    }
}

void lindy_ke_accelerations(const lindy_model_t *m, lindy_kin_t *k)
{
    set_rates(m, k, 2);
    for (int i = 0; i < m->nke; i++) {
        const lindy_ke_desc_t *kd = &m->ke[i];
        lindy_ke_state_t *e = &k->ke[i];
        input_rate(m, k, i, 2, e->sdd);
        if (kd->role == LINDY_ROLE_TOOL && LINDY_FREE_ROT(m)) {
            /* S-ddot = E-ddot + omega-dot x r + omega x (omega x r) */
            real_t r[3], wr[3];
            lindy_copy(e->wd, k->pose6_dd + 3, 3);
            lindy_v3_sub(r, e->s, k->pose);
            lindy_v3_addcross(e->sdd, e->wd, r);
            lindy_v3_cross(wr, e->w, r);
            lindy_v3_addcross(e->sdd, e->w, wr);
            continue;
        }
        if (kd->role == LINDY_ROLE_TOOL) {
            lindy_v3_cross(e->wd, e->x, e->xdd);
            lindy_v3_scl(e->wd, e->wd, m->p.amplification);
            continue;
        }
        real_t arm = kd->role == LINDY_ROLE_NACELLE ? kd->com_frac * kd->length : kd->com_frac * e->d + kd->com_off;
        /* (2.33) with the product rule of the errata: d-ddot x + 2 d-dot x-dot + d x-ddot */
        lindy_v3_addscl(e->sdd, e->xdd, arm);
        lindy_v3_addscl(e->sdd, e->xd, 2 * kd->com_frac * e->dd);
        lindy_v3_addscl(e->sdd, e->x, kd->com_frac * e->ddd);
        lindy_v3_cross(e->wd, e->x, e->xdd); /* (2.48) */
        lindy_v3_addscl(e->wd, e->x, e->thdd);
        lindy_v3_addscl(e->wd, e->xd, e->thd);
    }
}
