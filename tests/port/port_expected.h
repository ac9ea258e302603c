/* Expected results of the golden-vector cases, written by gen_expected.c from
 * the host build of the same core, scalar type and LA backend. */
#ifndef LINDY_PORT_EXPECTED_H
#define LINDY_PORT_EXPECTED_H

#include <stdint.h>

typedef struct {
    int16_t c;   /**< port_case_t */
    int16_t n;   /**< length of the vector */
    int32_t off; /**< first value in port_expected_bits */
} port_expect_t;

extern const port_expect_t port_expected[];
extern const int port_nexpected;
/** Values: the bits of a double, or of a float in the low half. */
extern const uint64_t port_expected_bits[];
extern const char port_expected_build[]; /**< scalar type and backend of the reference */
/** Per case: the largest relative error one-ulp libm changes cause on the host (gen_expected.c),
 *  and the tolerance the target is held to (cases of correctly rounded operations: exact in double). */
extern const double port_ulp_spread[];
extern const double port_tolerance[];

#endif
