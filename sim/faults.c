/* The plant's fault injection (see faults.h). */
#include "faults.h"

#include <math.h>
#include <string.h>

#define GOLDEN 0x9E3779B97F4A7C15ull

/* splitmix64's finalizer of x + GOLDEN. */
static uint64_t mix(uint64_t x)
{
    uint64_t z = x + GOLDEN;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

uint64_t lindy_faults_hash(uint64_t seed, uint64_t fault, uint64_t period, uint64_t index)
{
    return mix(mix(mix(mix(seed) ^ fault) ^ period) ^ index);
}

double lindy_faults_uniform(uint64_t h) { return (double)(h >> 11) * (1.0 / 9007199254740992.0); }

int lindy_faults_init(lindy_faults_t *f, const lindy_fault_spec_t *spec, int n, uint64_t seed, int64_t period_us)
{
    if (!f || n < 0 || n > LINDY_FAULT_MAX || (n > 0 && !spec) || period_us <= 0) return -1;
    memset(f, 0, sizeof *f);
    for (int i = 0; i < n; i++) {
        int key;
        if (lindy_fault_check(&spec[i], &key, NULL, 0) != 0) return -1;
        f->spec[i] = spec[i];
        f->at_us[i] = (int64_t)llround(spec[i].at_s * 1e6);
        f->end_us[i] = spec[i].duration_s > 0 ? f->at_us[i] + (int64_t)llround(spec[i].duration_s * 1e6) : INT64_MAX;
        f->fired_us[i] = -1;
    }
    f->n = n;
    f->seed = seed;
    f->period_us = period_us;
    f->rank_period = INT64_MIN;
    return 0;
}

int lindy_faults_active(const lindy_faults_t *f, int i, int64_t t_us)
{
    if (!f || i < 0 || i >= f->n) return 0;
    return t_us >= f->at_us[i] && t_us < f->end_us[i];
}

int lindy_faults_nan_mask(const lindy_faults_t *f, int64_t t_us, int nmotor)
{
    int mask = 0;
    if (!f) return 0;
    for (int i = 0; i < f->n; i++) {
        if (f->spec[i].kind != LINDY_FAULT_NAN_TORQUE || !lindy_faults_active_period(f, i, t_us)) continue;
        for (int m = 0; m < nmotor && m < 31; m++)
            if (f->spec[i].target == 0 || f->spec[i].target == m + 1) mask |= 1 << m;
    }
    return mask;
}

static int has_kind(const lindy_faults_t *f, int kind)
{
    for (int i = 0; i < f->n; i++)
        if (f->spec[i].kind == kind) return 1;
    return 0;
}

static int64_t period_of(const lindy_faults_t *f, int64_t t_us)
{
    return t_us >= 0 ? t_us / f->period_us : -((-t_us + f->period_us - 1) / f->period_us);
}

//---------------------------------------------------------------- drives and bus

int lindy_faults_drives(lindy_faults_t *f, lindy_drive402_t *drv, int n, int64_t now_us)
{
    if (!f || !drv || n < 0) return 0;
    int faulted = 0;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (s->kind != LINDY_FAULT_DRIVE_FAULT || f->done[i] || now_us < f->at_us[i]) continue;
        f->done[i] = 1;
        f->fired_us[i] = now_us;
        for (int d = 0; d < n; d++) {
            if (s->target != 0 && s->target != d + 1) continue;
            int rc = lindy_drive402_inject_fault(&drv[d], LINDY_DRIVE402_ERR_OVERCURRENT, now_us);
            if (rc == 0) {
                f->cnt[i].fired++;
                faulted++;
            } else {
                f->cnt[i].refused++;
            }
        }
    }
    return faulted;
}

/* The node of a PDO's COB-ID (TPDO1..4 0x180.., RPDO1..4 0x200.. up to 0x57F), 0 for any other frame. */
static int pdo_node(uint16_t cob)
{
    int node = cob & 0x7F;
    return cob >= 0x180 && cob <= 0x57F && node != 0 ? node : 0;
}

static void count_drop(lindy_fault_counters_t *c, lindy_drive_bus_dir_t dir)
{
    if (dir == LINDY_DRIVE_BUS_RX) c->rx_dropped++;
    else c->tx_dropped++;
}

/* The frame's rank among those of its COB-ID and direction in this period
 * (0 for the first), counted once per frame whatever the faults. */
static uint64_t frame_rank(lindy_faults_t *f, lindy_drive_bus_dir_t dir, uint16_t cob, int64_t now_us)
{
    const int64_t p = period_of(f, now_us);
    if (p != f->rank_period) {
        memset(f->rank, 0, sizeof f->rank);
        f->rank_period = p;
    }
    uint8_t *r = &f->rank[dir == LINDY_DRIVE_BUS_TX][cob & LINDY_CO_COB_ID_MAX];
    const uint64_t k = *r;
    if (*r < UINT8_MAX) (*r)++;
    return k;
}

int lindy_faults_can_filter(void *user, lindy_drive_bus_dir_t dir, const lindy_co_frame_t *frame, int64_t now_us)
{
    lindy_faults_t *f = user;
    if (!f || !frame) return 1;
    const uint64_t rank = frame_rank(f, dir, frame->cob_id, now_us);
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if ((s->kind != LINDY_FAULT_BUS_SILENCE && s->kind != LINDY_FAULT_CAN_DROP) || !lindy_faults_active(f, i, now_us))
            continue;
        if (s->kind == LINDY_FAULT_BUS_SILENCE) {
            count_drop(&f->cnt[i], dir);
            return 0;
        }
        int node = pdo_node(frame->cob_id);
        if (node == 0 || (s->target != 0 && node != s->target)) continue;
        f->cnt[i].seen++;
        uint64_t index = (uint64_t)(frame->cob_id & LINDY_CO_COB_ID_MAX) | ((uint64_t)dir << 12) | (rank << 13);
        uint64_t h = lindy_faults_hash(f->seed, (uint64_t)s->number, (uint64_t)period_of(f, now_us), index);
        if (lindy_faults_uniform(h) < s->rate) {
            count_drop(&f->cnt[i], dir);
            return 0;
        }
    }
    return 1;
}

//---------------------------------------------------------------- camera

/* Whether the window of v shows the rod of occluder fault i (body nplant + its rank among the occluders). */
static int shows_occluder(const lindy_faults_t *f, int i, const lindy_camlink_view_t *v)
{
    int rank = 0;
    for (int j = 0; j < i; j++) rank += f->spec[j].kind == LINDY_FAULT_OCCLUDER;
    const int b = v->nplant + rank;
    return b >= 0 && b < 32 && lindy_camlink_view_shows(v, 1u << b) == 1;
}

int lindy_faults_occluder(void *user, const lindy_camlink_view_t *v)
{
    lindy_faults_t *f = user;
    if (!f || !v) return 0;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        /* the exposure [t0, t1] overlaps the window [at, end) */
        if (v->t0_us >= f->end_us[i] || v->t1_us < f->at_us[i]) continue;
        if (s->kind == LINDY_FAULT_OCCLUDER) {
            f->cnt[i].crossed += (uint64_t)shows_occluder(f, i, v);
            continue;
        }
        if (s->kind != LINDY_FAULT_OCCLUSION) continue;
        int covered = s->target == 0;
        if (!covered) {
            uint32_t rods = 3u << (2 * (s->target - 1)); /* bodies 2i, 2i + 1: the rods of leg i */
            covered = lindy_camlink_view_shows(v, rods) == 1;
        }
        if (covered) {
            f->cnt[i].occluded++;
            return 1;
        }
    }
    return 0;
}

void lindy_faults_corrupt(lindy_roi_frame_t *fr, int mode)
{
    if (!fr) return;
    switch (mode) {
    case LINDY_FAULT_CORRUPT_WIDTH: fr->w = 0; break;
    case LINDY_FAULT_CORRUPT_EXPOSURE: fr->exposure_end_us = fr->exposure_start_us - 1; break;
    default: fr->h = (int16_t)(fr->h ^ 0x100); break;
    }
}

const lindy_roi_frame_t *lindy_faults_camera_out(lindy_faults_t *f, const lindy_roi_frame_t *fr)
{
    if (!f || !fr) return fr;
    const int64_t t = fr->timestamp_us;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (!lindy_faults_active(f, i, t)) continue;
        if (s->kind == LINDY_FAULT_CAMERA_BLACKOUT) {
            f->cnt[i].withheld++;
            return NULL;
        }
        if (s->kind != LINDY_FAULT_FRAME_CORRUPT) continue;
        f->cnt[i].seen++;
        const uint64_t p = (uint64_t)period_of(f, t);
        if (lindy_faults_uniform(lindy_faults_hash(f->seed, (uint64_t)s->number, p, (uint64_t)fr->seq)) >= s->rate)
            continue;
        /* the mode: a second draw, keyed apart from the first by the index's top bit */
        const uint64_t hm = lindy_faults_hash(f->seed, (uint64_t)s->number, p, (uint64_t)fr->seq | (1ull << 63));
        const int mode = (int)(hm % LINDY_FAULT_CORRUPT_NMODES);
        f->scratch = *fr;
        lindy_faults_corrupt(&f->scratch, mode);
        f->cnt[i].corrupted++;
        f->cnt[i].by_mode[mode]++;
        return &f->scratch;
    }
    return fr;
}

//---------------------------------------------------------------- set-up and report

int lindy_faults_attach(lindy_faults_t *f, lindy_drive_bus_t *bus, lindy_camlink_t *cam)
{
    if (!f) return 0;
    if (bus && (has_kind(f, LINDY_FAULT_CAN_DROP) || has_kind(f, LINDY_FAULT_BUS_SILENCE)))
        lindy_drive_bus_set_filter(bus, lindy_faults_can_filter, f);
    if (bus && has_kind(f, LINDY_FAULT_ENCODER_GLITCH)) lindy_drive_bus_set_editor(bus, lindy_faults_tpdo_edit, f);
    if (!cam) return 0;
    if (has_kind(f, LINDY_FAULT_OCCLUSION) || has_kind(f, LINDY_FAULT_OCCLUDER))
        lindy_camlink_set_occluder(cam, lindy_faults_occluder, f);
    if (!has_kind(f, LINDY_FAULT_OCCLUDER)) return 0;
    f->nocc = 0;
    for (int i = 0; i < f->n; i++) {
        if (f->spec[i].kind != LINDY_FAULT_OCCLUDER) continue;
        if (lindy_faults_occluder_path(lindy_camlink_camera(cam), &f->occ[i]) != 0) return -1;
        f->nocc++;
    }
    lindy_camlink_set_bodies(cam, lindy_faults_occluder_bodies, f);
    return 0;
}

static void print_window(const lindy_faults_t *f, int i, FILE *out)
{
    const lindy_fault_spec_t *s = &f->spec[i];
    fprintf(out, "  fault.%d %s at %.4f s", s->number, lindy_fault_kind_name(s->kind), s->at_s);
    if (s->kind == LINDY_FAULT_DRIVE_FAULT) return;
    if (s->duration_s > 0) fprintf(out, " for %.4f s", s->duration_s);
    else if (s->kind == LINDY_FAULT_NAN_TORQUE || s->kind == LINDY_FAULT_ENCODER_GLITCH) fprintf(out, " for one period");
    else fprintf(out, " to the end");
}

void lindy_faults_print(const lindy_faults_t *f, FILE *out)
{
    if (!f || !out) return;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        const lindy_fault_counters_t *c = &f->cnt[i];
        char target[8];
        snprintf(target, sizeof target, "%s", s->target ? "" : "all");
        if (s->target) snprintf(target, sizeof target, "%d", s->target);
        print_window(f, i, out);
        switch (s->kind) {
        case LINDY_FAULT_DRIVE_FAULT:
            if (f->fired_us[i] < 0) fprintf(out, ": not reached\n");
            else
                fprintf(out, ": node %s, EMCY 0x%04x at %.4f s, drives faulted %llu, already in Fault %llu\n", target,
                        LINDY_DRIVE402_ERR_OVERCURRENT, 1e-6 * (double)f->fired_us[i], (unsigned long long)c->fired,
                        (unsigned long long)c->refused);
            break;
        case LINDY_FAULT_CAN_DROP:
            fprintf(out, ": node %s, rate %g, PDOs seen %llu, dropped received %llu, dropped sent %llu\n", target,
                    s->rate, (unsigned long long)c->seen, (unsigned long long)c->rx_dropped,
                    (unsigned long long)c->tx_dropped);
            break;
        case LINDY_FAULT_BUS_SILENCE:
            fprintf(out, ": frames dropped received %llu, sent %llu\n", (unsigned long long)c->rx_dropped,
                    (unsigned long long)c->tx_dropped);
            break;
        case LINDY_FAULT_CAMERA_BLACKOUT:
            fprintf(out, ": frames withheld %llu\n", (unsigned long long)c->withheld);
            break;
        case LINDY_FAULT_OCCLUSION:
            fprintf(out, ": leg %s, frames covered %llu\n", target, (unsigned long long)c->occluded);
            break;
        case LINDY_FAULT_FRAME_CORRUPT:
            fprintf(out, ": rate %g, frames seen %llu, corrupted %llu (width %llu, exposure %llu, height %llu)\n",
                    s->rate, (unsigned long long)c->seen, (unsigned long long)c->corrupted,
                    (unsigned long long)c->by_mode[0], (unsigned long long)c->by_mode[1],
                    (unsigned long long)c->by_mode[2]);
            break;
        case LINDY_FAULT_ENCODER_GLITCH:
            fprintf(out, ": node %s, %+g deg, TPDO1 frames altered %llu\n", target, s->magnitude_deg,
                    (unsigned long long)c->glitched);
            break;
        case LINDY_FAULT_TORQUE_SATURATION:
            fprintf(out, ": node %s, cap %g of the peak, torque clipped %llu times, at most by %.3f Nm\n", target,
                    s->limit_frac, (unsigned long long)c->capped, c->cap_excess_nm);
            break;
        case LINDY_FAULT_TRACKING_DIVERGENCE:
            fprintf(out, ": %g N along %c%c, physics steps pushed %llu\n", s->force_n, s->sign < 0 ? '-' : '+',
                    'x' + s->axis, (unsigned long long)c->pushed);
            break;
        case LINDY_FAULT_OCCLUDER:
            fprintf(out, ": frames showing the rod %llu\n", (unsigned long long)c->crossed);
            break;
        case LINDY_FAULT_PAYLOAD_CHANGE:
            fprintf(out, ": payload %g kg, %g kg m^2, set %llu, refused %llu (an inertia the tool cannot have)", s->mass_kg,
                    s->izz_kgm2, (unsigned long long)c->fired, (unsigned long long)c->refused);
            if (c->fired) fprintf(out, " at %.6f s", 1e-6 * (double)f->fired_us[i]);
            fprintf(out, "\n");
            break;
        default: fprintf(out, ": applied by the controller\n"); break;
        }
    }
}
