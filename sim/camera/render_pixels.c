/* The pixel kernel of the camera renderer: capsule coverage per pixel ray,
 * four pixels at a time where SSE2 is there. */
#include "render_pixels.h"

#include <math.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#define SD_FAR 1e30f /* signed distance of a pixel no body reaches */

static inline float minf(float a, float b) { return a < b ? a : b; }
static inline float maxf(float a, float b) { return a > b ? a : b; }

/* Fraction of a unit pixel inside a straight edge at depth x px (x = -sd)
 * with pixel-space normal (c, s), c >= s: the integral of the trapezoidal
 * chord length 1/c over |t| < (c - s)/2 falling to 0 at (c + s)/2, so that
 * summed along a row or column it is exactly the edge's position. */
static inline float kbox(float x, float ba, float bb, float inv2cs)
{
    x = minf(maxf(x, -1.0f), 1.0f);
    const float p = maxf(x + bb, 0.0f), q = maxf(x + ba, 0.0f), u = maxf(x - ba, 0.0f), v = maxf(x - bb, 0.0f);
    return (p * p - q * q - u * u + v * v) * inv2cs;
}

/* One pixel of cover_pixels(), in the order of operations of the vector path. */
static inline float cover_one(float ux, float uy, float uz, float ppr, float off0, float off1,
                              const lindy_cam_kern_body_t *b)
{
    const float g = ux * b->w0[0] + uy * b->w0[1] + uz * b->w0[2];
    const float bd = ux * b->d[0] + uy * b->d[1] + uz * b->d[2];
    const float den = maxf(b->a - bd * bd, 1e-30f);
    const float t = minf(maxf((bd * g - b->e) / den, 0.0f), 1.0f);
    const float px = b->w0[0] + t * b->d[0], py = b->w0[1] + t * b->d[1], pz = b->w0[2] + t * b->d[2];
    const float s = g + t * bd;
    const float cx = uy * pz - uz * py, cy = uz * px - ux * pz, cz = ux * py - uy * px;
    const float gap = sqrtf(cx * cx + cy * cy + cz * cz) - b->r;
    const float side = ux * b->side[0] + uy * b->side[1] + uz * b->side[2];
    float sd = gap * (ppr * b->lam) / maxf(s, 1e-6f) - (side > 0.0f ? off1 : off0);
    sd = s > 0.0f ? sd : SD_FAR;
    return kbox(-sd, b->ba, b->bb, b->inv2cs);
}

#ifdef __SSE2__
#define V_SET(x) _mm_set1_ps(x)
#define V_DOT(x, y, z, v)                                                                                       \
    _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, V_SET((v)[0])), _mm_mul_ps(y, V_SET((v)[1]))), _mm_mul_ps(z, V_SET((v)[2])))
#define V_SEL(m, a, b) _mm_or_ps(_mm_and_ps(m, a), _mm_andnot_ps(m, b))
#define V_SQ(x) _mm_mul_ps(x, x)

/* Four pixels of cover_one() with SSE: the same IEEE operations in the same
 * order, so both paths give the same bits. */
static inline __m128 cover_four(__m128 ux, __m128 uy, __m128 uz, __m128 ppr, __m128 off0, __m128 off1,
                                const lindy_cam_kern_body_t *b)
{
    const __m128 zero = _mm_setzero_ps();
    const __m128 g = V_DOT(ux, uy, uz, b->w0), bd = V_DOT(ux, uy, uz, b->d);
    const __m128 den = _mm_max_ps(_mm_sub_ps(V_SET(b->a), _mm_mul_ps(bd, bd)), V_SET(1e-30f));
    __m128 t = _mm_div_ps(_mm_sub_ps(_mm_mul_ps(bd, g), V_SET(b->e)), den);
    t = _mm_min_ps(_mm_max_ps(t, zero), V_SET(1.0f));
    const __m128 px = _mm_add_ps(V_SET(b->w0[0]), _mm_mul_ps(t, V_SET(b->d[0])));
    const __m128 py = _mm_add_ps(V_SET(b->w0[1]), _mm_mul_ps(t, V_SET(b->d[1])));
    const __m128 pz = _mm_add_ps(V_SET(b->w0[2]), _mm_mul_ps(t, V_SET(b->d[2])));
    const __m128 s = _mm_add_ps(g, _mm_mul_ps(t, bd));
    const __m128 cx = _mm_sub_ps(_mm_mul_ps(uy, pz), _mm_mul_ps(uz, py));
    const __m128 cy = _mm_sub_ps(_mm_mul_ps(uz, px), _mm_mul_ps(ux, pz));
    const __m128 cz = _mm_sub_ps(_mm_mul_ps(ux, py), _mm_mul_ps(uy, px));
    const __m128 gap = _mm_sub_ps(_mm_sqrt_ps(_mm_add_ps(_mm_add_ps(V_SQ(cx), V_SQ(cy)), V_SQ(cz))), V_SET(b->r));
    const __m128 side = _mm_cmpgt_ps(V_DOT(ux, uy, uz, b->side), zero);
    __m128 sd = _mm_div_ps(_mm_mul_ps(gap, _mm_mul_ps(ppr, V_SET(b->lam))), _mm_max_ps(s, V_SET(1e-6f)));
    sd = _mm_sub_ps(sd, V_SEL(side, off1, off0));
    sd = V_SEL(_mm_cmpgt_ps(s, zero), sd, V_SET(SD_FAR));
    const __m128 x = _mm_min_ps(_mm_max_ps(_mm_sub_ps(zero, sd), V_SET(-1.0f)), V_SET(1.0f));
    const __m128 p = _mm_max_ps(_mm_add_ps(x, V_SET(b->bb)), zero), q = _mm_max_ps(_mm_add_ps(x, V_SET(b->ba)), zero);
    const __m128 u = _mm_max_ps(_mm_sub_ps(x, V_SET(b->ba)), zero), v = _mm_max_ps(_mm_sub_ps(x, V_SET(b->bb)), zero);
    const __m128 area = _mm_add_ps(_mm_sub_ps(_mm_sub_ps(V_SQ(p), V_SQ(q)), V_SQ(u)), V_SQ(v));
    return _mm_mul_ps(area, V_SET(b->inv2cs));
}
#endif

/* Coverage of one body along n pixels. Per ray u: the closest axis point
 * P(t) = w0 + t d minimizes |u x P|^2, a convex quadratic in t, so the
 * clamped stationary point is exact; |u x P| - r is the metric gap, scaled
 * to pixels by the pixels per radian over the range s = u . P and the edge
 * frame's lam; off0/off1 move the edge on either side of the axis (thesis
 * 3.2.3.3 jitter). Four pixels at a time where SSE2 is there. */
void lindy_cam_cover_pixels(const float *ux, const float *uy, const float *uz, const float *ppr, const float *off0,
                         const float *off1, float *cov, int n, const lindy_cam_kern_body_t *b)
{
    int i = 0;
#ifdef __SSE2__
    for (; i + 4 <= n; i += 4) {
        const __m128 c = cover_four(_mm_loadu_ps(ux + i), _mm_loadu_ps(uy + i), _mm_loadu_ps(uz + i),
                                    _mm_loadu_ps(ppr + i), _mm_loadu_ps(off0 + i), _mm_loadu_ps(off1 + i), b);
        _mm_storeu_ps(cov + i, _mm_max_ps(_mm_loadu_ps(cov + i), c));
    }
#endif
    for (; i < n; i++) cov[i] = maxf(cov[i], cover_one(ux[i], uy[i], uz[i], ppr[i], off0[i], off1[i], b));
}
