/* The whole sensor's view for lindy-video; see video_scene.h. */
#include "video_scene.h"

#include <math.h>
#include <string.h>

#include "vision/rod.h"
#include "wire_pose.h"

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
    /* a four-axis robot's X4 (hal/wire_pose.h); another robot's pose is refused */
    double x[4], xd[4], xdd[4];
    if (lindy_wire_to_x4(g->pose, x) || lindy_wire_to_x4(g->pose_vel, xd) || lindy_wire_to_x4(g->pose_acc, xdd)) return -1;
    for (int i = 0; i < 4; i++) {
        pose[i] = x[i] + dt * xd[i] + 0.5 * dt * dt * xdd[i];
        if (!isfinite(pose[i])) return -1;
    }
    return 0;
}

static double dist(const lindy_real_t *a, const lindy_real_t *b)
{
    double d = 0;
    for (int c = 0; c < 3; c++) d += ((double)a[c] - (double)b[c]) * ((double)a[c] - (double)b[c]);
    return sqrt(d);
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
        for (int r = 0; r < lindy_rod_count(m, l); r++) {
            lindy_real_t a[3], b[3];
            lindy_rod_points(m, k, l, r, a, b);
            capsule(s, a, b, (double)m->p.leg[l].rod_radius_m);
        }
    for (int l = 0; l < m->nleg; l++) {
        if (lindy_rod_count(m, l) > 0)
            capsule(s, k->ke[m->leg_ke[l][0]].a, k->ke[m->leg_ke[l][1]].a, LINDY_VIDEO_ARM_RADIUS_M);
        else /* the screw leg's shaft, base to B */
            capsule(s, k->ke[m->leg_ke[l][0]].a, k->b[l], (double)m->p.leg[l].rod_radius_m);
    }
    /* the nacelle: its two central bars (the rotating elements, from their input point along x by their
     * length) and the lateral bars joining their ends, the pairing that closes the shorter outline */
    lindy_real_t end[2][2][3];
    int nbar = 0;
    for (int e = 0; e < m->nke; e++) {
        const lindy_ke_desc_t *d = &m->ke[e];
        if (d->role != LINDY_ROLE_NACELLE || d->dir_sign == 0 || !(d->length > 0)) continue;
        if (nbar == 2) {
            nbar = 3;
            break;
        }
        for (int c = 0; c < 3; c++) {
            end[nbar][0][c] = k->ke[e].a[c];
            end[nbar][1][c] = k->ke[e].a[c] + d->length * k->ke[e].x[c];
        }
        nbar++;
    }
    if (nbar == 2) {
        const double straight = dist(end[0][0], end[1][0]) + dist(end[0][1], end[1][1]);
        const double crossed = dist(end[0][0], end[1][1]) + dist(end[0][1], end[1][0]);
        const int swap = crossed < straight;
        capsule(s, end[0][0], end[0][1], LINDY_VIDEO_NACELLE_RADIUS_M);
        capsule(s, end[1][0], end[1][1], LINDY_VIDEO_NACELLE_RADIUS_M);
        capsule(s, end[0][0], end[1][swap], LINDY_VIDEO_NACELLE_RADIUS_M);
        capsule(s, end[0][1], end[1][1 - swap], LINDY_VIDEO_NACELLE_RADIUS_M);
    } else {
        /* another nacelle layout: the outline through the legs' ends */
        for (int l = 0; l < m->nleg; l++) capsule(s, k->b[l], k->b[(l + 1) % m->nleg], LINDY_VIDEO_NACELLE_RADIUS_M);
    }
    return 0;
}
