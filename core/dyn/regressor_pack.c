/* The parameter vector pi of regressor.h to and from a parameter set:
 * every element's body parameters about its reference point, the friction
 * coefficients, the rotor inertias and the payload (thesis (2.173)). */
#include "regressor.h"

#include "../lindy_vec.h"
#include "regressor_int.h"

/* Distance |S - O| of element i's mass centre from its reference point O
 * along the first-moment axis (x for the bars, z_e for the tool), from the
 * model's geometry; 0 where O = S. */
static real_t com_offset(const lindy_model_t *m, int i)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    switch (kd->role) {
    case LINDY_ROLE_UPPER:
    case LINDY_ROLE_LOWER: return kd->com_frac * kd->length;
    case LINDY_ROLE_NACELLE: return kd->dir_sign != 0 ? kd->com_frac * kd->length : 0;
    case LINDY_ROLE_TOOL: return lindy_v3_dot(m->tool_com0, m->p.ze);
    case LINDY_ROLE_SCREW:
    case LINDY_ROLE_SLIDER:
    case LINDY_ROLE_CYLINDER:
    case LINDY_ROLE_PISTON: break;
    }
    return 0;
}

/* Body parameters about O from the central ones (parallel axes: the offset
 * c lies on the first-moment axis, so only the moments about the two other
 * axes grow by M c^2). */
static real_t body_value(const lindy_model_t *m, int i, lindy_par_kind_t kind)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    const int tool = kd->role == LINDY_ROLE_TOOL;
    const real_t mass = tool ? m->tool0.mass_kg : kd->mass;
    const real_t *ic = tool ? m->tool0.inertia_kgm2 : kd->inertia;
    const real_t c = com_offset(m, i), mc2 = mass * c * c;
    switch (kind) {
    case LINDY_PAR_M: return mass;
    case LINDY_PAR_MX:
    case LINDY_PAR_MZ: return mass * c;
    case LINDY_PAR_IXX: return ic[0];
    case LINDY_PAR_IYY: return ic[1] + mc2;
    case LINDY_PAR_IZZ: return ic[2] + (tool ? 0 : mc2);
    case LINDY_PAR_IRR: return ic[tool ? 0 : 1] + mc2;
    default: return 0;
    }
}

/* The payload as lindy_model_set_payload folded it into the tool element. */
static real_t payload_value(const lindy_model_t *m, lindy_par_kind_t kind)
{
    const lindy_ke_desc_t *t = &m->ke[m->tool_ke];
    switch (kind) {
    case LINDY_PAR_M: return m->payload_kg;
    case LINDY_PAR_MZ:
        return t->mass * lindy_v3_dot(t->start, m->p.ze) - m->tool0.mass_kg * lindy_v3_dot(m->tool_com0, m->p.ze);
    case LINDY_PAR_IZZ: return t->inertia[2] - m->tool0.inertia_kgm2[2];
    default: return 0;
    }
}

static const lindy_friction_params_t *friction_of(const lindy_robot_params_t *p, const lindy_regr_par_t *q)
{
    switch (q->owner) {
    case LINDY_PAR_ACT: return &p->leg[q->leg].act.friction;
    case LINDY_PAR_ELBOW: return &p->leg[q->leg].elbow;
    case LINDY_PAR_WRIST: return &p->leg[q->leg].wrist;
    case LINDY_PAR_JOINT: return &p->nacelle[q->part].joint;
    case LINDY_PAR_SLIDE: return &p->leg[q->leg].slide;
    default: return NULL;
    }
}


int lindy_regr_pack(const lindy_model_t *m, const lindy_regr_layout_t *l, lindy_real_t *pi)
{
    if (m == NULL || l == NULL || pi == NULL || !lindy_regr_layout_matches(m, l)) return LINDY_ERR_ARG;
    for (int j = 0; j < l->np; j++) {
        const lindy_regr_par_t *q = &l->par[j];
        if (q->owner == LINDY_PAR_BODY) pi[j] = body_value(m, q->elem, q->kind);
        else if (q->owner == LINDY_PAR_PAYLOAD) pi[j] = payload_value(m, q->kind);
        else if (q->kind == LINDY_PAR_IA) pi[j] = m->act_inertia[q->leg];
        else pi[j] = q->kind == LINDY_PAR_FV ? friction_of(&m->p, q)->viscous : friction_of(&m->p, q)->coulomb;
    }
    return LINDY_OK;
}

/* Values of the body parameters of element i in pi, by kind (0 when absent). */
static void gather_body(const lindy_regr_layout_t *l, const real_t *pi, int i, lindy_par_owner_t owner,
                        real_t v[LINDY_PAR_IA + 1], int *has_i)
{
    for (int c = 0; c <= LINDY_PAR_IA; c++) v[c] = 0;
    *has_i = 0;
    for (int j = 0; j < l->np; j++)
        if (l->par[j].elem == i && l->par[j].owner == owner) {
            v[l->par[j].kind] = pi[j];
            *has_i |= l->par[j].kind == LINDY_PAR_IRR;
        }
}

static lindy_body_params_t *body_of(const lindy_model_t *m, int i, lindy_robot_params_t *p, int part)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    switch (kd->role) {
    case LINDY_ROLE_UPPER:
    case LINDY_ROLE_SCREW:
    case LINDY_ROLE_SLIDER:
    case LINDY_ROLE_CYLINDER: return &p->leg[kd->leg].upper;
    case LINDY_ROLE_LOWER:
    case LINDY_ROLE_PISTON: return &p->leg[kd->leg].lower;
    case LINDY_ROLE_NACELLE: return &p->nacelle[part].body;
    case LINDY_ROLE_TOOL: return &p->tool;
    }
    return NULL;
}

/* Central parameters of one element from those about O (the inverse of body_value). */
static int unpack_body(const lindy_model_t *m, const lindy_regr_layout_t *l, const real_t *pi, int i, int part,
                       lindy_robot_params_t *p)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    lindy_body_params_t *b = body_of(m, i, p, part);
    real_t v[LINDY_PAR_IA + 1];
    int axisym;
    gather_body(l, pi, i, LINDY_PAR_BODY, v, &axisym);
    const int tool = kd->role == LINDY_ROLE_TOOL;
    const real_t mass = v[LINDY_PAR_M], h = tool ? v[LINDY_PAR_MZ] : v[LINDY_PAR_MX];
    if (mass <= 0 && h != 0) return LINDY_ERR_ARG;
    const real_t c = mass > 0 ? h / mass : 0, mc2 = mass * c * c;
    b->mass_kg = mass;
    if (tool) {
        lindy_v3_scl(p->tool_com_m, p->ze, c);
        b->inertia_kgm2[0] = b->inertia_kgm2[1] = v[LINDY_PAR_IRR] - mc2;
        b->inertia_kgm2[2] = v[LINDY_PAR_IZZ];
    } else if (axisym) {
        b->inertia_kgm2[0] = v[LINDY_PAR_IXX];
        b->inertia_kgm2[1] = b->inertia_kgm2[2] = v[LINDY_PAR_IRR] - mc2;
    } else {
        b->inertia_kgm2[0] = v[LINDY_PAR_IXX];
        b->inertia_kgm2[1] = v[LINDY_PAR_IYY] - mc2;
        b->inertia_kgm2[2] = v[LINDY_PAR_IZZ] - mc2;
    }
    if (!tool && kd->length > 0 && (kd->role != LINDY_ROLE_NACELLE || kd->dir_sign != 0)) {
        b->com_frac = mass > 0 ? c / kd->length : LINDY_R(0.5);
        if (!(b->com_frac >= -1 && b->com_frac <= 2)) return LINDY_ERR_ARG;
    }
    for (int r = 0; r < 3; r++)
        if (!(b->inertia_kgm2[r] >= 0)) return LINDY_ERR_ARG;
    return LINDY_OK;
}

int lindy_regr_unpack(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_real_t *pi,
                      lindy_robot_params_t *p, lindy_regr_payload_t *payload)
{
    if (m == NULL || l == NULL || pi == NULL || p == NULL || payload == NULL || !lindy_regr_layout_matches(m, l))
        return LINDY_ERR_ARG;
    if (!lindy_allfinite(pi, l->np)) return LINDY_ERR_ARG;
    *p = m->p;
    p->tool = m->tool0;
    lindy_copy(p->tool_com_m, m->tool_com0, 3);
    int part = 0;
    for (int i = 0; i < m->nke; i++) {
        const int is_nac = m->ke[i].role == LINDY_ROLE_NACELLE;
        int rc = unpack_body(m, l, pi, i, is_nac ? part : -1, p);
        if (rc != LINDY_OK) return rc;
        part += is_nac;
    }
    for (int j = 0; j < l->np; j++) {
        const lindy_regr_par_t *q = &l->par[j];
        if (q->owner == LINDY_PAR_BODY || q->owner == LINDY_PAR_PAYLOAD) continue;
        if (q->kind == LINDY_PAR_IA) {
            const real_t n = p->leg[q->leg].act.gear_ratio;
            p->leg[q->leg].act.rotor_inertia_kgm2 = pi[j] / (n * n);
        } else {
            lindy_friction_params_t *f = (lindy_friction_params_t *)friction_of(p, q);
            if (q->kind == LINDY_PAR_FV) f->viscous = pi[j];
            else f->coulomb = pi[j];
        }
    }
    real_t v[LINDY_PAR_IA + 1];
    int unused;
    gather_body(l, pi, m->tool_ke, LINDY_PAR_PAYLOAD, v, &unused);
    if (v[LINDY_PAR_M] <= 0 && v[LINDY_PAR_MZ] != 0) return LINDY_ERR_ARG;
    payload->mass_kg = v[LINDY_PAR_M];
    payload->izz_kgm2 = v[LINDY_PAR_IZZ];
    /* the payload's first moment about E is m_p (tool_com . z_e + com_z) */
    payload->com_z_m = v[LINDY_PAR_M] > 0 ? v[LINDY_PAR_MZ] / v[LINDY_PAR_M] - lindy_v3_dot(p->tool_com_m, p->ze) : 0;
    return LINDY_OK;
}
