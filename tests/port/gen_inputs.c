/* Host generator of the golden-vector inputs (port_inputs.h): poses for the
 * kinematic and dynamic cases, and a lockstep run of the Quattro along a
 * small circle in which every 2 ms cycle's ROI is rendered by the plant's
 * camera (sim/camera/render.h, blur and noise on) at the true pose of that
 * instant, with the encoders and the reference of the same instant.
 * Writes C source to the file named by argv[1]. */
#define _GNU_SOURCE
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "camera/camera_model.h"
#include "camera/render.h"
#include "kin/kin.h"
#include "port_inputs.h"

static const double k_radius_m = 0.03, k_period_s = 0.25, k_theta_amp = 0.1;

static uint64_t bits(double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    return u;
}

/* The lockstep trajectory: a circle about home in the horizontal plane with a
 * sinusoidal nacelle rotation, and its first two derivatives. */
static void traj(const double home[4], double t, double x[4], double xd[4], double xdd[4])
{
    const double w = 2 * M_PI / k_period_s, s = sin(w * t), c = cos(w * t);
    const double r = k_radius_m;
    x[0] = home[0] + r * (c - 1); xd[0] = -r * w * s; xdd[0] = -r * w * w * c;
    x[1] = home[1] + r * s;       xd[1] = r * w * c;  xdd[1] = -r * w * w * s;
    x[2] = home[2];               xd[2] = 0;          xdd[2] = 0;
    x[3] = home[3] + k_theta_amp * s; xd[3] = k_theta_amp * w * c; xdd[3] = -k_theta_amp * w * w * s;
}

/* Rod `rod` of leg `leg` at the pose held in k: the parallelogram bar from the
 * elbow to B, offset half the rod spacing along the leg axis. */
static void rod_ends(const lindy_model_t *m, const lindy_kin_t *k, int leg, int rod, double upper[3], double lower[3])
{
    const int e = m->leg_ke[leg][1];
    const double s = (rod ? 0.5 : -0.5) * m->p.leg[leg].rod_spacing_m;
    for (int c = 0; c < 3; c++) {
        lower[c] = k->b[leg][c] + s * m->p.leg[leg].axis[c];
        upper[c] = lower[c] - k->ke[e].d * k->ke[e].x[c];
    }
}

static int snapshot(const lindy_model_t *m, const double pose[4], double t_s, lindy_cam_snapshot_t *s)
{
    static lindy_kin_t k;
    if (lindy_kin_ikm(m, pose, &k) != LINDY_OK) return -1;
    s->t_s = t_s;
    s->nbody = 0;
    for (int i = 0; i < m->p.nleg; i++)
        for (int r = 0; r < 2; r++) {
            lindy_cam_body_t *b = &s->body[s->nbody++];
            rod_ends(m, &k, i, r, b->p0, b->p1);
            b->radius = m->p.leg[i].rod_radius_m;
        }
    return 0;
}


static void put_vec(FILE *f, const char *name, const double *v, int n)
{
    fprintf(f, ".%s = {", name);
    for (int i = 0; i < n; i++) fprintf(f, "0x%016llxull,", (unsigned long long)bits(v[i]));
    fprintf(f, "}, ");
}

static int gen_cycle(FILE *f, const lindy_model_t *m, lindy_cam_renderer_t *r, int n)
{
    const lindy_camera_params_t *cam = &m->p.camera;
    const int64_t t_us = (int64_t)(n + 1) * 2000;
    const double t = (double)t_us * 1e-6;
    double x[4], xd[4], xdd[4];
    traj(m->p.home, t, x, xd, xdd);
    /* Exposure of 0.5 ms centred on t_us, three snapshots. */
    lindy_cam_snapshot_t snaps[3];
    for (int s = 0; s < 3; s++) {
        double xs[4], d1[4], d2[4];
        const double ts = t - 2.5e-4 + 2.5e-4 * s;
        traj(m->p.home, ts, xs, d1, d2);
        if (snapshot(m, xs, ts, &snaps[s]) != 0) return -1;
    }
    static lindy_kin_t k;
    if (lindy_kin_ikm(m, x, &k) != LINDY_OK) return -1;
    const int leg = n % m->p.nleg;
    double up[3], lo[3], p[3], uv[2];
    rod_ends(m, &k, leg, 0, up, lo);
    const double frac = 0.45 + 0.05 * (n / m->p.nleg % 3);
    for (int c = 0; c < 3; c++) p[c] = up[c] + frac * (lo[c] - up[c]);
    if (lindy_cam_project(cam, p, uv) != 0) return -1;
    const lindy_cam_window_t w = { (int)lround(uv[0]) - PORT_ROI / 2, (int)lround(uv[1]) - PORT_ROI / 2, PORT_ROI,
                                   PORT_ROI };
    static uint8_t pix[PORT_ROI * PORT_ROI];
    if (lindy_cam_render_roi(r, &w, t - 2.5e-4, t + 2.5e-4, snaps, 3, (uint64_t)n, pix) != LINDY_CAM_OK) return -1;
    lindy_cam_edges_t ed;
    if (lindy_cam_cylinder_edges(cam, up, lo, m->p.leg[leg].rod_radius_m, &ed) != 0) return -1;
    const double cu = w.x + 0.5 * (PORT_ROI - 1), cv = w.y + 0.5 * (PORT_ROI - 1);
    double pred[2][3];
    /* A slightly wrong prediction, as the ROI predictor's would be. */
    lindy_cam_pixel_line(cam, ed.line_left, cu, cv, 1.0, pred[0]);
    lindy_cam_pixel_line(cam, ed.line_right, cu, cv, 1.0, pred[1]);
    fprintf(f, "{ .t_us = %lld, .leg = %d, .x = %d, .y = %d, ", (long long)t_us, leg, w.x, w.y);
    fprintf(f, ".pred = {{0x%016llxull,0x%016llxull,0x%016llxull},{0x%016llxull,0x%016llxull,0x%016llxull}}, ",
            (unsigned long long)bits(pred[0][0]), (unsigned long long)bits(pred[0][1]),
            (unsigned long long)bits(pred[0][2]), (unsigned long long)bits(pred[1][0]),
            (unsigned long long)bits(pred[1][1]), (unsigned long long)bits(pred[1][2]));
    put_vec(f, "q", k.q, 4);
    put_vec(f, "ref_x", x, 4);
    put_vec(f, "ref_xd", xd, 4);
    put_vec(f, "ref_xdd", xdd, 4);
    fprintf(f, "\n  .pix = {");
    for (int i = 0; i < PORT_ROI * PORT_ROI; i++) fprintf(f, "%d,%s", pix[i], i % 32 == 31 ? "\n" : "");
    fprintf(f, "}},\n");
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: gen_inputs OUT.c\n");
        return 2;
    }
    static lindy_model_t m;
    if (lindy_model_init(&m, &lindy_params_quattro, NULL) != LINDY_OK) return 1;
    lindy_cam_render_opts_t ro;
    lindy_cam_render_defaults(&ro);
    lindy_cam_renderer_t *r = lindy_cam_renderer_create(&m.p.camera, &ro);
    FILE *f = fopen(argv[1], "w");
    if (!r || !f) {
        fprintf(stderr, "gen_inputs: setup failed\n");
        return 1;
    }
    fprintf(f, "/* Generated by tests/port/gen_inputs.c. */\n#include \"port_inputs.h\"\n\n");
    /* Poses spread over the workspace around home, with velocities and
     * accelerations of the order of the 2 m/s circle. */
    fprintf(f, "const port_in_pose_t port_in_poses[PORT_NPOSE] = {\n");
    static lindy_kin_t k;
    for (int n = 0; n < PORT_NPOSE; n++) {
        const double a = 2 * M_PI * n / PORT_NPOSE, rr = 0.04 + 0.08 * (n % 3);
        double x[4] = { m.p.home[0] + rr * cos(a), m.p.home[1] + rr * sin(a), m.p.home[2] - 0.05 * (n % 4),
                        m.p.home[3] + 0.3 * sin(3 * a) };
        double xd[4] = { -2 * sin(a), 2 * cos(a), 0.5 * cos(2 * a), 3 * cos(3 * a) };
        double xdd[4] = { -40 * cos(a), -40 * sin(a), 10 * sin(a), -30 * sin(3 * a) };
        if (lindy_kin_ikm(&m, x, &k) != LINDY_OK) {
            fprintf(stderr, "gen_inputs: pose %d unreachable\n", n);
            return 1;
        }
        fprintf(f, "{ ");
        put_vec(f, "x", x, 4);
        put_vec(f, "xd", xd, 4);
        put_vec(f, "xdd", xdd, 4);
        put_vec(f, "q", k.q, 4);
        fprintf(f, "},\n");
    }
    fprintf(f, "};\n\nconst port_in_cycle_t port_in_cycles[PORT_NCYCLE] = {\n");
    for (int n = 0; n < PORT_NCYCLE; n++)
        if (gen_cycle(f, &m, r, n) != 0) {
            fprintf(stderr, "gen_inputs: cycle %d failed\n", n);
            return 1;
        }
    fprintf(f, "};\n\n");
    double x0[4], d1[4], d2[4];
    traj(m.p.home, 0.0, x0, d1, d2);
    if (lindy_kin_ikm(&m, x0, &k) != LINDY_OK) return 1;
    fprintf(f, "const uint64_t port_in_q0[4] = {");
    for (int i = 0; i < 4; i++) fprintf(f, "0x%016llxull,", (unsigned long long)bits(k.q[i]));
    fprintf(f, "};\n");
    lindy_cam_renderer_destroy(r);
    return fclose(f) == 0 ? 0 : 1;
}
