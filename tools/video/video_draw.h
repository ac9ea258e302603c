/* Drawing on the frames of lindy-video: an RGB image the size of the
 * sensor, the camera's gray levels put into it, and the overlay drawn on
 * top: window outlines, the contour lines of the edge fit and of the ROI
 * prediction (a u + b v + c = 0 in sensor pixels, edge_fit.h), and text in
 * a 5 x 7 pixel font (video_font.h) scaled up. Everything is clipped to the
 * image, so any input (a window off the sensor, a line that misses it, a
 * NaN) draws what falls inside and nothing else; nothing allocates.
 */
#ifndef LINDY_TOOLS_VIDEO_DRAW_H
#define LINDY_TOOLS_VIDEO_DRAW_H

#include <stdint.h>

typedef struct {
    uint8_t r, g, b;
} lindy_video_rgb_t;

/** w x h pixels, 3 bytes each (R, G, B), row-major, row stride 3 w. */
typedef struct {
    uint8_t *rgb;
    int w, h;
} lindy_video_img_t;

/** A pixel rectangle: columns x0 .. x1 - 1, rows y0 .. y1 - 1. */
typedef struct {
    int x0, y0, x1, y1;
} lindy_video_box_t;

/** The whole image from gray levels (w x h bytes). */
void lindy_video_gray(lindy_video_img_t *img, const uint8_t *gray);

/** A gray window (w x h bytes, row stride w) put at columns x.., rows y.. (clipped). */
void lindy_video_blit_gray(lindy_video_img_t *img, const uint8_t *px, int x, int y, int w, int h);

/** The rectangle b filled (clipped). */
void lindy_video_fill(lindy_video_img_t *img, lindy_video_box_t b, lindy_video_rgb_t c);

/** The rectangle b filled with c at opacity alpha in [0, 1] over what is there (clipped). */
void lindy_video_shade(lindy_video_img_t *img, lindy_video_box_t b, lindy_video_rgb_t c, double alpha);

/** An outline thick px wide just outside b, so that what b holds stays visible. */
void lindy_video_outline(lindy_video_img_t *img, lindy_video_box_t b, int thick, lindy_video_rgb_t c);

/**
 * The pixel line a u + b v + c = 0 (pixel centres at integer u, v) within
 * box, thick px wide: one point per column when the line is closer to
 * horizontal, per row otherwise. Returns the points drawn, 0 when the line
 * misses the box or is not a line (a = b = 0, non-finite).
 */
int lindy_video_line(lindy_video_img_t *img, const double line[3], lindy_video_box_t box, int thick, lindy_video_rgb_t c);

/**
 * Text from (x, y), its top left, each font pixel scale x scale image
 * pixels; letters are upper-cased, a character the font lacks is drawn as
 * a box (video_font.h). Returns the width drawn, px.
 */
int lindy_video_text(lindy_video_img_t *img, int x, int y, int scale, lindy_video_rgb_t c, const char *s);

/** The width and height lindy_video_text() takes for s at scale, px. */
void lindy_video_text_size(const char *s, int scale, int *w, int *h);

#endif
