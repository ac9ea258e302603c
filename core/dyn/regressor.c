/* The IDM as Gamma = Y pi (thesis (2.173)-(2.175) with b = B pi) and its base
 * parameters; the layout and the reference points are documented in
 * regressor.h. */
#include "regressor.h"

#include "../la/qr_pivot.h"
#include "../lindy_vec.h"
#include "idm.h"
#include "regressor_int.h"

/* The tool's mass centre must lie on z_e to this distance, m. */
#define TOOL_AXIS_TOL LINDY_R(1e-9)

//---------------------------------------------------------------- layout

static int add_par(lindy_regr_layout_t *l, lindy_par_kind_t kind, lindy_par_owner_t owner, int elem, int leg, int part)
{
    if (l->np >= LINDY_REGR_MAX_NP) return LINDY_ERR_CAPACITY;
    lindy_regr_par_t *p = &l->par[l->np++];
    p->kind = kind;
    p->owner = owner;
    p->elem = elem;
    p->role = LINDY_ROLE_TOOL; /* lindy_regr_layout sets the element's role once it is added */
    p->leg = leg;
    p->part = part;
    return LINDY_OK;
}

/* Adds n parameters of the given kinds. */
static int add_pars(lindy_regr_layout_t *l, const lindy_par_kind_t *kinds, int n, lindy_par_owner_t owner, int elem,
                    int leg, int part)
{
    int rc = LINDY_OK;
    for (int i = 0; i < n && rc == LINDY_OK; i++) rc = add_par(l, kinds[i], owner, elem, leg, part);
    return rc;
}

/* Distance of the tool's own mass centre from its axis z_e through E. */
static real_t tool_off_axis(const lindy_model_t *m)
{
    real_t r[3];
    lindy_copy(r, m->tool_com0, 3);
    lindy_v3_addscl(r, m->p.ze, -lindy_v3_dot(m->tool_com0, m->p.ze));
    return lindy_v3_norm(r);
}

/* The parameters of element i, in the order of regressor.h. */
static int layout_element(const lindy_model_t *m, int i, int part, lindy_regr_layout_t *l)
{
    static const lindy_par_kind_t rigid[] = { LINDY_PAR_M, LINDY_PAR_MX, LINDY_PAR_IXX, LINDY_PAR_IYY, LINDY_PAR_IZZ };
    static const lindy_par_kind_t fixed[] = { LINDY_PAR_M, LINDY_PAR_IXX, LINDY_PAR_IYY, LINDY_PAR_IZZ };
    static const lindy_par_kind_t axisym[] = { LINDY_PAR_M, LINDY_PAR_MX, LINDY_PAR_IXX, LINDY_PAR_IRR };
    static const lindy_par_kind_t screw[] = { LINDY_PAR_M, LINDY_PAR_IXX, LINDY_PAR_IRR };
    static const lindy_par_kind_t tool[] = { LINDY_PAR_M, LINDY_PAR_MZ, LINDY_PAR_IRR, LINDY_PAR_IZZ };
    static const lindy_par_kind_t payload[] = { LINDY_PAR_M, LINDY_PAR_MZ, LINDY_PAR_IZZ };
    static const lindy_par_kind_t fric[] = { LINDY_PAR_FV, LINDY_PAR_FC };
    static const lindy_par_kind_t act[] = { LINDY_PAR_IA, LINDY_PAR_FV, LINDY_PAR_FC };
    const lindy_ke_desc_t *kd = &m->ke[i];
    const int leg = kd->leg;
    int rc = LINDY_OK;
    switch (kd->role) {
    case LINDY_ROLE_UPPER:
        rc = add_pars(l, rigid, 5, LINDY_PAR_BODY, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, act, 3, LINDY_PAR_ACT, i, leg, -1);
        break;
    case LINDY_ROLE_LOWER:
        rc = add_pars(l, axisym, 4, LINDY_PAR_BODY, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, fric, 2, LINDY_PAR_ELBOW, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, fric, 2, LINDY_PAR_WRIST, i, leg, -1);
        break;
    case LINDY_ROLE_SLIDER:
        /* it only translates: its inertias have no column (the base set drops them) */
        rc = add_pars(l, fixed, 4, LINDY_PAR_BODY, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, act, 3, LINDY_PAR_ACT, i, leg, -1);
        break;
    case LINDY_ROLE_CYLINDER:
    case LINDY_ROLE_PISTON: rc = LINDY_ERR_ARG; break; /* S-P-S legs come with the free rotation */
    case LINDY_ROLE_SCREW:
        rc = add_pars(l, screw, 3, LINDY_PAR_BODY, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, fric, 2, LINDY_PAR_SLIDE, i, leg, -1);
        if (rc == LINDY_OK) rc = add_pars(l, act, 3, LINDY_PAR_ACT, i, leg, -1);
        break;
    case LINDY_ROLE_NACELLE:
        if (kd->dir_sign != 0) {
            rc = add_pars(l, rigid, 5, LINDY_PAR_BODY, i, leg, part);
            if (rc == LINDY_OK) rc = add_pars(l, fric, 2, LINDY_PAR_JOINT, i, leg, part);
        } else {
            rc = add_pars(l, fixed, 4, LINDY_PAR_BODY, i, leg, part);
        }
        break;
    case LINDY_ROLE_TOOL:
        rc = add_pars(l, tool, 4, LINDY_PAR_BODY, i, -1, -1);
        if (rc == LINDY_OK) rc = add_pars(l, payload, 3, LINDY_PAR_PAYLOAD, i, -1, -1);
        break;
    }
    return rc;
}

int lindy_regr_layout(const lindy_model_t *m, lindy_regr_layout_t *l)
{
    if (m == NULL || l == NULL) return LINDY_ERR_ARG;
    /* the regressor's columns are taken in X4 and its first moments along fixed axes: a platform
     * that turns freely (the Gough-Stewart) has neither */
    if (LINDY_FREE_ROT(m)) return LINDY_ERR_ARG;
    /* the tool element's mass centre moves with E only (ke_coords: S-dot = E-dot),
     * which is right for a mass on the spin axis and nowhere else */
    if (tool_off_axis(m) > TOOL_AXIS_TOL) return LINDY_ERR_ARG;
    l->np = 0;
    l->nq = m->nleg;
    l->nke = m->nke;
    int part = 0, rc = LINDY_OK;
    for (int i = 0; i < m->nke && rc == LINDY_OK; i++) {
        const int is_nac = m->ke[i].role == LINDY_ROLE_NACELLE;
        const int first = l->np;
        rc = layout_element(m, i, is_nac ? part : -1, l);
        for (int j = first; j < l->np; j++) l->par[j].role = m->ke[i].role;
        part += is_nac;
    }
    return rc;
}

static int put_str(char *buf, int len, int at, const char *s)
{
    while (*s && at < len - 1) buf[at++] = *s++;
    buf[at] = '\0';
    return at;
}

static int put_num(char *buf, int len, int at, int v)
{
    char d[12];
    int n = 0;
    do {
        d[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v > 0 && n < 11);
    while (n > 0 && at < len - 1) buf[at++] = d[--n];
    buf[at] = '\0';
    return at;
}

/* Switches rather than tables of pointers: a pointer table needs relocations,
 * which a position-independent build places in a writable section. */
static const char *kind_name(lindy_par_kind_t k)
{
    switch (k) {
    case LINDY_PAR_M: return "M";
    case LINDY_PAR_MX: return "MX";
    case LINDY_PAR_MZ: return "MZ";
    case LINDY_PAR_IXX: return "IXX";
    case LINDY_PAR_IYY: return "IYY";
    case LINDY_PAR_IZZ: return "IZZ";
    case LINDY_PAR_IRR: return "IRR";
    case LINDY_PAR_FV: return "FV";
    case LINDY_PAR_FC: return "FC";
    case LINDY_PAR_IA: return "IA";
    }
    return "?";
}

static const char *role_name(lindy_role_t r)
{
    switch (r) {
    case LINDY_ROLE_UPPER: return "upper.";
    case LINDY_ROLE_LOWER: return "lower.";
    case LINDY_ROLE_SCREW: return "screw.";
    case LINDY_ROLE_SLIDER: return "slider.";
    case LINDY_ROLE_CYLINDER: return "cylinder.";
    case LINDY_ROLE_PISTON: return "piston.";
    case LINDY_ROLE_NACELLE:
    case LINDY_ROLE_TOOL: break;
    }
    return "";
}

static const char *owner_name(lindy_par_owner_t o)
{
    switch (o) {
    case LINDY_PAR_ACT: return "act.";
    case LINDY_PAR_ELBOW: return "elbow.";
    case LINDY_PAR_WRIST: return "wrist.";
    case LINDY_PAR_JOINT: return "joint.";
    case LINDY_PAR_SLIDE: return "slide.";
    case LINDY_PAR_BODY:
    case LINDY_PAR_PAYLOAD: break;
    }
    return "";
}

int lindy_regr_par_name(const lindy_regr_layout_t *l, int j, char *buf, int len)
{
    if (l == NULL || buf == NULL || j < 0 || j >= l->np || len < LINDY_REGR_NAME_LEN) return LINDY_ERR_ARG;
    const lindy_regr_par_t *p = &l->par[j];
    int at = 0;
    if (p->owner == LINDY_PAR_PAYLOAD) {
        at = put_str(buf, len, at, "payload.");
    } else if (p->part >= 0) {
        at = put_str(buf, len, at, "nac");
        at = put_num(buf, len, at, p->part + 1);
        at = put_str(buf, len, at, ".");
    } else if (p->leg >= 0) {
        at = put_str(buf, len, at, "leg");
        at = put_num(buf, len, at, p->leg + 1);
        at = put_str(buf, len, at, ".");
        if (p->owner == LINDY_PAR_BODY) at = put_str(buf, len, at, role_name(p->role));
    } else {
        at = put_str(buf, len, at, "tool.");
    }
    at = put_str(buf, len, at, owner_name(p->owner));
    put_str(buf, len, at, kind_name(p->kind));
    return LINDY_OK;
}

int lindy_regr_layout_matches(const lindy_model_t *m, const lindy_regr_layout_t *l)
{
    return l->nke == m->nke && l->nq == m->nleg && l->np > 0 && l->np <= LINDY_REGR_MAX_NP;
}

//---------------------------------------------------------------- regressor

/* col (4) += sum over the blocks of element i of M_c^T (K_v^T f + K_w^T t):
 * an effort system (force f at the mass centre, torque t) projected on the
 * kinematic coordinates (2.164)-(2.165) and through the motion constraints
 * onto the minimal pose (2.167), (2.174), as the IDM does for its sums. */
static void project(const lindy_model_t *m, const lindy_kin_t *k, const lindy_ke_coords_t *kc, const real_t f[3],
                    const real_t t[3], real_t col[LINDY_NPOSE])
{
    for (int b = 0; b < kc->n; b++) {
        const int c = kc->comp[b], dim = m->comp[c].dim;
        real_t g[3] = { 0, 0, 0 };
        for (int j = 0; j < dim; j++)
            for (int r = 0; r < 3; r++) g[j] += kc->kv[b][r * dim + j] * f[r] + kc->kw[b][r * dim + j] * t[r];
        lindy_mat_addtmulv(col, k->comp[c].m4, g, dim, LINDY_NPOSE);
    }
}

/* Reference point O and its acceleration, as offset r = S - O and
 * g - O-ddot. O-ddot = S-ddot - omega-dot x r - omega x (omega x r) for the
 * rigid elements; r = 0 where O = S (screw, slider, translating nacelle bars). */
static void ref_motion(const lindy_model_t *m, const lindy_kin_t *k, int i, real_t r[3], real_t ga[3])
{
    const lindy_ke_state_t *e = &k->ke[i];
    real_t wr[3];
    if (m->ke[i].role == LINDY_ROLE_SCREW || m->ke[i].role == LINDY_ROLE_SLIDER) lindy_zero(r, 3);
    else lindy_v3_sub(r, e->s, e->a);
    lindy_v3_sub(ga, m->p.gravity, e->sdd);
    lindy_v3_cross(wr, e->w, r);
    lindy_v3_addcross(ga, e->wd, r);
    lindy_v3_addcross(ga, e->w, wr);
}

/* t = -(E w-dot + w x E w) for the inertia dyadic E = s u u^T + d I:
 * the inertia torque (2.54) of a unit moment. */
static void inertia_torque(real_t t[3], const lindy_ke_state_t *e, const real_t u[3], real_t s, real_t d)
{
    real_t ew[3], ewd[3];
    lindy_v3_scl(ew, e->w, d);
    lindy_v3_addscl(ew, u, s * lindy_v3_dot(u, e->w));
    lindy_v3_scl(ewd, e->wd, d);
    lindy_v3_addscl(ewd, u, s * lindy_v3_dot(u, e->wd));
    lindy_v3_cross(t, e->w, ew);
    lindy_v3_add(t, t, ewd);
    lindy_v3_scl(t, t, -1);
}

/* Efforts (force at S, torque about S) of a unit body parameter of element i:
 * Newton-Euler about O (Khalil-Dombre), linear in M, the first moment h and
 * I_O,  F = M (g - O-ddot) - w-dot x h - w x (w x h),
 *       N_O = h x (g - O-ddot) - I_O w-dot - w x I_O w,
 * moved to S (t = N_O - r x F) for the kinematic coordinates of S. With the
 * model's own values (h = M r, I_O by parallel axes) they sum to (2.50),
 * (2.54) at S exactly. */
static void body_effort(const lindy_model_t *m, const lindy_kin_t *k, int i, lindy_par_kind_t kind, real_t f[3],
                        real_t t[3])
{
    const lindy_ke_state_t *e = &k->ke[i];
    const int tool = m->ke[i].role == LINDY_ROLE_TOOL;
    real_t r[3], ga[3], wu[3];
    ref_motion(m, k, i, r, ga);
    lindy_zero(f, 3);
    lindy_zero(t, 3);
    switch (kind) {
    case LINDY_PAR_M: lindy_copy(f, ga, 3); break;
    case LINDY_PAR_MX:
    case LINDY_PAR_MZ: {
        const real_t *u = kind == LINDY_PAR_MX ? e->x : e->z;
        lindy_v3_cross(wu, e->w, u);
        lindy_v3_cross(f, u, e->wd); /* -w-dot x u */
        lindy_v3_addcross(f, wu, e->w); /* -w x (w x u) */
        lindy_v3_cross(t, u, ga);
        break;
    }
    case LINDY_PAR_IXX: inertia_torque(t, e, e->x, 1, 0); return;
    case LINDY_PAR_IYY: inertia_torque(t, e, e->y, 1, 0); return;
    case LINDY_PAR_IZZ: inertia_torque(t, e, e->z, 1, 0); return;
    case LINDY_PAR_IRR: inertia_torque(t, e, tool ? e->z : e->x, -1, 1); return; /* I - u u^T */
    default: return;
    }
    real_t rf[3];
    lindy_v3_cross(rf, r, f);
    lindy_v3_sub(t, t, rf);
}

/* -(v + c v / sqrt(|v|^2 + band^2)) for one unit coefficient: the vector
 * friction law of (2.161)-(2.163) as idm.c writes it. */
static void friction_torque(real_t t[3], const real_t dw[3], lindy_par_kind_t kind, real_t band)
{
    real_t s = kind == LINDY_PAR_FV ? 1 : 1 / LINDY_SQRT(lindy_v3_dot(dw, dw) + band * band);
    lindy_v3_scl(t, dw, -s);
}

/* Column of B for parameter q. */
static void b_column(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_t *o, const lindy_regr_par_t *q,
                     real_t col[LINDY_NPOSE])
{
    static const real_t zero[3] = { 0, 0, 0 };
    const real_t band = m->p.coulomb_band_radps;
    real_t f[3], t[3], dw[3];
    for (int r = 0; r < LINDY_NPOSE; r++) col[r] = 0;
    switch (q->owner) {
    case LINDY_PAR_BODY:
    case LINDY_PAR_PAYLOAD:
        body_effort(m, k, q->elem, q->kind, f, t);
        project(m, k, &o->kc[q->elem], f, t, col);
        break;
    case LINDY_PAR_ACT: {
        /* (2.157) and (2.161): -(IA q-ddot + FV q-dot + FC sign(q-dot)) along the axis */
        const int a = q->leg;
        real_t s = q->kind == LINDY_PAR_IA ? k->qdd[a]
                 : q->kind == LINDY_PAR_FV ? k->qd[a]
                                           : lindy_coulomb_sign(k->qd[a], band);
        lindy_v3_scl(t, lindy_actuator_axis(m, k, a), -s);
        if (m->act_force[a]) project(m, k, &o->kc[m->act_ke[a]], t, zero, col);
        else project(m, k, &o->kc[m->act_ke[a]], zero, t, col);
        break;
    }
    case LINDY_PAR_ELBOW: {
        /* (2.162), on the lower leg and, reacted, on the upper arm */
        const int ep = m->leg_ke[q->leg][0], ea = m->leg_ke[q->leg][1];
        lindy_v3_sub(dw, k->ke[ea].w, k->ke[ep].w);
        friction_torque(t, dw, q->kind, band);
        project(m, k, &o->kc[ea], zero, t, col);
        lindy_v3_scl(t, t, -1);
        project(m, k, &o->kc[ep], zero, t, col);
        break;
    }
    case LINDY_PAR_WRIST:
    case LINDY_PAR_JOINT:
        if (LINDY_WITH_PARTIAL_POSE && q->owner == LINDY_PAR_WRIST && m->end_ke[q->leg] >= 0) {
            /* (2.163) on the rate relative to the turning tool the leg ends on, reacted there, as idm.c */
            const int eb = m->end_ke[q->leg];
            lindy_v3_sub(dw, k->ke[q->elem].w, k->ke[eb].w);
            friction_torque(t, dw, q->kind, band);
            project(m, k, &o->kc[q->elem], zero, t, col);
            lindy_v3_scl(t, t, -1);
            project(m, k, &o->kc[eb], zero, t, col);
            break;
        }
        /* (2.163): the body at the far end only translates */
        friction_torque(t, k->ke[q->elem].w, q->kind, band);
        project(m, k, &o->kc[q->elem], zero, t, col);
        break;
    case LINDY_PAR_SLIDE: {
        /* (2.57) on the d-coordinate directly, as idm.c */
        const real_t dd = k->ke[q->elem].dd;
        const real_t s = q->kind == LINDY_PAR_FV ? dd : lindy_coulomb_sign(dd, band);
        const real_t *m4 = k->comp[m->ke[q->elem].comp_d].m4;
        for (int r = 0; r < LINDY_NPOSE; r++) col[r] -= s * m4[r];
        break;
    }
    }
}

/* A (2.174): column a is a unit torque (a slide's: force) of actuator a projected like any other effort. */
static void a_matrix(const lindy_model_t *m, const lindy_kin_t *k, lindy_regr_t *o)
{
    static const real_t zero[3] = { 0, 0, 0 };
    for (int a = 0; a < m->nleg; a++) {
        real_t col[LINDY_NPOSE] = { 0, 0, 0, 0 };
        const real_t *u = lindy_actuator_axis(m, k, a);
        if (m->act_force[a]) project(m, k, &o->kc[m->act_ke[a]], u, zero, col);
        else project(m, k, &o->kc[m->act_ke[a]], zero, u, col);
        /* the rows of the robot's degrees of freedom, as the IDM takes them */
        for (int r = 0; r < LINDY_NDOF(m); r++) o->a[r * m->nleg + a] = col[LINDY_DOF_IDX(m, r)];
    }
}

/* Columns cols[0..n) of Y (all np of them for cols NULL): A Y = -B (2.173), one factorisation
 * of A for all the columns. */
static int regressor_columns(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_layout_t *l, const int *cols,
                             int n, lindy_regr_t *out)
{
    const int np = l->np, nq = m->nleg;
    for (int i = 0; i < m->nke; i++) lindy_ke_coordinates(m, k, i, &out->kc[i]);
    for (int c = 0; c < n; c++) {
        const int j = cols ? cols[c] : c;
        real_t col[LINDY_NPOSE];
        b_column(m, k, out, &l->par[j], col);
        for (int r = 0; r < LINDY_NDOF(m); r++) out->b[r * np + j] = col[LINDY_DOF_IDX(m, r)];
    }
    a_matrix(m, k, out);
    const int nr = LINDY_NDOF(m);
    lindy_copy(out->qr, out->a, nr * nq);
    int rank = 0;
    int rc = lindy_qrp_factor(out->qr, nr, nq, nq, out->tau, out->perm, out->work, LINDY_IDM_RCOND, &rank);
    if (rc == LINDY_OK && rank < nq) rc = LINDY_ERR_SINGULAR;
    if (rc == LINDY_OK) {
        out->rdiag_min = LINDY_FABS(out->qr[(nq - 1) * nq + nq - 1] / out->qr[0]);
        for (int c = 0; c < n && rc == LINDY_OK; c++) {
            const int j = cols ? cols[c] : c;
            real_t x[LINDY_NQ_MAX];
            for (int r = 0; r < nr; r++) out->rhs[r] = -out->b[r * np + j];
            lindy_qrp_solve(out->qr, nr, nq, nq, out->tau, out->perm, nq, out->rhs, x);
            if (!lindy_allfinite(x, nq)) rc = LINDY_ERR_NONFINITE;
            for (int i = 0; i < nq; i++) out->y[i * np + j] = x[i];
        }
    }
    if (rc != LINDY_OK) lindy_zero(out->y, LINDY_NQ_MAX * LINDY_REGR_MAX_NP);
    return rc;
}

int lindy_regressor(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_layout_t *l, lindy_regr_t *out)
{
    if (m == NULL || k == NULL || l == NULL || out == NULL || k->order < 2 || !lindy_regr_layout_matches(m, l))
        return LINDY_ERR_ARG;
    return regressor_columns(m, k, l, NULL, l->np, out);
}

int lindy_regressor_columns(const lindy_model_t *m, const lindy_kin_t *k, const lindy_regr_layout_t *l, const int *cols,
                            int ncols, lindy_regr_t *out)
{
    if (m == NULL || k == NULL || l == NULL || out == NULL || cols == NULL || k->order < 2 || !lindy_regr_layout_matches(m, l) ||
        ncols < 1 || ncols > l->np)
        return LINDY_ERR_ARG;
    for (int c = 0; c < ncols; c++)
        if (cols[c] < 0 || cols[c] >= l->np) return LINDY_ERR_ARG;
    return regressor_columns(m, k, l, cols, ncols, out);
}

//---------------------------------------------------------------- base parameters

int lindy_regr_base(lindy_real_t *w, int rows, int np, lindy_real_t rcond, lindy_regr_base_t *out)
{
    if (w == NULL || out == NULL || np < 1 || rows < np || !(rcond > 0 && rcond < 1)) return LINDY_ERR_ARG;
    if (np > LINDY_REGR_MAX_NP) return LINDY_ERR_CAPACITY;
    int rank = 0;
    int rc = lindy_qrp_factor(w, rows, np, np, out->tau, out->perm, out->work, rcond, &rank);
    if (rc != LINDY_OK) return rc;
    out->np = np;
    out->rank = rank;
    const real_t r00 = LINDY_FABS(w[0]);
    for (int j = 0; j < np; j++) {
        out->rdiag[j] = r00 > 0 ? LINDY_FABS(w[(size_t)j * (size_t)np + (size_t)j]) / r00 : 0;
        out->is_base[j] = 0;
    }
    for (int j = 0; j < rank; j++) out->is_base[out->perm[j]] = 1;
    lindy_qrp_dependent(w, np, np, rank, out->k, np);
    return LINDY_OK;
}

void lindy_regr_beta(const lindy_regr_base_t *bp, const lindy_real_t *pi, lindy_real_t *beta)
{
    const int r = bp->rank, nd = bp->np - r;
    for (int i = 0; i < r; i++) {
        real_t s = pi[bp->perm[i]];
        for (int c = 0; c < nd; c++) s += bp->k[(size_t)i * (size_t)bp->np + (size_t)c] * pi[bp->perm[r + c]];
        beta[i] = s;
    }
}
