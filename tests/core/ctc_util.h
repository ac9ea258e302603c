/* Helpers the tests of core/ctrl/ctc*.c share: calls under the allocation check, scalar conversions, random states. */
#ifndef LINDY_TEST_CTC_UTIL_H
#define LINDY_TEST_CTC_UTIL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include "ctrl/ctc.h"
#include "../harness/alloc_count.h"
#include "../harness/robot_util.h"
#include "../harness/test_util.h"

typedef lindy_real_t real;

/* Every core call runs inside the allocation check. */
#define CALL(expr, code)                                  \
    do {                                                  \
        int rc_;                                          \
        LINDY_ASSERT_NO_ALLOC(rc_ = (expr));              \
        assert_int_equal(rc_, (code));                    \
    } while (0)
#define CALL_OK(expr) CALL(expr, LINDY_OK)

static inline void to_d(double *d, const real *s, int n)
{
    for (int i = 0; i < n; i++) d[i] = s[i];
}

/* test_rel_err of a lindy_real_t vector against a double one */
static inline double rel(const real *a, const double *b, int n, double floor)
{
    double d[32];
    to_d(d, a, n);
    return test_rel_err(d, b, n, floor);
}

static inline double dmax(double a, double b) { return a > b ? a : b; }

static inline void random_state(test_rng_t *rng, const lindy_model_t *m, lindy_ctc_ref_t *r)
{
    test_random_pose(rng, m, 0.2, r->x);
    test_random_rates(rng, 1.0, 20.0, r->xd, r->xdd);
}

#endif
