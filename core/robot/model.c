/* Model construction: parameter validation and the kinematic-element
 * decomposition (thesis 2.17 steps 1-2: decompose, then type the elements). */
#include "model.h"

#include <string.h>

#include "../lindy_vec.h"

#define UNIT_TOL LINDY_R(1e-9)
#ifdef LINDY_REAL_FLOAT
#undef UNIT_TOL
#define UNIT_TOL LINDY_R(1e-5)
#endif

static int fail(lindy_model_err_t *err, int code, int leg, int nac, const char *what)
{
    if (err) {
        err->leg = leg;
        err->nacelle = nac;
        err->what = what;
    }
    return code;
}

static int body_ok(const lindy_body_params_t *b)
{
    if (!lindy_isfinite(b->mass_kg) || !lindy_isfinite(b->com_frac) || !lindy_allfinite(b->inertia_kgm2, 3)) return 0;
    if (b->mass_kg < 0 || b->inertia_kgm2[0] < 0 || b->inertia_kgm2[1] < 0 || b->inertia_kgm2[2] < 0) return 0;
    return 1;
}

static int is_unit(const real_t v[3]) { return LINDY_FABS(lindy_v3_norm(v) - 1) < UNIT_TOL; }

static int friction_ok(const lindy_friction_params_t *f)
{
    return lindy_isfinite(f->viscous) && lindy_isfinite(f->coulomb) && f->viscous >= 0 && f->coulomb >= 0;
}

static int check_leg(const lindy_leg_params_t *l, int i, lindy_model_err_t *err)
{
    if (!lindy_allfinite(l->base_m, 3) || !lindy_allfinite(l->attach_fix_m, 3) || !lindy_allfinite(l->attach_rot_m, 3))
        return fail(err, LINDY_ERR_NONFINITE, i, -1, "leg geometry not finite");
    if (!body_ok(&l->upper) || !body_ok(&l->lower)) return fail(err, LINDY_ERR_ARG, i, -1, "leg body mass/inertia");
    if (!friction_ok(&l->elbow) || !friction_ok(&l->wrist) || !friction_ok(&l->slide) || !friction_ok(&l->act.friction))
        return fail(err, LINDY_ERR_ARG, i, -1, "friction must be finite and >= 0");
    if (!(l->act.gear_ratio > 0) || !(l->act.rotor_inertia_kgm2 >= 0) || !(l->act.rated_torque_nm > 0) ||
        !(l->act.peak_torque_nm >= l->act.rated_torque_nm) || !(l->act.encoder_counts > 0))
        return fail(err, LINDY_ERR_ARG, i, -1, "actuator parameters");
    if (!(l->q_min_rad < l->q_max_rad)) return fail(err, LINDY_ERR_ARG, i, -1, "joint range");
    if (l->end_on_tool & ~1) return fail(err, LINDY_ERR_ARG, i, -1, "end_on_tool not 0 or 1");
    if (l->end_on_tool && l->type == LINDY_LEG_SCREW)
        return fail(err, LINDY_ERR_ARG, i, -1, "a screw leg ends at E, not on the tool's joints");
    if (l->end_on_tool && !LINDY_WITH_PARTIAL_POSE)
        return fail(err, LINDY_ERR_CAPACITY, i, -1, "legs ending on the tool not built in");
    if (l->type == LINDY_LEG_RSS) {
        if (!is_unit(l->axis) || !is_unit(l->zero_dir)) return fail(err, LINDY_ERR_ARG, i, -1, "axis/zero_dir not unit");
        if (LINDY_FABS(lindy_v3_dot(l->axis, l->zero_dir)) > UNIT_TOL)
            return fail(err, LINDY_ERR_ARG, i, -1, "zero_dir not normal to axis");
        if (!(l->upper_len_m > 0) || !(l->lower_len_m > 0)) return fail(err, LINDY_ERR_ARG, i, -1, "leg lengths");
        if (l->lower.inertia_kgm2[1] != l->lower.inertia_kgm2[2])
            return fail(err, LINDY_ERR_ARG, i, -1, "lower leg must be axisymmetric (Iy = Iz)");
    } else if (l->type == LINDY_LEG_PRISM) {
        if (!LINDY_WITH_PARTIAL_POSE) return fail(err, LINDY_ERR_CAPACITY, i, -1, "prismatic legs not built in");
        if (!is_unit(l->axis)) return fail(err, LINDY_ERR_ARG, i, -1, "slide axis not unit");
        if (!(l->lower_len_m > 0)) return fail(err, LINDY_ERR_ARG, i, -1, "leg lengths");
        if (l->lower.inertia_kgm2[1] != l->lower.inertia_kgm2[2])
            return fail(err, LINDY_ERR_ARG, i, -1, "lower leg must be axisymmetric (Iy = Iz)");
        if (l->upper.mass_kg > 0 && l->upper.com_frac != 1)
            return fail(err, LINDY_ERR_ARG, i, -1, "slider: its mass moves with the slide (com_frac = 1)");
    } else if (l->type == LINDY_LEG_SPS) {
        if (!(l->upper_len_m > 0) || !(l->lower_len_m > 0)) return fail(err, LINDY_ERR_ARG, i, -1, "leg lengths");
        if (!(l->q_min_rad > l->upper_len_m) || !(l->q_max_rad <= l->upper_len_m + l->lower_len_m))
            return fail(err, LINDY_ERR_ARG, i, -1, "leg length range: the piston must stay in the cylinder");
        if (l->upper.inertia_kgm2[1] != l->upper.inertia_kgm2[2] || l->lower.inertia_kgm2[1] != l->lower.inertia_kgm2[2])
            return fail(err, LINDY_ERR_ARG, i, -1, "cylinder and piston must be axisymmetric (Iy = Iz)");
        if (!l->end_on_tool) return fail(err, LINDY_ERR_ARG, i, -1, "an S-P-S leg ends on the platform (end_on_tool)");
    } else if (l->type == LINDY_LEG_SCREW) {
        if (l->upper.inertia_kgm2[1] != l->upper.inertia_kgm2[2])
            return fail(err, LINDY_ERR_ARG, i, -1, "screw element must be axisymmetric (Iy = Iz)");
    } else {
        return fail(err, LINDY_ERR_ARG, i, -1, "unknown leg type");
    }
    return LINDY_OK;
}

static int check_camera(const lindy_camera_params_t *c, lindy_model_err_t *err)
{
    if (!lindy_isfinite(c->fx) || !lindy_isfinite(c->fy) || !lindy_isfinite(c->cx) || !lindy_isfinite(c->cy) ||
        !lindy_isfinite(c->k1) || !lindy_isfinite(c->k2) || !lindy_allfinite(c->pos_m, 3) || !lindy_allfinite(c->rot, 9))
        return fail(err, LINDY_ERR_NONFINITE, -1, -1, "camera parameters not finite");
    if (c->width_px < 1 || c->height_px < 1 || !(c->fx > 0) || !(c->fy > 0))
        return fail(err, LINDY_ERR_ARG, -1, -1, "camera sensor size and focal lengths must be > 0");
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            real_t d = 0;
            for (int k = 0; k < 3; k++) d += c->rot[k * 3 + i] * c->rot[k * 3 + j];
            if (LINDY_FABS(d - (i == j ? 1 : 0)) > UNIT_TOL) return fail(err, LINDY_ERR_ARG, -1, -1, "camera rotation not orthonormal");
        }
    return LINDY_OK;
}

/* A platform that turns freely (A.1): every leg an S-P-S ending on it, no
 * nacelle (the platform is the tool element), six degrees of freedom, and
 * R = I at home. */
static int check_free_rotation(const lindy_robot_params_t *p, lindy_model_err_t *err)
{
    if (p->free_rotation & ~1) return fail(err, LINDY_ERR_ARG, -1, -1, "free_rotation not 0 or 1");
    if (!p->free_rotation) {
        for (int i = 0; i < p->nleg; i++)
            if (p->leg[i].attach_rot_m[2] != 0 || p->leg[i].type == LINDY_LEG_SPS)
                return fail(err, LINDY_ERR_ARG, i, -1, "a part of B_i - E along z_e and S-P-S legs need a free rotation");
        return LINDY_OK;
    }
    if (!LINDY_WITH_FREE_ROTATION) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "free rotation not built in");
    if (p->pose_mask != LINDY_POSE_MASK_ALL) return fail(err, LINDY_ERR_ARG, -1, -1, "free rotation: pose_mask must be all");
    if (p->nleg != LINDY_NPOSE6) return fail(err, LINDY_ERR_ARG, -1, -1, "free rotation: six legs required");
    if (p->nnacelle != 0) return fail(err, LINDY_ERR_ARG, -1, -1, "free rotation: the platform is the tool, no nacelle");
    for (int i = 0; i < p->nleg; i++)
        if (p->leg[i].type != LINDY_LEG_SPS) return fail(err, LINDY_ERR_ARG, i, -1, "free rotation: S-P-S legs only");
    const real_t xo[3] = { 1, 0, 0 }, zo[3] = { 0, 0, 1 };
    if (lindy_v3_dot(p->xe0, xo) < 1 - UNIT_TOL || lindy_v3_dot(p->ze, zo) < 1 - UNIT_TOL)
        return fail(err, LINDY_ERR_ARG, -1, -1, "free rotation: xe0 = x_o and ze = z_o (R = I at home)");
    if (!(p->work_max[3] > 0) || p->work_min[3] != -p->work_max[3])
        return fail(err, LINDY_ERR_ARG, -1, -1, "free rotation: work_min[3] = -work_max[3] < 0, the rotation bound");
    return LINDY_OK;
}

static int check_params(const lindy_robot_params_t *p, lindy_model_err_t *err)
{
    if (p->nleg < 1 || p->nleg > LINDY_MAX_LEGS) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "leg count");
    int rc = check_free_rotation(p, err);
    if (rc != LINDY_OK) return rc;
    if (p->pose_mask == 0 || (p->pose_mask & ~LINDY_POSE_MASK_ALL) != 0)
        return fail(err, LINDY_ERR_ARG, -1, -1, "pose_mask: a non-empty subset of the four coordinates");
    if (!LINDY_WITH_PARTIAL_POSE && p->pose_mask != LINDY_POSE_MASK_ALL)
        return fail(err, LINDY_ERR_CAPACITY, -1, -1, "partial poses not built in");
    int ndof = 0;
    for (int j = 0; j < LINDY_NPOSE; j++) ndof += (int)((p->pose_mask >> j) & 1u);
    if (p->free_rotation) ndof = LINDY_NPOSE6;
    if (p->nleg != ndof) return fail(err, LINDY_ERR_ARG, -1, -1, "one actuator per pose dof required");
    if (p->nnacelle < 0 || p->nnacelle > LINDY_MAX_NACELLE) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "nacelle count");
    for (int i = 0; i < p->nleg; i++) {
        rc = check_leg(&p->leg[i], i, err);
        if (rc != LINDY_OK) return rc;
    }
    for (int k = 0; k < p->nnacelle; k++) {
        const lindy_nacelle_params_t *n = &p->nacelle[k];
        if (n->leg < 0 || n->leg >= p->nleg || p->leg[n->leg].type == LINDY_LEG_SCREW)
            return fail(err, LINDY_ERR_ARG, -1, k, "nacelle element must sit on a parallelogram leg");
        if (n->dir_sign < -1 || n->dir_sign > 1) return fail(err, LINDY_ERR_ARG, -1, k, "dir_sign not in {-1,0,1}");
        if (!lindy_allfinite(n->start_m, 3) || !lindy_isfinite(n->length_m) || !body_ok(&n->body) ||
            !friction_ok(&n->joint))
            return fail(err, LINDY_ERR_ARG, -1, k, "nacelle element parameters");
    }
    if (!is_unit(p->xe0) || !is_unit(p->ze) || LINDY_FABS(lindy_v3_dot(p->xe0, p->ze)) > UNIT_TOL)
        return fail(err, LINDY_ERR_ARG, -1, -1, "xe0 and ze must be orthonormal");
    if (!lindy_isfinite(p->amplification) || !body_ok(&p->tool) || !lindy_allfinite(p->tool_com_m, 3))
        return fail(err, LINDY_ERR_ARG, -1, -1, "tool parameters");
    if (!p->free_rotation && p->tool.inertia_kgm2[0] != p->tool.inertia_kgm2[1])
        return fail(err, LINDY_ERR_ARG, -1, -1, "tool must be axisymmetric about z_e (Ix = Iy)");
    if (!lindy_allfinite(p->gravity, 3) || !(p->coulomb_band_radps > 0))
        return fail(err, LINDY_ERR_ARG, -1, -1, "gravity / coulomb band");
    if (!lindy_allfinite(p->home, LINDY_NPOSE) || !lindy_allfinite(p->work_min, LINDY_NPOSE) ||
        !lindy_allfinite(p->work_max, LINDY_NPOSE))
        return fail(err, LINDY_ERR_NONFINITE, -1, -1, "home / workspace");
    for (int j = 0; j < LINDY_NPOSE; j++)
        if (!((p->pose_mask >> j) & 1u) && !(p->work_min[j] == p->home[j] && p->work_max[j] == p->home[j]))
            return fail(err, LINDY_ERR_ARG, -1, -1, "a coordinate outside pose_mask needs work_min = work_max = home");
    return check_camera(&p->camera, err);
}

/* Elements and components the builders below add for p; counted from the
 * parameters because the builders write into the model's fixed arrays, and
 * the capacities may be compiled below the worst case. */
static int check_capacity(const lindy_robot_params_t *p, lindy_model_err_t *err)
{
    int nke = 1 + p->nnacelle, ncomp = 2; /* the tool: E-dot and x_e-dot */
    for (int i = 0; i < p->nleg; i++) {
        const int chain2 = p->leg[i].type != LINDY_LEG_SCREW; /* RSS, PRISM, SPS: two elements */
        nke += chain2 ? 2 : 1;
        ncomp += p->leg[i].type == LINDY_LEG_SPS ? 2 : chain2 ? 2 : 3; /* SPS: x and the piston's d */
    }
    for (int k = 0; k < p->nnacelle; k++) ncomp += p->nacelle[k].dir_sign != 0;
    if (nke > LINDY_MAX_KE) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "element count");
    if (ncomp > LINDY_MAX_COMP) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "component count");
    return LINDY_OK;
}

static int add_comp(lindy_model_t *m, lindy_comp_kind_t kind, int elem)
{
    int c = m->ncomp++;
    m->comp[c].kind = kind;
    m->comp[c].dim = (kind == LINDY_COMP_DIR || kind == LINDY_COMP_POS) ? 3 : 1;
    m->comp[c].elem = elem;
    return c;
}

static lindy_ke_desc_t *add_ke(lindy_model_t *m, lindy_ke_type_t type, lindy_role_t role, int leg, int pos,
                               const lindy_body_params_t *b)
{
    int e = m->nke++;
    lindy_ke_desc_t *k = &m->ke[e];
    memset(k, 0, sizeof *k);
    k->type = type;
    k->role = role;
    k->leg = leg;
    k->chain_pos = pos;
    k->comp_x = k->comp_d = k->comp_th = -1;
    k->com_frac = b->mass_kg > 0 ? b->com_frac : LINDY_R(0.5);
    k->mass = b->mass_kg;
    lindy_copy(k->inertia, b->inertia_kgm2, 3);
    return k;
}

/* The parallelogram bar (2.18.1) after the leg's driven element e_first, which the motor drives. */
static void add_parallelogram(lindy_model_t *m, int i, int e_first)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    lindy_ke_desc_t *lo = add_ke(m, LINDY_KE_BAR, LINDY_ROLE_LOWER, i, 1, &l->lower);
    int e_lo = m->nke - 1;
    lo->length = l->lower_len_m;
    lo->comp_x = add_comp(m, LINDY_COMP_DIR, e_lo);
    m->leg_ke[i][0] = e_first;
    m->leg_ke[i][1] = e_lo;
    m->leg_nchain[i] = 2;
    m->act_ke[i] = e_first;
}

/* Upper arm: bar (2.20) turned by the motor; lower leg: bar of a parallelogram (2.18.1). */
static void build_rss_leg(lindy_model_t *m, int i)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    lindy_ke_desc_t *up = add_ke(m, LINDY_KE_BAR, LINDY_ROLE_UPPER, i, 0, &l->upper);
    int e_up = m->nke - 1;
    up->length = l->upper_len_m;
    up->ref_axis = 1;
    lindy_copy(up->ref, l->axis, 3);
    up->comp_x = add_comp(m, LINDY_COMP_DIR, e_up);
    add_parallelogram(m, i, e_up);
}

/* Orthoglide leg (A.4.2): the slider, a telescopic element whose x is the fixed slide axis and
 * whose d is the actuated slide q (only d varies, so only d-dot is a component), driven by a
 * force, and the parallelogram bar [B_i C_i] from its end. The constant parts [A_i B_i] and
 * [C_i E] of (A.129) are folded into P_i and c_i. */
static void build_prism_leg(lindy_model_t *m, int i)
{
    lindy_ke_desc_t *sl = add_ke(m, LINDY_KE_TELESCOPIC, LINDY_ROLE_SLIDER, i, 0, &m->p.leg[i].upper);
    int e_sl = m->nke - 1;
    sl->com_frac = 1;
    sl->comp_d = add_comp(m, LINDY_COMP_LEN, e_sl);
    add_parallelogram(m, i, e_sl);
    m->act_force[i] = 1;
}

/* Gough-Stewart leg (A.1.2): the telescopic element [A_i B_i] with {x_a, d_a}, made of its two
 * bodies: the cylinder, of constant length from A_i, and the piston, from the cylinder's end to
 * B_i, whose length d varies (d_a = l_c + d). Both turn with x_a, so the piston shares the
 * cylinder's x component; its mass centre sits at a fixed distance from B_i. The actuator
 * pushes the piston along x_a: that force projects on d-dot alone, as f_da x_a does in (A.37). */
static void build_sps_leg(lindy_model_t *m, int i)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    lindy_ke_desc_t *cy = add_ke(m, LINDY_KE_BAR, LINDY_ROLE_CYLINDER, i, 0, &l->upper);
    int e_cy = m->nke - 1;
    cy->length = l->upper_len_m;
    cy->comp_x = add_comp(m, LINDY_COMP_DIR, e_cy);
    lindy_ke_desc_t *pi = add_ke(m, LINDY_KE_TELESCOPIC, LINDY_ROLE_PISTON, i, 1, &l->lower);
    int e_pi = m->nke - 1;
    pi->com_frac = 1;
    pi->com_off = -(1 - (l->lower.mass_kg > 0 ? l->lower.com_frac : LINDY_R(0.5))) * l->lower_len_m;
    pi->comp_x = cy->comp_x;
    pi->comp_d = add_comp(m, LINDY_COMP_LEN, e_pi);
    m->leg_ke[i][0] = e_cy;
    m->leg_ke[i][1] = e_pi;
    m->leg_nchain[i] = 2;
    m->act_ke[i] = e_pi;
    m->act_force[i] = 1;
}

/* The fourth Delta leg: a screw element, x, d and theta all vary (2.23, A.2.2). */
static void build_screw_leg(lindy_model_t *m, int i)
{
    const lindy_leg_params_t *l = &m->p.leg[i];
    lindy_ke_desc_t *k = add_ke(m, LINDY_KE_SCREW, LINDY_ROLE_SCREW, i, 0, &l->upper);
    int e = m->nke - 1;
    k->comp_x = add_comp(m, LINDY_COMP_DIR, e);
    k->comp_d = add_comp(m, LINDY_COMP_LEN, e);
    k->comp_th = add_comp(m, LINDY_COMP_ROT, e);
    m->leg_ke[i][0] = e;
    m->leg_ke[i][1] = -1;
    m->leg_nchain[i] = 1;
    m->act_ke[i] = e;
}

static void build_nacelle(lindy_model_t *m, int k)
{
    const lindy_nacelle_params_t *n = &m->p.nacelle[k];
    lindy_ke_desc_t *d = add_ke(m, LINDY_KE_BAR, LINDY_ROLE_NACELLE, n->leg, LINDY_MAX_CHAIN, &n->body);
    int e = m->nke - 1;
    d->dir_sign = n->dir_sign;
    d->length = n->length_m;
    lindy_copy(d->start, n->start_m, 3);
    d->joint = n->joint;
    d->ref_axis = 1;
    lindy_copy(d->ref, m->p.ze, 3);
    if (n->dir_sign != 0) d->comp_x = add_comp(m, LINDY_COMP_DIR, e);
}

static void build_tool(lindy_model_t *m)
{
    lindy_ke_desc_t *t = add_ke(m, LINDY_KE_SPINDLE, LINDY_ROLE_TOOL, -1, 0, &m->p.tool);
    m->tool_ke = m->nke - 1;
    lindy_copy(t->start, m->p.tool_com_m, 3);
    t->ref_axis = 1;
    lindy_copy(t->ref, m->p.ze, 3);
    m->comp_pos = add_comp(m, LINDY_COMP_POS, m->tool_ke);
    m->comp_xe = add_comp(m, LINDY_COMP_DIR, m->tool_ke);
}

/* Kinematic-coordinate blocks element i gets from lindy_ke_coordinates(): x and d of every
 * element before it in its leg chain (all of them for a nacelle element), then its own x, d and
 * theta; the tool has E and x_e. The leg builders above give at most 3, the size of
 * LINDY_MAX_KC; init checks it so that a new element kind cannot overrun the kin state. */
static int ke_blocks(const lindy_model_t *m, int i)
{
    const lindy_ke_desc_t *kd = &m->ke[i];
    if (kd->role == LINDY_ROLE_TOOL) return 2;
    int n = (kd->comp_x >= 0) + (kd->comp_d >= 0) + (kd->comp_th >= 0);
    const int upto = kd->role == LINDY_ROLE_NACELLE ? m->leg_nchain[kd->leg] : kd->chain_pos;
    for (int c = 0; c < upto; c++) {
        const lindy_ke_desc_t *jd = &m->ke[m->leg_ke[kd->leg][c]];
        n += (jd->comp_x >= 0) + (jd->comp_d >= 0);
    }
    return n;
}

int lindy_model_ke_blocks(const lindy_model_t *m, int i)
{
    if (m == NULL || i < 0 || i >= m->nke) return LINDY_ERR_ARG;
    return ke_blocks(m, i);
}

int lindy_model_init(lindy_model_t *m, const lindy_robot_params_t *p, lindy_model_err_t *err)
{
    if (m == NULL || p == NULL) return fail(err, LINDY_ERR_ARG, -1, -1, "NULL argument");
    int rc = check_params(p, err);
    if (rc == LINDY_OK) rc = check_capacity(p, err);
    if (rc != LINDY_OK) return rc;
    memset(m, 0, sizeof *m);
    m->p = *p;
    m->nleg = p->nleg;
#if LINDY_WITH_FREE_ROTATION
    if (p->free_rotation)
        for (int j = 0; j < LINDY_NPOSE6; j++) m->pose_idx[m->npose++] = j;
    else
#endif
        for (int j = 0; j < LINDY_NPOSE; j++)
            if ((p->pose_mask >> j) & 1u) m->pose_idx[m->npose++] = j;
    for (int i = 0; i < p->nleg; i++) {
        m->leg_ke[i][0] = m->leg_ke[i][1] = -1;
        const lindy_actuator_params_t *a = &p->leg[i].act;
        m->act_inertia[i] = a->rotor_inertia_kgm2 * a->gear_ratio * a->gear_ratio;
        if (p->leg[i].type == LINDY_LEG_RSS) build_rss_leg(m, i);
        else if (p->leg[i].type == LINDY_LEG_PRISM) build_prism_leg(m, i);
        else if (p->leg[i].type == LINDY_LEG_SPS) build_sps_leg(m, i);
        else build_screw_leg(m, i);
    }
    for (int k = 0; k < p->nnacelle; k++) build_nacelle(m, k);
    build_tool(m);
    for (int i = 0; i < p->nleg; i++) m->end_ke[i] = p->leg[i].end_on_tool ? m->tool_ke : -1;
    for (int i = 0; i < m->nke; i++)
        if (ke_blocks(m, i) > LINDY_MAX_KC) return fail(err, LINDY_ERR_CAPACITY, -1, -1, "coordinate blocks");
    m->tool0 = p->tool;
    lindy_copy(m->tool_com0, p->tool_com_m, 3);
    if (err) { err->leg = -1; err->nacelle = -1; err->what = "ok"; }
    return LINDY_OK;
}

int lindy_model_set_payload(lindy_model_t *m, lindy_real_t mass_kg, lindy_real_t izz_kgm2, lindy_real_t com_z_m)
{
    if (m == NULL) return LINDY_ERR_ARG;
    if (!lindy_isfinite(mass_kg) || !lindy_isfinite(izz_kgm2) || !lindy_isfinite(com_z_m)) return LINDY_ERR_NONFINITE;
    if (mass_kg < 0 || izz_kgm2 < 0) return LINDY_ERR_ARG;
    lindy_ke_desc_t *t = &m->ke[m->tool_ke];
    real_t m0 = m->tool0.mass_kg, mt = m0 + mass_kg;
    /* The payload sits on the tool axis, so the combined mass centre moves
     * along z_e only and the moment about z_e simply adds. */
    real_t com[3];
    lindy_copy(com, m->tool_com0, 3);
    if (mt > 0) lindy_v3_addscl(com, m->p.ze, mass_kg * com_z_m / mt);
    lindy_copy(t->start, com, 3);
    t->mass = mt;
    t->inertia[2] = m->tool0.inertia_kgm2[2] + izz_kgm2;
    m->payload_kg = mass_kg;
    return LINDY_OK;
}
