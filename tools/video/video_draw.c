/* Drawing on lindy-video's frames; see video_draw.h. */
#include "video_draw.h"

#include <math.h>
#include <string.h>

#include "video_font.h"

static void put(lindy_video_img_t *img, int x, int y, lindy_video_rgb_t c)
{
    if (x < 0 || y < 0 || x >= img->w || y >= img->h) return;
    uint8_t *p = img->rgb + 3 * ((size_t)y * (size_t)img->w + (size_t)x);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
}

static lindy_video_box_t clip(const lindy_video_img_t *img, lindy_video_box_t b)
{
    if (b.x0 < 0) b.x0 = 0;
    if (b.y0 < 0) b.y0 = 0;
    if (b.x1 > img->w) b.x1 = img->w;
    if (b.y1 > img->h) b.y1 = img->h;
    return b;
}

void lindy_video_gray(lindy_video_img_t *img, const uint8_t *gray)
{
    const size_t n = (size_t)img->w * (size_t)img->h;
    for (size_t i = 0; i < n; i++) img->rgb[3 * i] = img->rgb[3 * i + 1] = img->rgb[3 * i + 2] = gray[i];
}

void lindy_video_blit_gray(lindy_video_img_t *img, const uint8_t *px, int x, int y, int w, int h)
{
    for (int r = 0; r < h; r++)
        for (int col = 0; col < w; col++) {
            const uint8_t v = px[(size_t)r * (size_t)w + (size_t)col];
            put(img, x + col, y + r, (lindy_video_rgb_t){ v, v, v });
        }
}

void lindy_video_fill(lindy_video_img_t *img, lindy_video_box_t b, lindy_video_rgb_t c)
{
    b = clip(img, b);
    for (int y = b.y0; y < b.y1; y++)
        for (int x = b.x0; x < b.x1; x++) put(img, x, y, c);
}

void lindy_video_shade(lindy_video_img_t *img, lindy_video_box_t b, lindy_video_rgb_t c, double alpha)
{
    if (!(alpha >= 0)) alpha = 0;
    if (alpha > 1) alpha = 1;
    b = clip(img, b);
    const uint8_t cc[3] = { c.r, c.g, c.b };
    for (int y = b.y0; y < b.y1; y++)
        for (int x = b.x0; x < b.x1; x++) {
            uint8_t *p = img->rgb + 3 * ((size_t)y * (size_t)img->w + (size_t)x);
            for (int i = 0; i < 3; i++) p[i] = (uint8_t)lround((1 - alpha) * p[i] + alpha * cc[i]);
        }
}

void lindy_video_outline(lindy_video_img_t *img, lindy_video_box_t b, int thick, lindy_video_rgb_t c)
{
    if (thick < 1) return;
    const lindy_video_box_t o = { b.x0 - thick, b.y0 - thick, b.x1 + thick, b.y1 + thick };
    lindy_video_fill(img, (lindy_video_box_t){ o.x0, o.y0, o.x1, b.y0 }, c); /* top */
    lindy_video_fill(img, (lindy_video_box_t){ o.x0, b.y1, o.x1, o.y1 }, c); /* bottom */
    lindy_video_fill(img, (lindy_video_box_t){ o.x0, b.y0, b.x0, b.y1 }, c); /* left */
    lindy_video_fill(img, (lindy_video_box_t){ b.x1, b.y0, o.x1, b.y1 }, c); /* right */
}

int lindy_video_line(lindy_video_img_t *img, const double line[3], lindy_video_box_t box, int thick, lindy_video_rgb_t c)
{
    const double a = line[0], b = line[1], d = line[2];
    if (!isfinite(a) || !isfinite(b) || !isfinite(d) || (a == 0 && b == 0) || thick < 1) return 0;
    box = clip(img, box);
    const int horizontal = fabs(b) >= fabs(a);
    /* walk the long axis, solve for the other; a point is drawn only when its centre is in the box */
    const int lo = horizontal ? box.x0 : box.y0, hi = horizontal ? box.x1 : box.y1;
    const int olo = horizontal ? box.y0 : box.x0, ohi = horizontal ? box.y1 : box.x1;
    const int h0 = -(thick - 1) / 2;
    int n = 0;
    for (int s = lo; s < hi; s++) {
        const double o = horizontal ? -(a * s + d) / b : -(b * s + d) / a;
        if (!(o >= olo - 0.5 && o < ohi - 0.5)) continue;
        const int oi = (int)lround(o);
        for (int t = h0; t < h0 + thick; t++) {
            const int u = horizontal ? s : oi + t, v = horizontal ? oi + t : s;
            if (u >= box.x0 && u < box.x1 && v >= box.y0 && v < box.y1) put(img, u, v, c);
        }
        n++;
    }
    return n;
}

int lindy_video_text(lindy_video_img_t *img, int x, int y, int scale, lindy_video_rgb_t c, const char *s)
{
    if (scale < 1) scale = 1;
    int x0 = x;
    for (; *s; s++) {
        uint8_t rows[LINDY_FONT_H];
        lindy_font_glyph(*s, rows);
        for (int r = 0; r < LINDY_FONT_H; r++)
            for (int col = 0; col < LINDY_FONT_W; col++)
                if (rows[r] & (0x10 >> col))
                    lindy_video_fill(img, (lindy_video_box_t){ x + col * scale, y + r * scale, x + (col + 1) * scale, y + (r + 1) * scale }, c);
        x += LINDY_FONT_ADVANCE * scale;
    }
    return x - x0;
}

void lindy_video_text_size(const char *s, int scale, int *w, int *h)
{
    if (scale < 1) scale = 1;
    *w = (int)strlen(s) * LINDY_FONT_ADVANCE * scale;
    *h = LINDY_FONT_H * scale;
}
