/* The PIL figures: target against shadow, instruction counts, ctl.json; see pil_host.h. */
#include "pil_host.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static int same(lindy_real_t a, lindy_real_t b) { return memcmp(&a, &b, sizeof a) == 0; }

static int same_n(const lindy_real_t *a, const lindy_real_t *b, int n)
{
    for (int i = 0; i < n; i++)
        if (!same(a[i], b[i])) return 0;
    return 1;
}

/* |a - b|, with a NaN on one side only an infinite difference (and on both, none) */
static double diff(lindy_real_t a, lindy_real_t b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b) ? 0.0 : INFINITY;
    return fabs((double)a - (double)b);
}

void lindy_pil_compare(lindy_pil_diff_t *d, long k, const lindy_cycle_out_t *o, const lindy_cycle_out_t *so)
{
    d->cycles++;
    double tau = 0;
    for (int i = 0; i < LINDY_NQ_MAX; i++) tau = fmax(tau, diff(o->tau[i], so->tau[i]));
    if (tau > d->tau_max_nm || (d->tau_max_cycle < 0 && tau > 0)) {
        d->tau_max_nm = tau;
        d->tau_max_cycle = k;
    }
    double pos = 0, vel = 0;
    for (int i = 0; i < 3; i++) {
        pos += diff(o->meas.x[i], so->meas.x[i]) * diff(o->meas.x[i], so->meas.x[i]);
        vel += diff(o->meas.xd[i], so->meas.xd[i]) * diff(o->meas.xd[i], so->meas.xd[i]);
    }
    d->pos_max_m = fmax(d->pos_max_m, sqrt(pos));
    d->vel_max_mps = fmax(d->vel_max_mps, sqrt(vel));
    d->rot_max_rad = fmax(d->rot_max_rad, diff(o->meas.x[3], so->meas.x[3]));
    if (o->act != so->act || o->state_before != so->state_before || o->state_supervised != so->state_supervised ||
        o->state != so->state)
        d->state_cycles++;
    if (o->roi_request != so->roi_request || o->roi_placed[0] != so->roi_placed[0] || o->roi[0].x != so->roi[0].x ||
        o->roi[0].y != so->roi[0].y || o->roi[0].w != so->roi[0].w || o->roi[0].h != so->roi[0].h ||
        o->roi_start_us != so->roi_start_us)
        d->roi_cycles++;
    if (o->frame_fitted != so->frame_fitted || o->frame_fit_rc != so->frame_fit_rc || o->frame_leg != so->frame_leg ||
        o->frame_sides != so->frame_sides)
        d->fit_cycles++;
    if (o->law_rc != so->law_rc || o->obs_rc != so->obs_rc || o->nan_guarded != so->nan_guarded) d->rc_cycles++;
    if (same_n(o->tau, so->tau, LINDY_NQ_MAX) && same_n(o->meas.x, so->meas.x, 4) && same_n(o->meas.xd, so->meas.xd, 4))
        d->identical++;
    else if (d->first_diff_cycle < 0)
        d->first_diff_cycle = k;
}

static int cmp_u64(const void *a, const void *b)
{
    const unsigned long long x = *(const unsigned long long *)a, y = *(const unsigned long long *)b;
    return x < y ? -1 : x > y;
}

long lindy_pil_read_counts(const char *path, unsigned long long *max, unsigned long long *p50)
{
    *max = *p50 = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return -1;
    long n = 0, cap = 0;
    unsigned long long *v = NULL;
    unsigned char b[8];
    while (fread(b, 1, sizeof b, f) == sizeof b) {
        if (n == cap) {
            cap = cap ? 2 * cap : 4096;
            unsigned long long *nv = realloc(v, (size_t)cap * sizeof *v);
            if (!nv) break;
            v = nv;
        }
        unsigned long long x = 0;
        for (int i = 0; i < 8; i++) x |= (unsigned long long)b[i] << (8 * i);
        v[n++] = x;
    }
    fclose(f);
    if (n > 0) {
        qsort(v, (size_t)n, sizeof *v, cmp_u64);
        *max = v[n - 1];
        *p50 = v[(n - 1) / 2];
    }
    free(v);
    return n;
}

/* A message of ours as a JSON string body: no quote or backslash survives. */
static void json_text(FILE *f, const char *s)
{
    for (; *s; s++) fputc(*s == '"' || *s == '\\' ? '\'' : (unsigned char)*s < 0x20 ? ' ' : *s, f);
}

void lindy_pil_json(const lindy_pil_t *p, FILE *f)
{
    const lindy_pil_diff_t *d = &p->d;
    fprintf(f, "\"pil\": {\"target\": \"%s\", \"board\": \"%s\", \"channel\": \"semihosting pipes\", \"cycles\": %ld, "
               "\"instr_windows\": %ld, \"instr_per_cycle_max\": %llu, \"instr_per_cycle_p50\": %llu, "
               "\"stack_used_bytes\": %ld, ",
            p->target, p->board, d->cycles, p->windows, p->instr_max, p->instr_p50, p->stack_used);
    fprintf(f, "\"tau_diff_max_nm\": %.6g, \"tau_diff_max_cycle\": %ld, \"pose_diff_max_m\": %.6g, "
               "\"pose_diff_max_rad\": %.6g, \"vel_diff_max_mps\": %.6g, \"state_diff_cycles\": %ld, "
               "\"roi_diff_cycles\": %ld, \"fit_diff_cycles\": %ld, \"rc_diff_cycles\": %ld, \"identical_cycles\": %ld, "
               "\"first_diff_cycle\": %ld, ",
            d->tau_max_nm, d->tau_max_cycle, d->pos_max_m, d->rot_max_rad, d->vel_max_mps, d->state_cycles, d->roi_cycles,
            d->fit_cycles, d->rc_cycles, d->identical, d->first_diff_cycle);
    fprintf(f, "\"model_undist_diff\": %.6g, \"model_traj_end_diff_s\": %.6g, \"model_start_pose_diff\": %.6g, ",
            p->undist_diff, p->traj_end_diff_s, p->start_pose_diff);
    fprintf(f, "\"failed\": %s, \"error_cycle\": %ld, \"error\": \"", p->failed ? "true" : "false", p->err_cycle);
    json_text(f, p->err);
    fprintf(f, "\", \"errors\": {");
    for (int c = 1, n = 0; c < PIL_E_COUNT; c++)
        if (p->errors[c]) fprintf(f, "%s\"%s\": %ld", n++ ? ", " : "", pil_wire_err_name(c), p->errors[c]);
    fprintf(f, "}, \"target_exit\": %d, \"wall_s\": %.2f}", p->target_exit, p->wall_s);
}
