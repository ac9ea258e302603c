/* What regressor.c and regressor_pack.c share; not part of the public API. */
#ifndef LINDY_REGRESSOR_INT_H
#define LINDY_REGRESSOR_INT_H

#include "regressor.h"

/** 1 when layout l was made for model m's elements and actuators. */
int lindy_regr_layout_matches(const lindy_model_t *m, const lindy_regr_layout_t *l);

#endif
