/* Helpers of the fault-injection tests (test_faults.c, test_faults_camera.c);
 * included after cmocka.h, whose assertions they use. */
#ifndef LINDY_TEST_FAULT_UTIL_H
#define LINDY_TEST_FAULT_UTIL_H

#include <math.h>

#include "faults.h"


/* A fault spec, as a parsed section would give it. */
static inline lindy_fault_spec_t spec(int number, int kind, double at_s, double duration_s, int target, double rate)
{
    lindy_fault_spec_t f;
    lindy_fault_spec_init(&f, number);
    f.kind = kind;
    f.at_s = at_s;
    f.duration_s = duration_s;
    f.target = target;
    f.rate = rate;
    f.given = 1u << LINDY_FAULT_KEY_KIND;
    if (target) f.given |= 1u << LINDY_FAULT_KEY_TARGET;
    if (kind == LINDY_FAULT_CAN_DROP || kind == LINDY_FAULT_FRAME_CORRUPT) f.given |= 1u << LINDY_FAULT_KEY_RATE;
    /* the keys these kinds cannot do without, at a value each test sets as it needs */
    if (kind == LINDY_FAULT_ENCODER_GLITCH) {
        f.magnitude_deg = 1;
        f.given |= 1u << LINDY_FAULT_KEY_MAGNITUDE;
    }
    if (kind == LINDY_FAULT_TORQUE_SATURATION) {
        f.limit_frac = 1;
        f.given |= 1u << LINDY_FAULT_KEY_LIMIT_FRAC;
    }
    if (kind == LINDY_FAULT_TRACKING_DIVERGENCE) {
        f.force_n = 1;
        f.given |= 1u << LINDY_FAULT_KEY_FORCE;
    }
    if (kind == LINDY_FAULT_PAYLOAD_CHANGE) {
        f.mass_kg = 1;
        f.given |= 1u << LINDY_FAULT_KEY_MASS;
    }
    return f;
}

static inline void faults_one(lindy_faults_t *f, lindy_fault_spec_t s, uint64_t seed)
{
    assert_int_equal(lindy_faults_init(f, &s, 1, seed, LINDY_PERIOD_US), 0);
}

/* |k - n p| within z standard deviations of the binomial(n, p). */
static inline void assert_binomial(uint64_t k, uint64_t n, double p, double z)
{
    const double mean = (double)n * p, sd = sqrt((double)n * p * (1 - p));
    if (fabs((double)k - mean) > z * sd)
        fail_msg("%llu of %llu: expected %.1f +- %.1f (%.0f sd)", (unsigned long long)k, (unsigned long long)n, mean,
                 z * sd, z);
}

#endif
