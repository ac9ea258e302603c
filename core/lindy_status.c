/* Names of the core status codes, for logs and tool output. */
#include "lindy_types.h"

const char *lindy_status_name(int status)
{
    switch (status) {
    case LINDY_OK: return "ok";
    case LINDY_ERR_ARG: return "bad-argument";
    case LINDY_ERR_NONFINITE: return "non-finite-input";
    case LINDY_ERR_UNREACHABLE: return "unreachable";
    case LINDY_ERR_SINGULAR: return "singular";
    case LINDY_ERR_NOT_CONVERGED: return "not-converged";
    case LINDY_ERR_RANK: return "rank-deficient";
    case LINDY_ERR_CAPACITY: return "capacity";
    default: return "unknown";
    }
}
