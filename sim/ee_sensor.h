/* The rig's end-effector sensor as the plant emulates it (thesis 3.3.4.4:
 * the end-effector pose "corrupted with a {100 um, 0.01 deg} noise which
 * corresponds to state-of-the-art accuracy of high-speed vision").
 *
 * What it is: a tracker of the nacelle's pose X4 = [E, theta_z], or of the
 * Gough-Stewart platform's [E, R] (an optical tracker of markers on the
 * nacelle, or a laser tracker with a 6-D probe),
 * sampling at the control rate (500 Hz, one sample at each period's start),
 * with a fixed latency from a sample's instant to its delivery. It measures
 * the pose and nothing else: no velocity, which a controller has to get from
 * the samples (core/cycle/ee_rate.h).
 *
 * Latency ([noise] ee_latency_s, default 4 ms). The sample taken at t_j is
 * delivered in the first period that starts at or after t_j + latency, stamped
 * t_j, so its age on delivery is the latency rounded up to whole periods. The
 * default is two frames at 500 Hz: commercial optical trackers report about
 * one frame plus processing from exposure to 3-D data at the host (Qualisys:
 * under 6 ms at 160 Hz; ETH Zurich measured 6-7 ms at 200 Hz), which is 2-4
 * ms at 500 Hz; a laser tracker's real-time output is 1 kHz with a few ms of
 * its own. Range [0, 0.02] s.
 *
 * Noise ([noise] ee_noise_m, ee_noise_deg): uniform in +-ee_noise_m on each
 * position axis and +-ee_noise_deg on theta, independent per sample and axis
 * (standard deviation a / sqrt 3). On [E, R] the orientation's noise is a
 * turn exp([n]x) R with each component of n uniform in +-ee_noise_deg (draws
 * 3, 4, 5; X4's theta takes draw 3, so a four-axis run keeps its numbers).
 * The draws are counter-based (sim/faults.h),
 * keyed on the seed and the sample's own period, so a sample's noise does not
 * depend on the latency, and a run is reproduced by its seed.
 *
 * Fixed memory: a ring of the last LINDY_EE_SENSOR_RING samples.
 */
#ifndef LINDY_SIM_EE_SENSOR_H
#define LINDY_SIM_EE_SENSOR_H

#include <stdint.h>

#define LINDY_EE_SENSOR_RING 16
#define LINDY_EE_SENSOR_LATENCY_MAX_S 0.02 /**< what the ring holds at 2 ms a sample, with margin */

typedef struct {
    int64_t seq;     /**< the period it was taken in */
    int64_t t_us;    /**< its instant */
    double pose[6];  /**< the wire's pose (hal/wire_pose.h), noisy: [E (m), r (rad)], r = log R;
                          X4's [E, 0, 0, theta_z] */
} lindy_ee_sample_t;

typedef struct {
    double noise_m, noise_rad;   /**< half-widths of the uniform noise */
    int64_t latency_us;
    uint64_t seed;
    lindy_ee_sample_t ring[LINDY_EE_SENSOR_RING];
    int count, next;
} lindy_ee_sensor_t;

/** 0, or -1 for NULL, a negative or non-finite noise, or a latency outside [0, LINDY_EE_SENSOR_LATENCY_MAX_S]. */
int lindy_ee_sensor_init(lindy_ee_sensor_t *s, double noise_m, double noise_deg, double latency_s, uint64_t seed);

/**
 * Period seq starts at t_us with the true pose: the sensor takes its sample of that instant,
 * and *out is the newest sample at least the latency old. 1 with *out, 0 when none is that
 * old yet (the first periods), -1 for NULL or a period not after the last one.
 */
int lindy_ee_sensor_step(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us, const double pose[4], lindy_ee_sample_t *out);

/** The same for a platform that turns freely: the true pose is E and R (row-major, columns x_e, y_e, z_e). */
int lindy_ee_sensor_step_se3(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us, const double e[3], const double rot[9],
                             lindy_ee_sample_t *out);

#endif /* LINDY_SIM_EE_SENSOR_H */
