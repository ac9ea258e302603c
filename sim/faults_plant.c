/* The plant's fault injection on the joints, the platform and the camera's
 * scene: encoder_glitch, torque_saturation, tracking_divergence and occluder
 * (see faults.h; the other kinds are in faults.c). */
#include "faults.h"

#include <math.h>
#include <string.h>

#include "camera/camera_model.h"

#define DEG_PER_TURN 360.0

int lindy_faults_active_period(const lindy_faults_t *f, int i, int64_t t_us)
{
    if (!f || i < 0 || i >= f->n) return 0;
    /* one period when the section gives no duration: a single bad sample or output */
    const int64_t end = f->spec[i].duration_s > 0 ? f->end_us[i] : f->at_us[i] + f->period_us;
    return t_us >= f->at_us[i] && t_us < end;
}

static int targets(const lindy_fault_spec_t *s, int node) { return s->target == 0 || s->target == node; }

//---------------------------------------------------------------- encoder_glitch

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    for (int b = 0; b < 4; b++) p[b] = (uint8_t)(v >> (8 * b));
}

/* Joint degrees as position-actual increments of drive drv (0x6064 counts
 * motor increments), rounded. */
static int64_t glitch_increments(const lindy_drive402_t *drv, double deg)
{
    return (int64_t)llround(deg / DEG_PER_TURN * drv->gear_ratio * drv->counts_per_rev);
}

void lindy_faults_tpdo_edit(void *user, const lindy_drive402_t *drv, lindy_co_frame_t *frame, int64_t now_us)
{
    lindy_faults_t *f = user;
    if (!f || !drv || !frame) return;
    /* TPDO1 of this drive: statusword, then the position actual from byte 2 */
    if (frame->cob_id != LINDY_CO_COB_TPDO1 + drv->node_id || frame->dlc != 6) return;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (s->kind != LINDY_FAULT_ENCODER_GLITCH || !targets(s, drv->node_id) || !lindy_faults_active_period(f, i, now_us))
            continue;
        /* unsigned: the counter wraps as the drive's int32 does, without signed overflow */
        const uint32_t pos = get_u32(&frame->data[2]) + (uint32_t)glitch_increments(drv, s->magnitude_deg);
        put_u32(&frame->data[2], pos);
        f->cnt[i].glitched++;
    }
}

//---------------------------------------------------------------- torque_saturation

double lindy_faults_torque(lindy_faults_t *f, const lindy_drive402_t *drv, double tau_nm, int64_t t_us)
{
    if (!f || !drv) return tau_nm;
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (s->kind != LINDY_FAULT_TORQUE_SATURATION || !targets(s, drv->node_id) || !lindy_faults_active(f, i, t_us))
            continue;
        const double cap = s->limit_frac * drv->peak_nm * drv->gear_ratio, excess = fabs(tau_nm) - cap;
        if (!(excess > 0)) continue;
        tau_nm = tau_nm > 0 ? cap : -cap;
        f->cnt[i].capped++;
        if (excess > f->cnt[i].cap_excess_nm) f->cnt[i].cap_excess_nm = excess;
    }
    return tau_nm;
}

//---------------------------------------------------------------- tracking_divergence

int lindy_faults_ee_force(lindy_faults_t *f, int64_t t_us, double force[3])
{
    int on = 0;
    force[0] = force[1] = force[2] = 0.0;
    for (int i = 0; f && i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (s->kind != LINDY_FAULT_TRACKING_DIVERGENCE || !lindy_faults_active(f, i, t_us)) continue;
        double dir[3];
        lindy_fault_direction(s, dir);
        for (int k = 0; k < 3; k++) force[k] += s->force_n * dir[k];
        f->cnt[i].pushed++;
        on = 1;
    }
    return on;
}

void lindy_faults_plant(lindy_faults_t *f, lindy_plant_t *pl, int64_t t_us)
{
    if (!f || !pl) return;
    /* payload_change: once, at the first physics step at or after at_s, in file order */
    for (int i = 0; i < f->n; i++) {
        const lindy_fault_spec_t *s = &f->spec[i];
        if (s->kind != LINDY_FAULT_PAYLOAD_CHANGE || f->done[i] || t_us < f->at_us[i]) continue;
        f->done[i] = 1;
        if (lindy_plant_set_payload(pl, s->mass_kg, s->izz_kgm2, NULL, 0) == 0) {
            f->fired_us[i] = t_us;
            f->cnt[i].fired++;
        } else {
            f->cnt[i].refused++;
        }
    }
    int any = 0;
    for (int i = 0; i < f->n && !any; i++) any = f->spec[i].kind == LINDY_FAULT_TRACKING_DIVERGENCE;
    if (!any) return;
    double force[3];
    (void)lindy_faults_ee_force(f, t_us, force);
    lindy_plant_set_ee_force(pl, force);
}

//---------------------------------------------------------------- occluder

/* The largest |x| and |y| of the normalized undistorted coordinates on the
 * sensor's outline (the outer edges of its border pixels): with a radial
 * distortion that is monotonic over the sensor (the renderer's condition)
 * the whole image lies within them. */
static int extent_at(const lindy_camera_params_t *cam, double u, double v, double *xmax, double *ymax)
{
    double xy[2];
    if (lindy_cam_pixel_to_norm(cam, u, v, xy) != 0) return -1;
    *xmax = fmax(*xmax, fabs(xy[0]));
    *ymax = fmax(*ymax, fabs(xy[1]));
    return 0;
}

static int image_extent(const lindy_camera_params_t *cam, double *xmax, double *ymax)
{
    const double lo = -0.5, right = cam->width_px - 0.5, bottom = cam->height_px - 0.5;
    *xmax = *ymax = 0.0;
    for (int i = 0; i <= cam->width_px; i++)
        if (extent_at(cam, lo + i, lo, xmax, ymax) || extent_at(cam, lo + i, bottom, xmax, ymax)) return -1;
    for (int j = 0; j <= cam->height_px; j++)
        if (extent_at(cam, lo, lo + j, xmax, ymax) || extent_at(cam, right, lo + j, xmax, ymax)) return -1;
    return 0;
}

/* Camera coordinates to the base frame: p = R c + pos. */
static void to_base(const lindy_camera_params_t *cam, const double c[3], double p[3])
{
    for (int i = 0; i < 3; i++)
        p[i] = (double)cam->rot[3 * i] * c[0] + (double)cam->rot[3 * i + 1] * c[1] + (double)cam->rot[3 * i + 2] * c[2] +
               (double)cam->pos_m[i];
}

int lindy_faults_occluder_path(const lindy_camera_params_t *cam, lindy_fault_occluder_path_t *path)
{
    if (!cam || !path) return -1;
    double xmax, ymax;
    if (image_extent(cam, &xmax, &ymax) != 0) return -1;
    const double z = LINDY_FAULT_OCCLUDER_DEPTH_M, r = LINDY_FAULT_OCCLUDER_RADIUS_M;
    /* three radii beyond the border: out of the image with its blur, whatever the
     * angle at which the lens sees the rod's side */
    const double x0 = z * xmax + 3.0 * r, y0 = z * ymax + 3.0 * r;
    const double c0[3] = { -x0, -y0, z }, c1[3] = { -x0, y0, z }, c2[3] = { x0, -y0, z };
    double end[3];
    to_base(cam, c0, path->p0);
    to_base(cam, c1, path->p1);
    to_base(cam, c2, end);
    for (int k = 0; k < 3; k++) path->travel[k] = end[k] - path->p0[k];
    return 0;
}

int lindy_faults_occluder_bodies(void *user, int64_t t_us, lindy_cam_body_t *out, int cap)
{
    lindy_faults_t *f = user;
    if (!f || !out) return 0;
    int n = 0;
    for (int i = 0; i < f->n && n < cap; i++) {
        if (f->spec[i].kind != LINDY_FAULT_OCCLUDER) continue;
        /* the crossing's progress, held at its ends: waiting out of sight before and after (a
         * crossing shorter than a microsecond is a jump from one end to the other) */
        const int64_t span = f->end_us[i] - f->at_us[i];
        double u = span > 0 ? (double)(t_us - f->at_us[i]) / (double)span : t_us >= f->at_us[i];
        u = u < 0 ? 0 : u > 1 ? 1 : u;
        const lindy_fault_occluder_path_t *p = &f->occ[i];
        for (int k = 0; k < 3; k++) {
            out[n].p0[k] = p->p0[k] + u * p->travel[k];
            out[n].p1[k] = p->p1[k] + u * p->travel[k];
        }
        out[n].radius = LINDY_FAULT_OCCLUDER_RADIUS_M;
        n++;
    }
    return n;
}
