/* Inputs of the golden-vector cases, generated on the host by gen_inputs.c
 * (build/port/gen/port_inputs.c). Reals are stored as the bits of a double
 * so that host and target start from the same values; the float variant
 * rounds them once, the same way on both. */
#ifndef LINDY_PORT_INPUTS_H
#define LINDY_PORT_INPUTS_H

#include <stdint.h>

#define PORT_ROI 48      /**< side of every recorded ROI, px */
#define PORT_NPOSE 12    /**< poses of the IKM / FKM / differential / IDM cases */
#define PORT_NCYCLE 40   /**< cycles of the lockstep run (one ROI each) */

typedef struct {
    uint64_t x[4], xd[4], xdd[4]; /**< X4 and its derivatives */
    uint64_t q[4];                /**< IKM(x) of the double host core: the FKM input */
} port_in_pose_t;

/** One cycle of the lockstep run: the ROI rendered at the true pose of that instant. */
typedef struct {
    int64_t t_us;                 /**< exposure mid-time */
    int leg;                      /**< rod 0 of this leg is in the ROI */
    int x, y;                     /**< window origin on the sensor */
    uint64_t pred[2][3];          /**< predicted contour lines, sensor px, outward */
    uint64_t q[4];                /**< encoders at t_us */
    uint64_t ref_x[4], ref_xd[4], ref_xdd[4]; /**< trajectory at t_us */
    uint8_t pix[PORT_ROI * PORT_ROI];
} port_in_cycle_t;

extern const port_in_pose_t port_in_poses[PORT_NPOSE];
extern const port_in_cycle_t port_in_cycles[PORT_NCYCLE];
extern const uint64_t port_in_q0[4]; /**< encoders at the observer's start (t = 0) */

#endif
