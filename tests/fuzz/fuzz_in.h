/* Reading a fuzzer's input as a stream of small fields, for the harnesses
 * that turn one input into a sequence of operations (frames, cycles,
 * messages). Past the end every read gives 0, so any input is a complete,
 * deterministic program. */
#ifndef LINDY_FUZZ_IN_H
#define LINDY_FUZZ_IN_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef struct {
    const uint8_t *p;
    size_t n;
} fz_in_t;

static inline size_t fz_left(const fz_in_t *in) { return in->n; }

static inline uint8_t fz_u8(fz_in_t *in)
{
    if (in->n == 0) return 0;
    in->n--;
    return *in->p++;
}

static inline uint16_t fz_u16(fz_in_t *in)
{
    const uint16_t lo = fz_u8(in);
    return (uint16_t)(lo | (uint16_t)fz_u8(in) << 8);
}

static inline uint32_t fz_u32(fz_in_t *in)
{
    const uint32_t lo = fz_u16(in);
    return lo | (uint32_t)fz_u16(in) << 16;
}

/* Copies k bytes, zero-filling what the input no longer has. */
static inline void fz_bytes(fz_in_t *in, uint8_t *dst, size_t k)
{
    const size_t m = k < in->n ? k : in->n;
    memcpy(dst, in->p, m);
    memset(dst + m, 0, k - m);
    in->p += m;
    in->n -= m;
}

/* A double worth trying: mostly small values from an int16, sometimes the
 * edges a parser or a law must refuse (NaN, infinities, huge, tiny). */
static inline double fz_real(fz_in_t *in)
{
    const uint8_t k = fz_u8(in);
    const int16_t v = (int16_t)fz_u16(in);
    switch (k % 16) {
    case 0: return __builtin_nan("");
    case 1: return __builtin_inf();
    case 2: return -__builtin_inf();
    case 3: return 1e300 * v;
    case 4: return 1e-300 * v;
    default: return v / 1000.0;
    }
}

#endif /* LINDY_FUZZ_IN_H */
