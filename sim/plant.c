/* The MuJoCo 2.2 plant: model construction, stepping, ground truth and the
 * exact reference torques (see plant.h). */
#include "plant.h"

#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "dense_lsq.h"
#include "plant_int.h"

/* MuJoCo reports fatal errors through a process-wide hook; the plant turns
 * them into a return code instead of letting MuJoCo exit the process. */
static jmp_buf g_mj_jump;
static int g_mj_jump_armed;
static char g_mj_msg[256];

static void mj_error_hook(const char *msg)
{
    snprintf(g_mj_msg, sizeof g_mj_msg, "%s", msg);
    if (g_mj_jump_armed) longjmp(g_mj_jump, 1);
}

static void mj_warning_hook(const char *msg) { snprintf(g_mj_msg, sizeof g_mj_msg, "%s", msg); }

static void install_hooks(void)
{
    mju_user_error = mj_error_hook;
    mju_user_warning = mj_warning_hook;
}

lindy_plant_mjcf_opts_t lindy_plant_default_opts(void)
{
    lindy_plant_mjcf_opts_t o = { 0.00025, 0.0005, 0.99, 0.999 };
    return o;
}

static int set_err(char *err, int errsz, const char *fmt, const char *arg)
{
    if (err && errsz > 0) snprintf(err, (size_t)errsz, fmt, arg);
    return -1;
}

static mjModel *load_text(const char *text, char *err, int errsz)
{
    mjVFS *vfs = malloc(sizeof *vfs);
    if (!vfs) return NULL;
    mj_defaultVFS(vfs);
    int n = (int)strlen(text);
    mjModel *m = NULL;
    if (mj_makeEmptyFileVFS(vfs, "lindy_plant.xml", n) == 0) {
        memcpy(vfs->filedata[vfs->nfile - 1], text, (size_t)n);
        char msg[512] = "";
        m = mj_loadXML("lindy_plant.xml", vfs, msg, sizeof msg);
        if (!m) set_err(err, errsz, "MJCF rejected: %s", msg);
    } else {
        set_err(err, errsz, "%s", "MuJoCo VFS full");
    }
    mj_deleteVFS(vfs);
    free(vfs);
    return m;
}

int lindy_plant_find(const mjModel *m, int type, const char *name, char *err, int errsz)
{
    int id = mj_name2id(m, type, name);
    if (id < 0) set_err(err, errsz, "plant model lacks '%s'", name);
    return id;
}

static int index_model(lindy_plant_t *pl, char *err, int errsz)
{
    const mjModel *m = pl->m;
    char name[32];
    for (int i = 0; i < pl->g.nleg; i++) {
        snprintf(name, sizeof name, "q%d", i);
        int j = lindy_plant_find(m, mjOBJ_JOINT, name, err, errsz);
        if (j < 0) return -1;
        pl->qadr[i] = m->jnt_qposadr[j];
        pl->vadr[i] = m->jnt_dofadr[j];
    }
    for (int i = 0; i < pl->g.nrss; i++) {
        snprintf(name, sizeof name, "arm%d", i);
        if ((pl->arm_body[i] = lindy_plant_find(m, mjOBJ_BODY, name, err, errsz)) < 0) return -1;
        for (int r = 0; r < pl->g.rods; r++) {
            snprintf(name, sizeof name, "rod%d_%d", i, r);
            if ((pl->rod_body[i][r] = lindy_plant_find(m, mjOBJ_BODY, name, err, errsz)) < 0) return -1;
            const lindy_plant_rod_t *rod = &pl->g.rod[i][r];
            for (int k = 0; k < 3; k++) pl->rod_dir_home[i][r][k] = (rod->lower[k] - rod->upper[k]) / rod->length;
        }
        pl->leg_bar[i] = i < 2 ? 0 : 1;
        double v[3], n = 0;
        lindy_plant_elbow(&pl->g, i, v);
        for (int k = 0; k < 3; k++) {
            v[k] -= pl->g.base[i][k];
            n += v[k] * v[k];
        }
        for (int k = 0; k < 3; k++) pl->xp_home[i][k] = v[k] / sqrt(n);
    }
    if ((pl->tcp = lindy_plant_find(m, mjOBJ_SITE, "tcp", err, errsz)) < 0) return -1;
    if ((pl->tool_body = lindy_plant_find(m, mjOBJ_BODY, "tool", err, errsz)) < 0) return -1;
    if (pl->g.layout == LINDY_PLANT_DELTA) return lindy_plant_delta_index(pl, err, errsz);
    if (pl->g.layout == LINDY_PLANT_PLANAR || pl->g.layout == LINDY_PLANT_ORTHOGLIDE ||
        pl->g.layout == LINDY_PLANT_GOUGH)
        return lindy_plant_platform_index(pl);
    /* legs 1, 2 end on the first lateral bar, legs 3, 4 on the second */
    pl->nbar = 2;
    if ((pl->bar_body[0] = lindy_plant_find(m, mjOBJ_BODY, "lat1", err, errsz)) < 0) return -1;
    if ((pl->bar_body[1] = lindy_plant_find(m, mjOBJ_BODY, "lat2", err, errsz)) < 0) return -1;
    if ((pl->theta_body = lindy_plant_find(m, mjOBJ_BODY, "cen23", err, errsz)) < 0) return -1;
    return 0;
}


static void cross3(double r[3], const double a[3], const double b[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

int lindy_plant_set_dof_coulomb(lindy_plant_t *pl, const char *joint, double fc, char *err, int errsz)
{
    int j = lindy_plant_find(pl->m, mjOBJ_JOINT, joint, err, errsz);
    if (j < 0) return -1;
    pl->dof_coulomb[pl->m->jnt_dofadr[j]] = fc;
    return 0;
}

/* Coulomb coefficients of the passive hinges: both axes of every rod's
 * universal joint, and the Quattro's nacelle pivots ([C4 C1] carries both of
 * its pivots on one hinge). The Delta's platform has no pivots. */
static int passive_coulomb(lindy_plant_t *pl, char *err, int errsz)
{
    char name[32];
    if (pl->g.layout == LINDY_PLANT_GOUGH) return 0; /* ball joints, frictionless (plant_geom_gough.c) */
    const int hinges = pl->g.layout == LINDY_PLANT_PLANAR ? 1 : 2; /* a pin, or a universal joint */
    for (int i = 0; i < pl->g.nrss; i++)
        for (int r = 0; r < pl->g.rods; r++)
            for (int h = 0; h < hinges; h++) {
                snprintf(name, sizeof name, "elbow%d_%d_%c", i, r, h ? 'b' : 'a');
                if (lindy_plant_set_dof_coulomb(pl, name, pl->g.elbow_fc[i], err, errsz)) return -1;
            }
    if (pl->g.layout != LINDY_PLANT_QUATTRO) return 0;
    if (lindy_plant_set_dof_coulomb(pl, "theta", pl->g.pivot_fc, err, errsz) ||
        lindy_plant_set_dof_coulomb(pl, "c3", pl->g.pivot_fc, err, errsz) ||
        lindy_plant_set_dof_coulomb(pl, "c1", 2 * pl->g.pivot_fc, err, errsz))
        return -1;
    return 0;
}

static double loop_violation(const lindy_plant_t *pl)
{
    const mjModel *m = pl->m;
    const mjData *d = pl->d;
    double worst = 0;
    for (int e = 0; e < m->neq; e++) {
        if (m->eq_type[e] != mjEQ_CONNECT) continue;
        int b1 = m->eq_obj1id[e], b2 = m->eq_obj2id[e];
        double a1[3], a2[3], p1[3], p2[3], s = 0;
        for (int k = 0; k < 3; k++) p1[k] = m->eq_data[e * mjNEQDATA + k], p2[k] = m->eq_data[e * mjNEQDATA + 3 + k];
        lindy_plant_rotate(a1, d->xmat + 9 * b1, p1);
        lindy_plant_rotate(a2, d->xmat + 9 * b2, p2);
        for (int k = 0; k < 3; k++) {
            double dk = (d->xpos[3 * b1 + k] + a1[k]) - (d->xpos[3 * b2 + k] + a2[k]);
            s += dk * dk;
        }
        if (sqrt(s) > worst) worst = sqrt(s);
    }
    return worst;
}

/* Passive-joint friction the constraint solver does not see: the smooth
 * Coulomb law of the core on the passive hinges, at the wrists and, on the
 * Delta, on the telescoping of the screw leg.
 * Wrist friction: the rods' lower ball joints are loop closures, so their
 * friction is applied as a torque pair on the rod and the body it ends on
 * (lateral bar, platform), the vector law of the core (viscous + smoothed
 * Coulomb on the relative omega). With J = J_rot(rod) - J_rot(bar),
 * omega_rel = J qvel and the pair's generalized force is J^T t. */
static void wrist_friction(lindy_plant_t *pl)
{
    const mjModel *m = pl->m;
    mjData *d = pl->d;
    int nv = m->nv;
    mju_zero(d->qfrc_applied, nv);
    mju_zero(pl->wrist_viscous, nv);
    const double band = pl->g.coulomb_band;
    for (int b = 0; b < pl->nbar; b++) mj_jacBody(m, d, NULL, pl->jac_bar[b], pl->bar_body[b]);
    for (int i = 0; i < pl->g.nrss; i++)
        for (int r = 0; r < pl->g.rods; r++) {
            double *jr = pl->jac_rod, *jb = pl->jac_bar[pl->leg_bar[i]], dw[3];
            mj_jacBody(m, d, NULL, jr, pl->rod_body[i][r]);
            for (int k = 0; k < 3 * nv; k++) jr[k] -= jb[k];
            mju_mulMatVec(dw, jr, d->qvel, 3, nv);
            double n = sqrt(dw[0] * dw[0] + dw[1] * dw[1] + dw[2] * dw[2] + band * band);
            double tv[3], tc[3];
            for (int k = 0; k < 3; k++) tv[k] = -pl->g.wrist_fv[i] * dw[k], tc[k] = -pl->g.wrist_fc[i] / n * dw[k];
            for (int k = 0; k < 3; k++)
                for (int j = 0; j < nv; j++) {
                    pl->wrist_viscous[j] += jr[k * nv + j] * tv[k];
                    d->qfrc_applied[j] += jr[k * nv + j] * tc[k];
                }
        }
    if (pl->g.layout == LINDY_PLANT_DELTA) lindy_plant_delta_slide_friction(pl);
    for (int j = 0; j < nv; j++) {
        double v = d->qvel[j];
        d->qfrc_applied[j] += pl->wrist_viscous[j] - pl->dof_coulomb[j] * v / sqrt(v * v + band * band);
    }
}

/* The external force at the TCP as a wrench on the TCP's body about its
 * centre of mass, the point xfrc_applied acts at: the force and its lever
 * arm's torque. Needs this state's positions. */
static void ee_wrench(lindy_plant_t *pl)
{
    if (!pl->ee_force_set) return;
    mjData *d = pl->d;
    const int b = pl->m->site_bodyid[pl->tcp];
    const mjtNum *c = d->xipos + 3 * b, *p = d->site_xpos + 3 * pl->tcp;
    const double arm[3] = { p[0] - c[0], p[1] - c[1], p[2] - c[2] };
    mjtNum *w = d->xfrc_applied + 6 * b;
    for (int k = 0; k < 3; k++) w[k] = pl->ee_force[k];
    cross3(w + 3, arm, pl->ee_force);
}

/* The forward pass of mj_step split open so that the wrist friction can be
 * computed from this state's velocities before the accelerations. */
static void evaluate(lindy_plant_t *pl)
{
    mjModel *m = pl->m;
    mjData *d = pl->d;
    for (int i = 0; i < pl->g.nleg; i++) d->ctrl[i] = pl->tau[i];
    mj_checkPos(m, d);
    mj_checkVel(m, d);
    mj_fwdPosition(m, d);
    mj_fwdVelocity(m, d);
    ee_wrench(pl);
    wrist_friction(pl);
    mj_fwdActuation(m, d);
    mj_fwdAcceleration(m, d);
    mj_fwdConstraint(m, d);
    mj_checkAcc(m, d);
}

static int guarded_evaluate(lindy_plant_t *pl, int integrate, char *err, int errsz)
{
    int before = pl->d->warning[mjWARN_BADQACC].number + pl->d->warning[mjWARN_BADQPOS].number +
                 pl->d->warning[mjWARN_BADQVEL].number;
    g_mj_jump_armed = 1;
    if (setjmp(g_mj_jump)) {
        g_mj_jump_armed = 0;
        return set_err(err, errsz, "MuJoCo error: %s", g_mj_msg);
    }
    evaluate(pl);
    if (integrate) mj_Euler(pl->m, pl->d);
    g_mj_jump_armed = 0;
    int after = pl->d->warning[mjWARN_BADQACC].number + pl->d->warning[mjWARN_BADQPOS].number +
                pl->d->warning[mjWARN_BADQVEL].number;
    if (after != before) return set_err(err, errsz, "simulation unstable: %s", g_mj_msg);
    return 0;
}

static int alloc_lsq(lindy_plant_t *pl)
{
    int nv = pl->m->nv, cols = pl->m->nu + pl->m->njmax;
    pl->lsq_cap_cols = cols;
    pl->lsq_a = malloc(sizeof(double) * (size_t)nv * (size_t)cols);
    pl->lsq_b = malloc(sizeof(double) * (size_t)nv);
    pl->rhs = malloc(sizeof(double) * (size_t)nv);
    pl->lsq_x = malloc(sizeof(double) * (size_t)cols);
    pl->lsq_w = malloc(sizeof(double) * (size_t)cols);
    pl->lsq_perm = malloc(sizeof(int) * (size_t)cols);
    pl->wrist_viscous = calloc((size_t)nv, sizeof(double));
    pl->jac_rod = calloc((size_t)(3 * nv), sizeof(double));
    pl->jac_bar[0] = calloc((size_t)(3 * nv), sizeof(double));
    pl->jac_bar[1] = calloc((size_t)(3 * nv), sizeof(double));
    pl->dof_coulomb = calloc((size_t)nv, sizeof(double));
    return pl->lsq_a && pl->lsq_b && pl->rhs && pl->lsq_x && pl->lsq_w && pl->lsq_perm && pl->wrist_viscous &&
                   pl->jac_rod && pl->jac_bar[0] && pl->jac_bar[1] && pl->dof_coulomb
               ? 0
               : -1;
}

lindy_plant_t *lindy_plant_create(const lindy_robot_params_t *p, const lindy_plant_noise_t *noise,
                                  const lindy_plant_mjcf_opts_t *opts, char *err, int errsz)
{
    lindy_plant_mjcf_opts_t o = opts ? *opts : lindy_plant_default_opts();
    if (!(o.dt_s > 0 && o.dt_s <= 0.01 && o.loop_tc_s >= 2 * o.dt_s && o.loop_dmin > 0 && o.loop_dmin <= o.loop_dmax &&
          o.loop_dmax < 1)) {
        set_err(err, errsz, "%s", "plant options: need 0 < dt <= 10 ms, loop time constant >= 2 dt, 0 < dmin <= dmax < 1");
        return NULL;
    }
    lindy_plant_t *pl = calloc(1, sizeof *pl);
    if (!pl) return NULL;
    install_hooks();
    if (lindy_plant_geom_build(&pl->g, p, noise, err, errsz) != 0) goto fail;
    pl->theta_home = p->home[3];
    if (noise) {
        pl->payload_kg = noise->payload_kg;
        pl->payload_izz = noise->payload_izz;
        pl->payload_com_z = noise->payload_com_z;
    }
    pl->mjcf = lindy_plant_mjcf(&pl->g, &o);
    if (!pl->mjcf) {
        set_err(err, errsz, "%s", "out of memory writing the MJCF");
        goto fail;
    }
    pl->m = load_text(pl->mjcf, err, errsz);
    if (!pl->m) goto fail;
    pl->d = mj_makeData(pl->m);
    if (!pl->d || index_model(pl, err, errsz) != 0 || alloc_lsq(pl) != 0 || passive_coulomb(pl, err, errsz) != 0)
        goto fail;
    if (guarded_evaluate(pl, 0, err, errsz) != 0 || lindy_plant_index_capsules(pl, err, errsz) != 0) goto fail;
    double v = loop_violation(pl);
    if (v > 1e-9) {
        char msg[64];
        snprintf(msg, sizeof msg, "%.3g m", v);
        set_err(err, errsz, "loops not closed at qpos0: %s", msg);
        goto fail;
    }
    return pl;
fail:
    lindy_plant_destroy(pl);
    return NULL;
}

void lindy_plant_destroy(lindy_plant_t *pl)
{
    if (!pl) return;
    if (pl->d) mj_deleteData(pl->d);
    if (pl->dk) mj_deleteData(pl->dk);
    if (pl->m) mj_deleteModel(pl->m);
    free(pl->mjcf);
    free(pl->lsq_a);
    free(pl->lsq_b);
    free(pl->rhs);
    free(pl->lsq_x);
    free(pl->lsq_w);
    free(pl->lsq_perm);
    free(pl->wrist_viscous);
    free(pl->jac_rod);
    free(pl->jac_bar[0]);
    free(pl->jac_bar[1]);
    free(pl->dof_coulomb);
    free(pl);
}

const char *lindy_plant_mjcf_text(const lindy_plant_t *pl) { return pl ? pl->mjcf : NULL; }

int lindy_plant_step(lindy_plant_t *pl, const double tau[LINDY_MAX_LEGS], char *err, int errsz)
{
    for (int i = 0; i < pl->g.nleg; i++) {
        if (!isfinite(tau[i])) return set_err(err, errsz, "%s", "non-finite torque command");
        pl->tau[i] = tau[i];
    }
    return guarded_evaluate(pl, 1, err, errsz);
}

void lindy_plant_set_ee_force(lindy_plant_t *pl, const double force_n[3])
{
    if (!pl || !force_n) return;
    for (int k = 0; k < 3; k++) pl->ee_force[k] = isfinite(force_n[k]) ? force_n[k] : 0.0;
    pl->ee_force_set = 1;
}

int lindy_plant_set_payload(lindy_plant_t *pl, double mass_kg, double izz_kgm2, char *err, int errsz)
{
    if (!pl) return -1;
    if (!(isfinite(mass_kg) && mass_kg >= 0 && isfinite(izz_kgm2) && izz_kgm2 >= 0)) {
        set_err(err, errsz, "%s", "payload: need a finite mass >= 0 and inertia >= 0");
        return -1;
    }
    mjModel *m = pl->m;
    const int b = pl->tool_body;
    /* The fold of plant_geom.c, redone: the tool's own mass, the payload's mass centre at
     * payload_com_z along z_e (the tool body's z: the tool turns about it), its inertia added
     * about z_e. The tool's full inertia back from MuJoCo's principal axes, the change added
     * and diagonalised again, so the principal frame may turn. */
    const double mt = m->body_mass[b] - pl->payload_kg, cz = pl->payload_com_z;
    if (!(mt + mass_kg > 0)) {
        set_err(err, errsz, "%s", "payload: the tool and its payload would have no mass");
        return -1;
    }
    const double z_old = mt + pl->payload_kg > 0 ? pl->payload_kg * cz / (mt + pl->payload_kg) : 0.0;
    const double z_new = mass_kg * cz / (mt + mass_kg);
    double r[9], full[9], eigval[3], eigvec[9], quat[4];
    mju_quat2Mat(r, m->body_iquat + 4 * b);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            full[3 * i + j] = 0;
            for (int k = 0; k < 3; k++) full[3 * i + j] += r[3 * i + k] * m->body_inertia[3 * b + k] * r[3 * j + k];
        }
    full[8] += izz_kgm2 - pl->payload_izz;
    mju_eig3(eigval, eigvec, quat, full);
    /* what MuJoCo's compiler refuses in a body (A + B >= C), refused here too: the tool's own
     * transverse moments bound the inertia a payload can add about its axis */
    for (int k = 0; k < 3; k++)
        if (!(eigval[k] > 0) || eigval[(k + 1) % 3] + eigval[(k + 2) % 3] < eigval[k] * (1 - 1e-9)) {
            set_err(err, errsz, "%s", "payload: the tool's inertia with it would not be a body's (A + B >= C)");
            return -1;
        }
    for (int k = 0; k < 3; k++) m->body_inertia[3 * b + k] = eigval[k];
    mju_copy4(m->body_iquat + 4 * b, quat);
    m->body_mass[b] = mt + mass_kg;
    m->body_ipos[3 * b + 2] += z_new - z_old;
    /* the model's derived constants (subtree masses, the constraints' inverse weights) for
     * the new body, computed on the kinematics scratch: mj_setConst moves its data to qpos0 */
    mj_setConst(m, pl->dk);
    pl->payload_kg = mass_kg;
    pl->payload_izz = izz_kgm2;
    return 0;
}

void lindy_plant_payload(const lindy_plant_t *pl, double *mass_kg, double *izz_kgm2)
{
    if (mass_kg) *mass_kg = pl ? pl->payload_kg : 0.0;
    if (izz_kgm2) *izz_kgm2 = pl ? pl->payload_izz : 0.0;
}

static void read_pose(const lindy_plant_t *pl, lindy_plant_state_t *s)
{
    const mjModel *m = pl->m;
    mjData *d = pl->d;
    mjtNum v[6], a[6];
    const mjtNum *R = d->xmat + 9 * pl->theta_body;
    for (int k = 0; k < 3; k++) s->pose[k] = d->site_xpos[3 * pl->tcp + k];
    s->pose[3] = pl->theta_home + atan2(R[3], R[0]); /* [C2 C3] or the tool about z_e */
    lindy_plant_rotate(s->xe, R, pl->g.xe);
    mj_objectVelocity(m, d, mjOBJ_SITE, pl->tcp, v, 0);
    mj_rnePostConstraint(m, d);
    mj_objectAcceleration(m, d, mjOBJ_SITE, pl->tcp, a, 0);
    for (int k = 0; k < 3; k++) {
        s->pose_d[k] = v[3 + k];
        /* MuJoCo's body accelerations carry -g from the world's cacc */
        s->pose_dd[k] = a[3 + k] + m->opt.gravity[k];
    }
    if (pl->g.layout == LINDY_PLANT_DELTA) {
        /* theta is the tool's own angle (A.71); the TCP sits on the platform */
        mj_objectVelocity(m, d, mjOBJ_BODY, pl->theta_body, v, 0);
        mj_objectAcceleration(m, d, mjOBJ_BODY, pl->theta_body, a, 0);
    }
    s->pose_d[3] = v[2];
    s->pose_dd[3] = a[2];
    if (pl->g.layout == LINDY_PLANT_GOUGH) lindy_plant_free_pose(pl, s, v, a);
}

void lindy_plant_joints(const lindy_plant_t *pl, double q[LINDY_MAX_LEGS], double qd[LINDY_MAX_LEGS])
{
    for (int i = 0; i < pl->g.nleg; i++) {
        q[i] = pl->d->qpos[pl->qadr[i]];
        qd[i] = pl->d->qvel[pl->vadr[i]];
    }
}

int lindy_plant_sample(lindy_plant_t *pl, const double tau[LINDY_MAX_LEGS], lindy_plant_state_t *s)
{
    for (int i = 0; i < pl->g.nleg; i++) {
        if (!isfinite(tau[i])) return -1;
        pl->tau[i] = tau[i];
    }
    if (guarded_evaluate(pl, 0, NULL, 0) != 0) return -1;
    const mjData *d = pl->d;
    memset(s, 0, sizeof *s);
    s->t_s = d->time;
    read_pose(pl, s);
    for (int i = 0; i < pl->g.nleg; i++) {
        s->q[i] = d->qpos[pl->qadr[i]];
        s->qd[i] = d->qvel[pl->vadr[i]];
        s->qdd[i] = d->qacc[pl->vadr[i]];
        s->tau_applied[i] = d->actuator_force[i];
    }
    if (pl->g.layout == LINDY_PLANT_DELTA) lindy_plant_rotate(s->xp[pl->g.nrss], d->xmat + 9 * pl->shaft_body, pl->g.screw.dir);
    for (int i = 0; i < pl->g.nrss; i++) {
        lindy_plant_rotate(s->xp[i], d->xmat + 9 * pl->arm_body[i], pl->xp_home[i]);
        double n = 0;
        for (int r = 0; r < pl->g.rods; r++) {
            double u[3];
            lindy_plant_rotate(u, d->xmat + 9 * pl->rod_body[i][r], pl->rod_dir_home[i][r]);
            for (int k = 0; k < 3; k++) s->xa[i][k] += u[k] / pl->g.rods;
        }
        for (int k = 0; k < 3; k++) n += s->xa[i][k] * s->xa[i][k];
        for (int k = 0; k < 3; k++) s->xa[i][k] /= sqrt(n);
    }
    s->loop_violation_m = loop_violation(pl);
    return 0;
}

int lindy_plant_reference_torque(lindy_plant_t *pl, double tau[LINDY_MAX_LEGS], double *resid)
{
    const mjModel *m = pl->m;
    mjData *d = pl->d;
    int nv = m->nv, nu = m->nu, ne = d->ne, cols = nu + ne;
    if (cols > pl->lsq_cap_cols) return -1;
    /* M qacc + bias - passive: the recursive Newton-Euler pass sees the bodies
     * only, so the rotor inertia (armature) on the joints is added; passive
     * forces are the joint damping and the viscous wrist friction. Dry
     * friction (friction loss, the Coulomb part at the wrists) is left out:
     * in stiction it is set by the other forces, not by the motion. */
    mj_rne(m, d, 1, pl->rhs);
    for (int j = 0; j < nv; j++) pl->rhs[j] += m->dof_armature[j] * d->qacc[j] - d->qfrc_passive[j] - pl->wrist_viscous[j];
    for (int c = 0; c < nu; c++)
        for (int j = 0; j < nv; j++) pl->lsq_a[c * nv + j] = d->actuator_moment[c * nv + j];
    for (int r = 0; r < ne; r++)
        for (int j = 0; j < nv; j++) pl->lsq_a[(nu + r) * nv + j] = d->efc_J[r * nv + j];
    memcpy(pl->lsq_b, pl->rhs, sizeof(double) * (size_t)nv);
    int rank = lindy_dense_lsq(pl->lsq_x, pl->lsq_a, pl->lsq_b, nv, cols, 1e-10, pl->lsq_w, pl->lsq_perm);
    if (rank < nu) return -1;
    for (int i = 0; i < nu && i < LINDY_MAX_LEGS; i++) tau[i] = pl->lsq_x[i];
    if (resid) {
        /* residual of the fit relative to the size of the tree forces */
        double rr = 0, bb = 0;
        for (int j = 0; j < nv; j++) {
            double s = -pl->rhs[j];
            for (int c = 0; c < nu; c++) s += d->actuator_moment[c * nv + j] * pl->lsq_x[c];
            for (int r = 0; r < ne; r++) s += d->efc_J[r * nv + j] * pl->lsq_x[nu + r];
            rr += s * s;
            bb += pl->rhs[j] * pl->rhs[j];
        }
        *resid = bb > 0 ? sqrt(rr / bb) : 0;
    }
    return 0;
}

void lindy_plant_motor_friction(const lindy_plant_t *pl, double fric[LINDY_MAX_LEGS])
{
    const mjData *d = pl->d;
    for (int i = 0; i < pl->g.nleg; i++) {
        fric[i] = -pl->g.motor_fv[i] * d->qvel[pl->vadr[i]];
        for (int r = d->ne; r < d->nefc; r++)
            if (d->efc_type[r] == mjCNSTR_FRICTION_DOF && d->efc_id[r] == pl->vadr[i]) fric[i] += d->efc_force[r];
    }
}

double lindy_plant_time(const lindy_plant_t *pl) { return pl->d->time; }
double lindy_plant_dt(const lindy_plant_t *pl) { return pl->m->opt.timestep; }

void lindy_plant_sizes(const lindy_plant_t *pl, int *nq, int *nv, int *neq_rows)
{
    if (nq) *nq = pl->m->nq;
    if (nv) *nv = pl->m->nv;
    if (neq_rows) *neq_rows = pl->d->ne;
}
