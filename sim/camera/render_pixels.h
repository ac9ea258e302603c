/* The pixel kernel of the camera renderer (render.c): the coverage of one
 * capsule along a run of pixel rays. Internal to sim/camera/. */
#ifndef LINDY_SIM_CAMERA_RENDER_PIXELS_H
#define LINDY_SIM_CAMERA_RENDER_PIXELS_H

/* A body in single precision for the pixel kernel: sub-micrometre at the
 * Quattro's ranges, a thousandth of a pixel. */
typedef struct {
    float w0[3], d[3], side[3];
    float a, e, r, lam, ba, bb, inv2cs;
} lindy_cam_kern_body_t;

/**
 * Coverage of one body along n pixels: cov[i] = max(cov[i], coverage of the
 * ray (ux, uy, uz)[i] with ppr[i] pixels per radian), the edge moved
 * outward by off0[i] / off1[i] px on either side of the axis.
 */
void lindy_cam_cover_pixels(const float *ux, const float *uy, const float *uz, const float *ppr, const float *off0,
                            const float *off1, float *cov, int n, const lindy_cam_kern_body_t *b);

#endif
