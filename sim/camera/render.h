/* Rendering of the emulated ROI camera: the back-lit silhouettes of the
 * robot's bodies in a window of the sensor, integrated over the exposure.
 *
 * Scene. Every body is a capsule: the points within `radius` of its axis
 * segment p0-p1 (base frame). Rods, arms and nacelle bars are all given this
 * way. A pixel sees the back light unless its viewing ray passes within a
 * body's radius of that body's axis, so the image of a back-lit scene is the
 * union of the silhouettes, whatever their depth order: occlusion by the
 * nearest body and by any other body darken the same pixels, and no front
 * surface shading exists to tell them apart.
 *
 * Per pixel and sub-exposure (all analytic, in 3-D):
 *   ray       every pixel centre of the sensor (and a blur margin around it)
 *             undistorted once at creation, by the Newton inverse of
 *             camera_model.h, into a unit ray
 *   distance  the distance between the ray and each axis segment, minus the
 *             radius, turned into pixels with the pixel's angular size at the
 *             closest point and the edge's true pixel scale at the window
 *             (view angles per pixel differ radially and tangentially): the
 *             signed distance sd to the silhouette boundary (negative inside)
 *   coverage  anti-aliasing by the exact area of a pixel on the inner side of
 *             a straight edge at distance sd, with the edge's pixel-space
 *             direction: summed along a row or column it is the edge's
 *             position, so sub-pixel edge fits are unbiased; a pixel sees the
 *             back light 1 - max_bodies coverage
 *   motion    the exposure [t0, t1] is split into `subexposures` equal parts;
 *             each is rendered at its mid-time from the snapshots linearly
 *             interpolated in time, and the light is averaged
 *   image     level = dark + (bright - dark) * light; Gaussian optical blur
 *             (OpenCV, on a margin of 3 sigma rendered around the window so
 *             the window's border is blurred as inside the sensor)
 *   noise     shot noise (Gaussian, variance level / shot_e_per_level) plus
 *             read noise, both from a counter-based generator keyed by (seed,
 *             frame key, sensor pixel): the same seed and key give the same
 *             bytes, and a window shows the same noise as the full frame
 *             (whose tiles take their edge scale per tile: within one level)
 *   image_px  thesis 3.2.3.3 image noise: every contour point perturbed
 *             uniformly within +-image_px perpendicular to the edge, emulated
 *             per body, side of the axis and sensor row (sensor column for an
 *             edge closer to horizontal) by moving that edge outward by a
 *             uniform offset in [-image_px, image_px], the same over the
 *             exposure
 *   output    8-bit levels, rounded, saturated to [0, 255]
 *
 * Bodies are culled per sub-exposure by a cone about the window's central
 * ray; the pixel loop runs four pixels at a time with SSE2 (the scalar path
 * gives the same bits).
 *
 * Levels: back light 230 and silhouette 20 by default (an exposure that keeps
 * the bright background below saturation and the rods above black, as in a
 * back-lit leg image, thesis 4.1.1).
 *
 * Memory: lindy_cam_renderer_create() allocates every buffer: the ray table
 * (16 bytes per sensor pixel, 17 MB for 1024 x 1024) and the window buffers
 * sized for the largest window (128 x 128 plus the blur margin); the full
 * frame is rendered as 128 x 128 tiles through the same buffers. Rendering
 * allocates nothing itself; OpenCV's filter may use its own scratch.
 */
#ifndef LINDY_SIM_CAMERA_RENDER_H
#define LINDY_SIM_CAMERA_RENDER_H

#include <stdint.h>

#include "robot/robot_params.h"

#define LINDY_CAM_ROI_MAX 128      /**< largest ROI side, px */
#define LINDY_CAM_MAX_BODIES 32    /**< bodies per snapshot */
#define LINDY_CAM_MAX_SNAPS 16     /**< snapshots per exposure */
#define LINDY_CAM_MAX_SUBEXP 16    /**< sub-exposures per exposure */
#define LINDY_CAM_MAX_SIGMA_PX 4.0 /**< largest optical blur sigma */

/** Return codes (0 is success). */
typedef enum {
    LINDY_CAM_OK = 0,
    LINDY_CAM_ERR_ARG = -1,       /**< NULL pointer, bad option, bad count or unsorted snapshot times */
    LINDY_CAM_ERR_WINDOW = -2,    /**< window empty, off the sensor or larger than 128 x 128 */
    LINDY_CAM_ERR_NONFINITE = -3, /**< NaN or Inf in the geometry or the times, or radius <= 0 */
    LINDY_CAM_ERR_CAPACITY = -4,  /**< more bodies, snapshots or sub-exposures than the limits */
    LINDY_CAM_ERR_BLUR = -5       /**< the optical filter failed */
} lindy_cam_status_t;

/** One capsule: the points within radius of the segment p0-p1 (base frame, m). */
typedef struct {
    double p0[3], p1[3];
    double radius;
} lindy_cam_body_t;

/** The scene at one instant; body k of every snapshot of an exposure is the same body. */
typedef struct {
    double t_s;
    int nbody;
    lindy_cam_body_t body[LINDY_CAM_MAX_BODIES];
} lindy_cam_snapshot_t;

/** A sensor window: pixel columns x .. x+w-1, rows y .. y+h-1. */
typedef struct {
    int x, y, w, h;
} lindy_cam_window_t;

typedef struct {
    double level_bright;      /**< back light, 8-bit levels (230) */
    double level_dark;        /**< silhouette (20) */
    int subexposures;         /**< >= 1 (4) */
    double blur_sigma_px;     /**< Gaussian optical blur, 0 = off, <= LINDY_CAM_MAX_SIGMA_PX (0.7) */
    double shot_e_per_level;  /**< photo-electrons per level, 0 = no shot noise (40) */
    double read_noise_levels; /**< read noise rms, levels, 0 = none (1.0) */
    double image_px;          /**< thesis 3.2.3.3 edge jitter amplitude, px, 0 = off (0) */
    uint64_t seed;            /**< noise seed (1) */
} lindy_cam_render_opts_t;

typedef struct lindy_cam_renderer lindy_cam_renderer_t;

/** The documented defaults above. */
void lindy_cam_render_defaults(lindy_cam_render_opts_t *o);

/**
 * Builds a renderer for a camera and options (both copied). Returns NULL on
 * bad options, a camera whose distortion has no inverse over the sensor, or
 * no memory.
 */
lindy_cam_renderer_t *lindy_cam_renderer_create(const lindy_camera_params_t *cam, const lindy_cam_render_opts_t *o);
void lindy_cam_renderer_destroy(lindy_cam_renderer_t *r);

/** The options in use. */
const lindy_cam_render_opts_t *lindy_cam_renderer_opts(const lindy_cam_renderer_t *r);

/**
 * Renders one ROI exposed over [t0_s, t1_s] from nsnap snapshots sorted by
 * time (one snapshot: a still scene; times outside the snapshots hold the
 * nearest one). frame_key (e.g. the request's sequence number) keys the
 * noise. out receives w * h bytes, row-major, row stride w. Returns
 * LINDY_CAM_OK or a negative lindy_cam_status_t; out is untouched on error.
 */
int lindy_cam_render_roi(lindy_cam_renderer_t *r, const lindy_cam_window_t *win, double t0_s, double t1_s,
                         const lindy_cam_snapshot_t *snaps, int nsnap, uint64_t frame_key, uint8_t *out);

/** The full sensor (width x height bytes, row-major), for calibration and pictures. Same returns. */
int lindy_cam_render_full(lindy_cam_renderer_t *r, double t0_s, double t1_s, const lindy_cam_snapshot_t *snaps,
                          int nsnap, uint64_t frame_key, uint8_t *out);

/** The optical blur behind the renderer (render_blur.cpp): dst = src filtered
 *  by a Gaussian of sigma px with a (2 ceil(3 sigma) + 1)-tap kernel,
 *  replicated border. Returns 0, or -1 when OpenCV fails. */
int lindy_cam_blur_f32(const float *src, float *dst, int w, int h, double sigma);

#endif
