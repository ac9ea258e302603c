/* The whole sensor's view for lindy-video; see video_scene.h. */
#include "video_scene.h"

#include <math.h>
#include <string.h>

#include "vision/rod.h"

int lindy_video_truth_pose(const lindy_ground_truth_t *gt, long ngt, int64_t t_us, double pose[4])
{
    if (ngt < 1) return -1;
    long lo = 0, hi = ngt - 1;
    /* the last sample at or before t */
    while (lo < hi) {
        const long mid = lo + (hi - lo + 1) / 2;
        if (gt[mid].timestamp_us <= t_us) lo = mid;
        else hi = mid - 1;
    }
    const lindy_ground_truth_t *g = &gt[lo];
    const double dt = g->timestamp_us <= t_us ? 1e-6 * (double)(t_us - g->timestamp_us) : 0;
    for (int i = 0; i < 4; i++) {
        pose[i] = g->pose[i] + dt * g->pose_vel[i] + 0.5 * dt * dt * g->pose_acc[i];
        if (!isfinite(pose[i])) return -1;
    }
    return 0;
}

static void capsule(lindy_cam_snapshot_t *s, const lindy_real_t *p0, const lindy_real_t *p1, double radius)
{
    if (s->nbody >= LINDY_CAM_MAX_BODIES) return;
    lindy_cam_body_t *b = &s->body[s->nbody++];
    for (int c = 0; c < 3; c++) {
        b->p0[c] = (double)p0[c];
        b->p1[c] = (double)p1[c];
    }
    b->radius = radius;
}

int lindy_video_scene(const lindy_model_t *m, const double pose[4], double t_s, lindy_kin_t *k, lindy_cam_snapshot_t *s)
{
    lindy_real_t x[4];
    for (int i = 0; i < 4; i++) x[i] = (lindy_real_t)pose[i];
    if (lindy_kin_ikm(m, x, k) != LINDY_OK) return -1;
    memset(s, 0, sizeof *s);
    s->t_s = t_s;
    for (int l = 0; l < m->nleg; l++)
        for (int r = 0; r < 2; r++) {
            lindy_real_t a[3], b[3];
            lindy_rod_points(m, k, l, r, a, b);
            capsule(s, a, b, (double)m->p.leg[l].rod_radius_m);
        }
    for (int l = 0; l < m->nleg; l++) {
        capsule(s, k->ke[m->leg_ke[l][0]].a, k->ke[m->leg_ke[l][1]].a, LINDY_VIDEO_ARM_RADIUS_M);
        capsule(s, k->b[l], k->b[(l + 1) % m->nleg], LINDY_VIDEO_NACELLE_RADIUS_M);
    }
    return 0;
}
