/* The plant's true dynamic parameters, for lindy-identify's report only: the
 * mechanism the plant builds from the scenario's [noise] and seed
 * (sim/plant_geom.h) written as a parameter vector pi of the controller's
 * layout. Each body's mass and inertia scale as the plant scaled them (the
 * ratio of its mass to the nominal one; the two rods of a parallelogram
 * summed into the lower leg), the joint friction as the plant drew it (the
 * two rods' or central bars' halves summed), the payload on the tool's axis
 * as the plant places it. The plant's rods are tubes at the parallelogram's
 * spacing where the IDM has one bar, so the truth of a lower leg's moments is
 * the nominal model's scaled, not the tubes' own.
 */
#ifndef LINDY_TOOLS_IDENT_TRUTH_H
#define LINDY_TOOLS_IDENT_TRUTH_H

#include "dyn/regressor.h"
#include "plant_geom.h"

/** pi of the plant built from nominal model m and noise. 0, or -1 with err. */
int ident_truth(const lindy_model_t *m, const lindy_regr_layout_t *l, const lindy_plant_noise_t *noise, double *pi,
                char *err, int errsz);

#endif
