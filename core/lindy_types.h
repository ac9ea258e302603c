/* lindy core: scalar type, status codes and capacity limits.
 *
 * The core is C11, freestanding-friendly and allocation-free. Every size it
 * works with is a compile-time constant defined here, with an #ifndef default
 * so that a target build can shrink it.
 */
#ifndef LINDY_TYPES_H
#define LINDY_TYPES_H

#include <stddef.h>
#include <stdint.h>

//---------------------------------- scalar type --------------------------------

#ifdef LINDY_REAL_FLOAT
typedef float lindy_real_t;
#define LINDY_REAL_EPS 1.1920929e-7f
#define LINDY_R(x) ((lindy_real_t)(x##f))
#else
typedef double lindy_real_t;
#define LINDY_REAL_EPS 2.220446049250313e-16
#define LINDY_R(x) ((lindy_real_t)(x))
#endif

//---------------------------------- the cycle --------------------------------

/** The control period, us (DESIGN §1): one SYNC, one cycle, one held torque. The one
 *  definition every program (controller, plant, tools, tests) takes it from. */
#define LINDY_PERIOD_US 2000
/** The same in seconds, for the code that works in SI units. */
#define LINDY_PERIOD_S (1e-6 * LINDY_PERIOD_US)

//---------------------------------- status codes -------------------------------

/** Every core function returns one of these; 0 is success, failures are < 0. */
typedef enum {
    LINDY_OK = 0,                /**< success */
    LINDY_ERR_ARG = -1,          /**< NULL pointer, bad size or bad index */
    LINDY_ERR_NONFINITE = -2,    /**< an input contains NaN or Inf */
    LINDY_ERR_UNREACHABLE = -3,  /**< pose outside the reachable set of a leg */
    LINDY_ERR_SINGULAR = -4,     /**< configuration or matrix is (numerically) singular */
    LINDY_ERR_NOT_CONVERGED = -5,/**< iteration bound reached before the tolerance */
    LINDY_ERR_RANK = -6,         /**< least squares is rank deficient; basic solution returned */
    LINDY_ERR_CAPACITY = -7      /**< a size exceeds a compile-time capacity */
} lindy_status_t;

/** Short stable name of a status code ("ok", "singular", ...). */
const char *lindy_status_name(int status);

//---------------------------------- capacities ---------------------------------

/* Sized by the largest core caller, each of which checks its own bound with a
 * _Static_assert: rows by the VVS observer's stacked system (LINDY_OBS_MAX_ROWS:
 * 6 rows per ROI for K = 8 plus an encoder row per leg, six at most; the CTC's direction fit has 27),
 * columns by the observer filter's 12 states (spd.h; QR problems have at most 8). */
/* Keeps a helper's locals out of its caller's frame where the two frames never
 * need to coexist, so that the worst-case stack is not their sum (README
 * "Porting"). Only a size matter: the results do not depend on it. */
#if defined(__GNUC__)
#define LINDY_NOINLINE __attribute__((noinline))
#else
#define LINDY_NOINLINE
#endif

#ifndef LINDY_LA_MAX_ROWS
#define LINDY_LA_MAX_ROWS 54 /**< rows of any dense matrix handed to core/la: the observer's 8 x 6 and six legs */
#endif
#ifndef LINDY_LA_MAX_COLS
#define LINDY_LA_MAX_COLS 12 /**< columns of any dense matrix handed to core/la */
#endif

#endif /* LINDY_TYPES_H */
