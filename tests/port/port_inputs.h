/* Inputs of the golden-vector cases, generated on the host by gen_inputs.c
 * (build/port/gen/port_inputs.c). Reals are stored as the bits of a double
 * so that host and target start from the same values; the float variant
 * rounds them once, the same way on both. */
#ifndef LINDY_PORT_INPUTS_H
#define LINDY_PORT_INPUTS_H

#include <stdint.h>

#define PORT_ROI 48      /**< side of every requested ROI, px (lindy_roipred_defaults) */
#define PORT_NPOSE 12    /**< poses of the IKM / FKM / differential / IDM cases */
#define PORT_NCYCLE 64   /**< cycles of the lockstep run (port_lockstep.h) */

typedef struct {
    uint64_t x[4], xd[4], xdd[4]; /**< X4 and its derivatives */
    uint64_t q[4];                /**< IKM(x) of the double host core: the FKM input */
} port_in_pose_t;

/** One cycle of the lockstep run: what the controller's HAL hands lindy_cycle_step(), and the truth. */
typedef struct {
    int64_t t_us;                 /**< the cycle's SYNC */
    int enabled;                  /**< 1: every drive reports operation enabled (else: all torque-free) */
    uint64_t q[4], qd[4];         /**< encoders and velocity actual at t_us, joint side */
    uint64_t tau[4];              /**< torque actual: the set-point of the cycle before */
    uint64_t x[4], xd[4], xdd[4]; /**< the true pose and its derivatives at t_us */
    int frame;                    /**< 1: the frame the cycle requested two cycles before */
    int placed;                   /**< 1: that request was a window on a rod */
    int leg, rod;                 /**< of the request */
    int x0, y0;                   /**< window origin on the sensor */
    uint64_t pred[2][3];          /**< the request's predicted contour lines, sensor px, outward */
    uint8_t pix[PORT_ROI * PORT_ROI]; /**< exposed over [t_us, t_us + exposure_us] */
} port_in_cycle_t;

extern const port_in_pose_t port_in_poses[PORT_NPOSE];
extern const port_in_cycle_t port_in_cycles[PORT_NCYCLE];

#endif
