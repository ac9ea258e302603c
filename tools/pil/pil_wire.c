/* The PIL wire protocol's framing and field walks; see pil_wire.h. */
#include "pil_wire.h"

#include <string.h>

/* The wire has fixed array lengths, those of the firmware (four legs): a host
 * built with more room (six legs, for the Gough-Stewart) sends the first
 * ones and zeroes the rest on receipt, and a robot with more legs is refused
 * as a field out of range. */
#define WIRE_NQ LINDY_CTL_NQ /* motors and legs */
#define WIRE_NCV 27 /* pseudo-controls, 3 (2 WIRE_NQ + 1) */
#define WIRE_NN 24  /* edge coefficients, 3 x 2 WIRE_NQ */
_Static_assert(LINDY_CTC_MAX_CV >= WIRE_NCV, "PIL wire: 27 pseudo-controls");
_Static_assert(LINDY_CTC_NN >= WIRE_NN, "PIL wire: 24 edge coefficients");
_Static_assert(LINDY_NQ_MAX >= WIRE_NQ && LINDY_MAX_LEGS >= WIRE_NQ, "PIL wire: four motors");

#define I32_MAX 2147483647L
#define T_MAX (INT64_C(1) << 53) /* times and durations, us: ~285 years either way */

const char *pil_wire_err_name(int code)
{
    static const char *const names[PIL_E_COUNT] = { "ok",     "magic",   "version", "type",    "length",
                                                     "crc",    "seq",     "field",   "robot",   "model",
                                                     "state",  "channel", "timeout", "target",  "cycle" };
    return code >= 0 && code < PIL_E_COUNT ? names[code] : "unknown";
}

//---------------------------------------------------------------- CRC-32

uint32_t pil_wire_crc32(const uint8_t *p, size_t n)
{
    /* four bits at a time: a 64-byte table instead of 1 KiB, fast enough for 20 KiB a cycle */
    static const uint32_t tab[16] = { 0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u,
                                      0x4DB26158u, 0x5005713Cu, 0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu,
                                      0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu };
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) {
        c ^= p[i];
        c = (c >> 4) ^ tab[c & 15];
        c = (c >> 4) ^ tab[c & 15];
    }
    return c ^ 0xFFFFFFFFu;
}

//---------------------------------------------------------------- primitives

static void put_bytes(pil_wr_t *w, const uint8_t *b, size_t n)
{
    for (size_t i = 0; i < n; i++) w->hash = (w->hash ^ b[i]) * 0x100000001B3ull;
    if (!w->buf) {
        w->n += n;
        return;
    }
    if (w->overflow || n > w->cap - w->n) {
        w->overflow = 1;
        return;
    }
    memcpy(w->buf + w->n, b, n);
    w->n += n;
}

static void le_store(uint8_t *p, uint64_t v, int bytes)
{
    for (int i = 0; i < bytes; i++) p[i] = (uint8_t)(v >> (8 * i));
}

static void put_u(pil_wr_t *w, uint64_t v, int bytes)
{
    uint8_t b[8];
    le_store(b, v, bytes);
    put_bytes(w, b, (size_t)bytes);
}

static uint64_t le_load(const uint8_t *p, int bytes)
{
    uint64_t v = 0;
    for (int i = 0; i < bytes; i++) v |= (uint64_t)p[i] << (8 * i);
    return v;
}

/* The next n bytes of one field, or NULL (and the reader marked) when they are not there. */
static const uint8_t *take(pil_rd_t *r, size_t n)
{
    r->field++;
    if (r->bad) return NULL;
    if (n > r->len - r->n) {
        r->bad = PIL_E_LENGTH;
        r->bad_field = r->field;
        return NULL;
    }
    r->n += n;
    return r->buf + r->n - n;
}

static int get_u(pil_rd_t *r, uint64_t *v, int bytes)
{
    const uint8_t *b = take(r, (size_t)bytes);
    if (b) *v = le_load(b, bytes);
    return b != NULL;
}

static void range_fail(pil_rd_t *r)
{
    if (r->bad) return;
    r->bad = PIL_E_FIELD;
    r->bad_field = r->field;
}

/* A signed integer of 4 (or 8) bytes in [lo, hi]. */
static void io_i64(pil_io_t *io, int64_t *v, int64_t lo, int64_t hi)
{
    if (io->w) {
        put_u(io->w, (uint64_t)*v, 8);
        return;
    }
    uint64_t u;
    if (!get_u(io->r, &u, 8)) return;
    const int64_t s = (int64_t)u;
    if (s < lo || s > hi) range_fail(io->r);
    else *v = s;
}

static void io_int(pil_io_t *io, int *v, long lo, long hi)
{
    if (io->w) {
        put_u(io->w, (uint32_t)(int32_t)*v, 4);
        return;
    }
    uint64_t u;
    if (!get_u(io->r, &u, 4)) return;
    const int32_t s = (int32_t)(uint32_t)u;
    if (s < lo || s > hi) range_fail(io->r);
    else *v = (int)s;
}

static void io_flag(pil_io_t *io, int *v) { io_int(io, v, 0, 1); }

/* long differs between the sides: 8 bytes on the wire, the range of a 32-bit long. */
static void io_long(pil_io_t *io, long *v, long lo, long hi)
{
    int64_t x = io->w ? (int64_t)*v : 0;
    io_i64(io, &x, lo, hi);
    if (io->r && !io->r->bad) *v = (long)x;
}

static void io_u64(pil_io_t *io, uint64_t *v)
{
    if (io->w) put_u(io->w, *v, 8);
    else get_u(io->r, v, 8);
}

/* Any binary64 pattern: the core checks finiteness where it matters. */
static void io_real(pil_io_t *io, lindy_real_t *v)
{
    if (io->w) {
        const double d = (double)*v;
        uint64_t u;
        memcpy(&u, &d, sizeof u);
        put_u(io->w, u, 8);
        return;
    }
    uint64_t u;
    if (!get_u(io->r, &u, 8)) return;
    double d;
    memcpy(&d, &u, sizeof d);
    *v = (lindy_real_t)d;
}

static void io_reals(pil_io_t *io, lindy_real_t *v, int n)
{
    for (int i = 0; i < n; i++) io_real(io, &v[i]);
}

/* The n values the wire carries of an array of cap; received, the rest are zero. */
static void io_reals_cap(pil_io_t *io, lindy_real_t *v, int n, int cap)
{
    io_reals(io, v, n);
    if (io->r)
        for (int i = n; i < cap; i++) v[i] = 0;
}

/* A NUL-terminated name in a fixed field of LINDY_NAME_LEN bytes. */
static void io_name(pil_io_t *io, char *s)
{
    uint8_t b[LINDY_NAME_LEN];
    if (io->w) {
        memset(b, 0, sizeof b);
        const size_t n = strlen(s);
        memcpy(b, s, n < sizeof b - 1 ? n : sizeof b - 1);
        put_bytes(io->w, b, sizeof b);
        return;
    }
    const uint8_t *p = take(io->r, sizeof b);
    if (!p) return;
    if (p[sizeof b - 1] != 0) range_fail(io->r);
    else memcpy(s, p, sizeof b);
}

/* An enum lvalue through an int in [lo, hi]; written back only when reading. */
#define IO_ENUM(io, lv, lo, hi)                                                                                          \
    do {                                                                                                               \
        int v_ = (int)(lv);                                                                                            \
        io_int((io), &v_, (lo), (hi));                                                                                 \
        if ((io)->r) (lv) = v_;                                                                                        \
    } while (0)

//---------------------------------------------------------------- framing

void pil_wire_begin(pil_wr_t *w, uint8_t *buf, size_t cap)
{
    memset(w, 0, sizeof *w);
    w->hash = 0xCBF29CE484222325ull;
    if (cap < PIL_WIRE_HDR + PIL_WIRE_CRC) {
        w->overflow = 1;
        return;
    }
    w->buf = buf + PIL_WIRE_HDR;
    w->cap = cap - PIL_WIRE_HDR - PIL_WIRE_CRC;
}

size_t pil_wire_end(pil_wr_t *w, int type, uint32_t seq)
{
    if (w->overflow || !w->buf || w->n > PIL_WIRE_MAX_PAYLOAD) return 0;
    uint8_t *f = w->buf - PIL_WIRE_HDR;
    le_store(f, PIL_WIRE_MAGIC, 4);
    le_store(f + 4, PIL_WIRE_VERSION, 2);
    le_store(f + 6, (uint64_t)type, 2);
    le_store(f + 8, seq, 4);
    le_store(f + 12, w->n, 4);
    le_store(f + PIL_WIRE_HDR + w->n, pil_wire_crc32(f, PIL_WIRE_HDR + w->n), 4);
    return PIL_WIRE_HDR + w->n + PIL_WIRE_CRC;
}

int pil_wire_check_header(const uint8_t *hdr, size_t max_payload, int *type, uint32_t *seq, uint32_t *len)
{
    if (le_load(hdr, 4) != PIL_WIRE_MAGIC) return PIL_E_MAGIC;
    if (le_load(hdr + 4, 2) != PIL_WIRE_VERSION) return PIL_E_VERSION;
    const uint64_t t = le_load(hdr + 6, 2);
    if (t < PIL_MSG_MODEL || t > PIL_MSG_ERROR) return PIL_E_TYPE;
    const uint64_t n = le_load(hdr + 12, 4);
    if (n > max_payload || n > PIL_WIRE_MAX_PAYLOAD) return PIL_E_LENGTH;
    *type = (int)t;
    *seq = (uint32_t)le_load(hdr + 8, 4);
    *len = (uint32_t)n;
    return PIL_OK;
}

int pil_wire_check_crc(const uint8_t *frame, uint32_t len)
{
    return le_load(frame + PIL_WIRE_HDR + len, 4) == pil_wire_crc32(frame, PIL_WIRE_HDR + len) ? PIL_OK : PIL_E_CRC;
}

void pil_wire_reader(pil_rd_t *r, const uint8_t *frame, uint32_t len)
{
    memset(r, 0, sizeof *r);
    r->buf = frame + PIL_WIRE_HDR;
    r->len = len;
}

int pil_wire_read_done(const pil_rd_t *r)
{
    if (r->bad) return r->bad;
    return r->n == r->len ? PIL_OK : PIL_E_LENGTH;
}

//---------------------------------------------------------------- parameter set digest

static void io_body(pil_io_t *io, lindy_body_params_t *b)
{
    io_real(io, &b->mass_kg);
    io_real(io, &b->com_frac);
    io_reals(io, b->inertia_kgm2, 3);
}

static void io_friction(pil_io_t *io, lindy_friction_params_t *f)
{
    io_real(io, &f->viscous);
    io_real(io, &f->coulomb);
}

static void io_camera(pil_io_t *io, lindy_camera_params_t *c)
{
    io_int(io, &c->width_px, 1, 1 << 16);
    io_int(io, &c->height_px, 1, 1 << 16);
    io_real(io, &c->fx);
    io_real(io, &c->fy);
    io_real(io, &c->cx);
    io_real(io, &c->cy);
    io_real(io, &c->k1);
    io_real(io, &c->k2);
    io_reals(io, c->pos_m, 3);
    io_reals(io, c->rot, 9);
}

static void io_leg(pil_io_t *io, lindy_leg_params_t *l)
{
    IO_ENUM(io, l->type, LINDY_LEG_RSS, LINDY_LEG_PRISM);
    io_reals(io, l->base_m, 3);
    io_reals(io, l->axis, 3);
    io_reals(io, l->zero_dir, 3);
    io_real(io, &l->upper_len_m);
    io_real(io, &l->lower_len_m);
    io_real(io, &l->rod_spacing_m);
    io_real(io, &l->rod_radius_m);
    io_body(io, &l->upper);
    io_body(io, &l->lower);
    io_friction(io, &l->elbow);
    io_friction(io, &l->wrist);
    io_friction(io, &l->slide);
    io_reals(io, l->attach_rot_m, 3);
    io_reals(io, l->attach_fix_m, 3);
    io_real(io, &l->act.gear_ratio);
    io_real(io, &l->act.rotor_inertia_kgm2);
    io_real(io, &l->act.rated_torque_nm);
    io_real(io, &l->act.peak_torque_nm);
    io_real(io, &l->act.encoder_counts);
    io_friction(io, &l->act.friction);
    io_real(io, &l->q_min_rad);
    io_real(io, &l->q_max_rad);
    io_int(io, &l->end_on_tool, 0, 1);
}

static void io_params(pil_io_t *io, lindy_robot_params_t *p)
{
    io_name(io, p->name);
    io_int(io, &p->nleg, 0, WIRE_NQ);
    for (int i = 0; i < p->nleg && i < WIRE_NQ; i++) io_leg(io, &p->leg[i]);
    io_int(io, &p->nnacelle, 0, LINDY_MAX_NACELLE);
    for (int i = 0; i < p->nnacelle && i < LINDY_MAX_NACELLE; i++) {
        lindy_nacelle_params_t *n = &p->nacelle[i];
        io_int(io, &n->leg, 0, WIRE_NQ - 1);
        io_int(io, &n->dir_sign, -1, 1);
        io_reals(io, n->start_m, 3);
        io_real(io, &n->length_m);
        io_body(io, &n->body);
        io_friction(io, &n->joint);
    }
    io_reals(io, p->xe0, 3);
    io_reals(io, p->ze, 3);
    io_real(io, &p->amplification);
    io_body(io, &p->tool);
    io_reals(io, p->tool_com_m, 3);
    io_reals(io, p->gravity, 3);
    io_real(io, &p->coulomb_band_radps);
    io_int(io, (int *)&p->pose_mask, 1, (int)LINDY_POSE_MASK_ALL);
    io_reals(io, p->home, LINDY_NPOSE);
    io_reals(io, p->work_min, LINDY_NPOSE);
    io_reals(io, p->work_max, LINDY_NPOSE);
    io_camera(io, &p->camera);
}

uint64_t pil_wire_params_digest(const lindy_robot_params_t *p)
{
    pil_wr_t w;
    memset(&w, 0, sizeof w);
    w.hash = 0xCBF29CE484222325ull;
    pil_io_t io = { &w, NULL };
    /* the walk only reads in writer mode */
    io_params(&io, (lindy_robot_params_t *)p);
    return w.hash;
}

//---------------------------------------------------------------- the model

static void io_traj(pil_io_t *io, lindy_traj_spec_t *t)
{
    io_int(io, &t->type, LINDY_TRAJ_TYPE_CIRCLE, LINDY_TRAJ_TYPE_HOLD);
    io_real(io, &t->size_m);
    io_int(io, &t->nplane, 1, LINDY_TRAJ_MAX_PLANES);
    for (int i = 0; i < t->nplane && i < LINDY_TRAJ_MAX_PLANES; i++) io_int(io, &t->plane[i], 0, 2);
    io_real(io, &t->rotate_x_deg);
    io_reals(io, t->offset_m, 3);
    io_real(io, &t->peak_speed_mps);
    io_real(io, &t->peak_accel_mps2);
    io_real(io, &t->theta_amp_rad);
    io_int(io, &t->freq_ratio[0], 1, LINDY_TRAJ_LISSAJOUS_MAX_FREQ);
    io_int(io, &t->freq_ratio[1], 1, LINDY_TRAJ_LISSAJOUS_MAX_FREQ);
    /* the count is checked against this build's capacity before any row is read */
    io_int(io, &t->nwaypoint, 0, LINDY_TRAJ_MAX_WAYPOINTS);
    for (int i = 0; i < t->nwaypoint && i < LINDY_TRAJ_MAX_WAYPOINTS; i++) io_reals(io, t->waypoint[i], 4);
    io_int(io, &t->repeat, 1, LINDY_TRAJ_MAX_REPEAT);
    io_real(io, &t->jerk_mps3);
    io_real(io, &t->theta_speed_radps);
    io_real(io, &t->theta_accel_radps2);
    io_real(io, &t->theta_jerk_radps3);
    io_real(io, &t->hold_s);
}

static void io_opts(pil_io_t *io, pil_wire_model_t *m)
{
    lindy_edge_opts_t *e = &m->edge;
    io_int(io, &e->max_points, 1, LINDY_EDGE_MAX_POINTS);
    io_int(io, &e->range_px, 1, LINDY_EDGE_MAX_RANGE_PX);
    io_real(io, &e->min_gradient);
    io_int(io, &e->min_points, 0, LINDY_EDGE_MAX_POINTS);
    IO_ENUM(io, e->robust, LINDY_EDGE_ROBUST_NONE, LINDY_EDGE_ROBUST_TUKEY);
    io_real(io, &e->tukey_c);
    io_real(io, &e->min_scale_px);
    io_int(io, &e->irls_passes, 0, LINDY_EDGE_MAX_IRLS);
    lindy_roipred_opts_t *ro = &m->roi;
    io_int(io, &ro->roi_w, 8, PIL_WIRE_MAX_SIDE);
    io_int(io, &ro->roi_h, 8, PIL_WIRE_MAX_SIDE);
    IO_ENUM(io, ro->schedule, LINDY_ROIPRED_FIXED, LINDY_ROIPRED_ALTERNATE);
    io_int(io, &ro->margin_px, 0, 1 << 16);
    io_real(io, &ro->end_margin_m);
    io_real(io, &ro->clear_px);
    io_real(io, &ro->arm_radius_m);
    io_real(io, &ro->nacelle_radius_m);
    io_int(io, &ro->nslide, 1, LINDY_ROIPRED_MAX_SLIDE);
    lindy_obs_opts_t *o = &m->obs;
    io_int(io, &o->window, 1, LINDY_OBS_MAX_WINDOW);
    io_int(io, &o->rois_per_update, 1, 1);
    IO_ENUM(io, o->evolution, LINDY_OBS_CONST_VEL, LINDY_OBS_CONST_ACCEL);
    IO_ENUM(io, o->velocity, LINDY_OBS_VEL_FILTER, LINDY_OBS_VEL_THESIS);
    io_real(io, &o->damping);
    io_real(io, &o->gain);
    io_real(io, &o->period_s);
    io_flag(io, &o->exposure_time);
    io_flag(io, &o->accel_prior);
    io_flag(io, &o->fusion);
    io_real(io, &o->image_sigma_px);
    io_reals(io, o->accel_noise, 2);
    io_reals(io, o->jerk_noise, 2);
    io_real(io, &o->encoder_sigma_rad);
    io_real(io, &o->model_sigma_rad);
    io_real(io, &o->div_resid_px);
    io_int(io, &o->div_count, 1, I32_MAX);
    lindy_ctc_opts_t *c = &m->ctc;
    IO_ENUM(io, c->space, LINDY_CTC_LCS, LINDY_CTC_JOINT);
    io_real(io, &c->omega_radps);
    io_real(io, &c->zeta);
    io_real(io, &c->torque_scale);
    io_reals_cap(io, c->torque_limit_nm, WIRE_NQ, LINDY_NQ_MAX);
    io_real(io, &c->min_joint_cond);
    IO_ENUM(io, m->es_edges, LINDY_CYCLE_ES_MEASURED, LINDY_CYCLE_ES_ESTIMATE);
    /* the wire carries one frame a cycle: sequential acquisition only */
    IO_ENUM(io, m->acquisition, LINDY_CYCLE_SEQUENTIAL, LINDY_CYCLE_SEQUENTIAL);
    io_real(io, &m->gate_px);
    io_flag(io, &m->regrab);
    io_int(io, &m->ee_window, 0, LINDY_EE_RATE_MAX);
    lindy_sm_opts_t *s = &m->sm;
    io_reals_cap(io, s->torque_limit_nm, WIRE_NQ, LINDY_NQ_MAX);
    io_real(io, &s->torque_margin);
    io_reals(io, s->work_min, 4);
    io_reals(io, s->work_max, 4);
    io_real(io, &s->workspace_margin_m);
    io_real(io, &s->track_err_max_m);
    io_real(io, &s->track_err_max_rad);
    io_int(io, &s->camera_miss_max, 1, I32_MAX);
    io_real(io, &s->degraded_max_s);
    io_real(io, &s->setpoint_age_max_s);
    io_real(io, &s->late_gap_s);
    io_real(io, &s->period_s);
    io_real(io, &s->lateness_allow_s);
    io_real(io, &s->lateness_budget_s);
    io_real(io, &s->stop_s);
    io_real(io, &s->sto_timeout_s);
}

void pil_wire_io_model(pil_io_t *io, pil_wire_model_t *m)
{
    io_name(io, m->robot);
    io_u64(io, &m->params_digest);
    io_camera(io, &m->cam);
    io_traj(io, &m->traj);
    io_opts(io, m);
    io_i64(io, &m->period_us, 1, T_MAX);
    io_i64(io, &m->lead_us, 0, T_MAX);
    io_i64(io, &m->exposure_us, 1, T_MAX);
    io_i64(io, &m->duration_us, 1, T_MAX);
    io_real(io, &m->settle_s);
    io_real(io, &m->hold_s);
    io_real(io, &m->approach_min_s);
    io_real(io, &m->approach_accel);
}

void pil_wire_io_ack(pil_io_t *io, pil_wire_ack_t *a)
{
    io_int(io, &a->status, 0, PIL_E_COUNT - 1);
    io_int(io, &a->detail, -I32_MAX, I32_MAX);
    io_name(io, a->robot);
    io_u64(io, &a->params_digest);
    io_int(io, &a->real_bytes, 4, 8);
    io_int(io, &a->max_comp, 0, I32_MAX);
    io_int(io, &a->obs_max_window, 0, I32_MAX);
    io_int(io, &a->la_max_rows, 0, I32_MAX);
    io_int(io, &a->traj_max_waypoints, 0, I32_MAX);
    io_reals(io, a->undist, LINDY_CAMERA_UNDIST_TERMS);
    io_real(io, &a->undist_err_px);
    io_real(io, &a->traj_end_s);
    io_reals(io, a->start_pose, 4);
}

//---------------------------------------------------------------- one cycle

void pil_wire_io_step(pil_io_t *io, pil_wire_step_t *s)
{
    io_int(io, &s->events, 0, PIL_EV_BOOTED | PIL_EV_RAISE);
    io_i64(io, &s->booted_t_us, -T_MAX, T_MAX);
    io_int(io, &s->raise_cause, LINDY_CAUSE_NONE, LINDY_CAUSE_COUNT - 1);
    io_int(io, &s->raise_detail, -I32_MAX, I32_MAX);
    io_i64(io, &s->raise_t_us, -T_MAX, T_MAX);
    lindy_cycle_in_t *in = &s->in;
    io_i64(io, &in->t_us, -T_MAX, T_MAX);
    io_reals_cap(io, in->q, WIRE_NQ, LINDY_NQ_MAX);
    io_reals_cap(io, in->qd, WIRE_NQ, LINDY_NQ_MAX);
    io_reals_cap(io, in->tau_nm, WIRE_NQ, LINDY_NQ_MAX);
    io_int(io, &in->stale_mask, 0, (1 << WIRE_NQ) - 1);
    io_flag(io, &in->all_seen);
    io_flag(io, &in->drives_enabled);
    io_flag(io, &in->drives_off);
    io_flag(io, &in->drive_fault);
    io_int(io, &in->drive_node, 0, 127);
    io_i64(io, &in->sync_gap_us, 0, T_MAX);
    io_i64(io, &in->setpoint_age_us, 0, T_MAX);
    io_flag(io, &in->frame[0].present);
    io_long(io, &in->frame[0].cycle, -1, I32_MAX);
    io_int(io, &in->frame[0].window, 0, 0);
    io_int(io, &in->frame[0].x, 0, 1 << 16);
    io_int(io, &in->frame[0].y, 0, 1 << 16);
    io_int(io, &in->frame[0].w, in->frame[0].present ? 1 : 0, PIL_WIRE_MAX_SIDE);
    io_int(io, &in->frame[0].h, in->frame[0].present ? 1 : 0, PIL_WIRE_MAX_SIDE);
    io_i64(io, &in->frame[0].exposure_start_us, -T_MAX, T_MAX);
    io_i64(io, &in->frame[0].exposure_end_us, -T_MAX, T_MAX);
    if (in->frame[0].present) {
        const size_t n = (size_t)in->frame[0].w * (size_t)in->frame[0].h;
        if (io->w) put_bytes(io->w, in->frame[0].pixels, n);
        else if (!io->r->bad) in->frame[0].pixels = take(io->r, n); /* the step reads them in the receive buffer */
    } else if (io->r) {
        in->frame[0].pixels = NULL;
    }
    io_flag(io, &in->ee_valid);
    io_i64(io, &in->ee_t_us, -T_MAX, T_MAX);
    io_reals(io, in->ee_pose, 4);
    io_int(io, &in->nan_mask, 0, (1 << WIRE_NQ) - 1);
}

static void io_rc(pil_io_t *io, int *rc) { io_int(io, rc, LINDY_ERR_CAPACITY, LINDY_OK); }

static void io_law(pil_io_t *io, lindy_ctc_out_t *l)
{
    io_rc(io, &l->status);
    IO_ENUM(io, l->space, LINDY_CTC_LCS, LINDY_CTC_JOINT);
    io_reals_cap(io, l->tau, WIRE_NQ, LINDY_NQ_MAX);
    io_reals_cap(io, l->tau_idm, WIRE_NQ, LINDY_NQ_MAX);
    for (int i = 0; i < LINDY_NQ_MAX; i++) {
        if (i < WIRE_NQ) io_flag(io, &l->saturated[i]);
        else if (io->r) l->saturated[i] = 0;
    }
    io_int(io, &l->nsaturated, 0, WIRE_NQ);
    io_reals(io, l->pose_acc, LINDY_NPOSE);
    io_int(io, &l->ncv, 0, WIRE_NCV);
    io_reals_cap(io, l->omega, WIRE_NCV, LINDY_CTC_MAX_CV);
    io_real(io, &l->err_norm);
    io_real(io, &l->pos_err_m);
    io_real(io, &l->theta_err_rad);
}

static void io_meas(pil_io_t *io, lindy_ctc_meas_t *m)
{
    io_reals(io, m->x, LINDY_NPOSE);
    io_reals(io, m->xd, LINDY_NPOSE);
    io_reals_cap(io, m->q, WIRE_NQ, LINDY_NQ_MAX);
    io_reals_cap(io, m->qd, WIRE_NQ, LINDY_NQ_MAX);
    io_flag(io, &m->have_edges);
    io_reals_cap(io, m->edges, WIRE_NN, LINDY_CTC_NN);
    io_reals_cap(io, m->edges_d, WIRE_NN, LINDY_CTC_NN);
    io_int(io, &m->edge_legs, 0, (1 << WIRE_NQ) - 1);
    for (int i = 0; i < LINDY_MAX_LEGS; i++) {
        if (i < WIRE_NQ) io_int(io, &m->edge_rod[i], 0, 1);
        else if (io->r) m->edge_rod[i] = 0;
    }
    io_reals_cap(io, m->edge_off, WIRE_NN, LINDY_CTC_NN);
}

static void io_roi(pil_io_t *io, lindy_roipred_t *p)
{
    io_int(io, &p->leg, -1, LINDY_CYCLE_LEGS - 1);
    io_int(io, &p->rod, 0, 1);
    io_real(io, &p->d_m);
    io_int(io, &p->x, -(1 << 20), 1 << 20);
    io_int(io, &p->y, -(1 << 20), 1 << 20);
    io_int(io, &p->w, 0, PIL_WIRE_MAX_SIDE);
    io_int(io, &p->h, 0, PIL_WIRE_MAX_SIDE);
    io_reals(io, p->center_uv, 2);
    for (int i = 0; i < 2; i++) io_reals(io, p->pred[i], 3);
    for (int i = 0; i < 2; i++) io_reals(io, p->n[i], 3);
    io_int(io, &p->tried, 0, I32_MAX);
}

void pil_wire_io_out(pil_io_t *io, pil_wire_out_t *w)
{
    io_long(io, &w->k, 0, I32_MAX);
    lindy_cycle_out_t *o = &w->out;
    IO_ENUM(io, o->act, LINDY_ACT_NONE, LINDY_ACT_TORQUE_OFF);
    IO_ENUM(io, o->state_before, LINDY_SM_BOOT, LINDY_SM_FAULT);
    IO_ENUM(io, o->state_supervised, LINDY_SM_BOOT, LINDY_SM_FAULT);
    IO_ENUM(io, o->state, LINDY_SM_BOOT, LINDY_SM_FAULT);
    io_flag(io, &o->nan_guarded);
    io_flag(io, &o->nan_first);
    io_reals_cap(io, o->tau, WIRE_NQ, LINDY_NQ_MAX);
    io_law(io, &o->law);
    io_rc(io, &o->law_rc);
    io_rc(io, &o->obs_rc);
    io_meas(io, &o->meas);
    io_reals_cap(io, o->q, WIRE_NQ, LINDY_NQ_MAX);
    io_flag(io, &o->roi_request);
    io_flag(io, &o->roi_placed[0]);
    io_roi(io, &o->roi[0]);
    io_i64(io, &o->roi_start_us, -T_MAX, T_MAX);
    io_flag(io, &o->frame_fitted);
    io_rc(io, &o->frame_fit_rc);
    io_int(io, &o->frame_leg, -1, LINDY_CYCLE_LEGS - 1);
    io_int(io, &o->frame_sides, 0, 2);
    io_real(io, &o->frame_pred_err_px);
    io_int(io, &w->fault_cause, LINDY_CAUSE_NONE, LINDY_CAUSE_COUNT - 1);
    io_int(io, &w->fault_detail, -I32_MAX, I32_MAX);
}

void pil_wire_io_bye(pil_io_t *io, pil_wire_bye_t *b)
{
    io_long(io, &b->cycles, 0, I32_MAX);
    int s = (int)b->stack_used;
    io_int(io, &s, 0, I32_MAX);
    if (io->r) b->stack_used = (uint32_t)s;
}

void pil_wire_io_error(pil_io_t *io, pil_wire_error_t *e)
{
    io_int(io, &e->code, 1, PIL_E_COUNT - 1);
    io_int(io, &e->detail, -I32_MAX, I32_MAX);
}
