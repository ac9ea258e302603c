/* The plant process's ground truth and rig signals of a period, on LCM and
 * in the --log file (sim/lindy_plant.c step 2; plant_truth.c). */
#ifndef LINDY_SIM_PLANT_TRUTH_H
#define LINDY_SIM_PLANT_TRUTH_H

#include "plant_run.h"

/** Ground truth of period k from the state s, in the wire's layout (hal/wire_pose.h). */
void lindy_plant_fill_truth(const lindy_plant_run_t *r, const lindy_plant_state_t *s, long k, lindy_ground_truth_t *m);

/** Samples the plant (r->last), publishes the rig's signals (the end-effector sensor, the
 *  nan_torque faults' mask) and then the ground truth of period k, and logs it with --log.
 *  0, or -1 with the reason in r->err. */
int lindy_plant_publish_truth(lindy_plant_run_t *r, const lindy_faults_t *faults, long k);

#endif /* LINDY_SIM_PLANT_TRUTH_H */
