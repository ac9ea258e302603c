/* The plant process's ground truth and rig signals of a period (sim/lindy_plant.c step 2),
 * in the wire's layout (hal/wire_pose.h): a four-axis robot's X4 as [E, 0, 0, theta_z], a
 * free rotation's [E, R] as [E, log R] with its twist [E-dot, omega]. */
#include <errno.h>
#include <string.h>

#include "ee_sensor.h"
#include "kin/pose_se3.h"
#include "plant_truth.h"
#include "wire_pose.h"

static uint8_t g_log_buf[LINDY_LCM_SIZE_GROUND_TRUTH + 4];
/* The rig's sensor, started with the first period published. */
static lindy_ee_sensor_t g_ee;
static int g_ee_ready;

static int failf(lindy_plant_run_t *r, const char *what, const char *detail)
{
    snprintf(r->err, sizeof r->err, "%s: %s", what, detail);
    return -1;
}

/* R's rotation vector, log R with |r| in [0, pi] (core/kin/pose_se3.h). */
static void rot_vector(const double rot[9], double r[3])
{
    lindy_real_t R[9], eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, phi[3];
    for (int k = 0; k < 9; k++) R[k] = (lindy_real_t)rot[k];
    lindy_se3_rot_log(R, eye, phi);
    for (int k = 0; k < 3; k++) r[k] = (double)phi[k];
}

void lindy_plant_fill_truth(const lindy_plant_run_t *r, const lindy_plant_state_t *s, long k, lindy_ground_truth_t *m)
{
    memset(m, 0, sizeof *m);
    m->timestamp_us = (int64_t)k * LINDY_PERIOD_US;
    m->seq = k;
    m->n_legs = r->nleg;
    if (r->free_rot) {
        for (int j = 0; j < 3; j++) m->pose[j] = s->pose[j];
        rot_vector(s->rot, m->pose + 3);
        memcpy(m->pose_vel, s->twist, sizeof m->pose_vel);
        memcpy(m->pose_acc, s->twist_d, sizeof m->pose_acc);
    } else {
        lindy_wire_from_x4(s->pose, m->pose);
        lindy_wire_from_x4(s->pose_d, m->pose_vel);
        lindy_wire_from_x4(s->pose_dd, m->pose_acc);
    }
    for (int i = 0; i < r->nleg; i++) {
        m->q[i] = s->q[i];
        m->qd[i] = s->qd[i];
        m->tau_applied[i] = s->tau_applied[i];
        memcpy(&m->x_p[3 * i], s->xp[i], sizeof s->xp[i]);
        memcpy(&m->x_a[3 * i], s->xa[i], sizeof s->xa[i]);
    }
    memcpy(m->x_e, s->xe, sizeof m->x_e);
    m->loop_violation_m = s->loop_violation_m;
    m->rejected_inputs = (int64_t)lindy_plant_rejected_inputs(r);
    m->bus_load = r->bus ? (float)lindy_drive_bus_load(r->bus) : 0.0f;
}

/* u32 LE length + the encoded bytes, so that two runs compare with cmp. */
static int log_truth(lindy_plant_run_t *r, const lindy_ground_truth_t *m)
{
    int n = lindy_ground_truth_t_encode(g_log_buf + 4, 0, LINDY_LCM_SIZE_GROUND_TRUTH, m);
    if (n <= 0) return failf(r, "log", "encode failed");
    for (int b = 0; b < 4; b++) g_log_buf[b] = (uint8_t)((uint32_t)n >> (8 * b));
    if (fwrite(g_log_buf, 1, (size_t)n + 4, r->log) != (size_t)n + 4) return failf(r, "log", strerror(errno));
    return 0;
}

/* The rig's signals of period k (rig_io_t): the end-effector sensor's sample (sim/ee_sensor.h:
 * a pose with its latency, [noise] ee_latency_s, and its uniform noise, ee_noise_m,
 * ee_noise_deg; no velocity: the sensor measures none), and the fault-injection line of the
 * nan_torque faults. Published before the period's truth, which a lockstep controller takes as
 * the mark that the period is answered. */
static int publish_rig(lindy_plant_run_t *r, const lindy_faults_t *faults, const lindy_plant_state_t *s,
                       const lindy_ground_truth_t *m)
{
    lindy_rig_io_t io;
    memset(&io, 0, sizeof io);
    io.timestamp_us = m->timestamp_us;
    io.seq = m->seq;
    if (!g_ee_ready) {
        if (lindy_ee_sensor_init(&g_ee, r->cfg.ee_noise_m, r->cfg.ee_noise_deg, r->cfg.ee_latency_s, r->cfg.noise.seed))
            return failf(r, "end-effector sensor", "refused its configuration");
        g_ee_ready = 1;
    }
    lindy_ee_sample_t ee;
    const int got = r->free_rot ? lindy_ee_sensor_step_se3(&g_ee, m->seq, m->timestamp_us, s->pose, s->rot, &ee)
                                : lindy_ee_sensor_step(&g_ee, m->seq, m->timestamp_us, s->pose, &ee);
    if (got < 0) return failf(r, "end-effector sensor", "periods out of order");
    if (got) {
        io.ee_valid = 1;
        io.ee_t_us = ee.t_us;
        memcpy(io.ee_pose, ee.pose, sizeof io.ee_pose);
    }
    io.nan_mask = lindy_faults_nan_mask(faults, m->timestamp_us, r->nleg);
    const int rc = lindy_lcm_publish_rig_io(&r->link, NULL, &io);
    return rc ? failf(r, "publish rig I/O", lindy_lcm_strerror(rc)) : 0;
}

int lindy_plant_publish_truth(lindy_plant_run_t *r, const lindy_faults_t *faults, long k)
{
    lindy_plant_state_t s;
    lindy_ground_truth_t m;
    if (lindy_plant_sample(r->pl, r->tau, &s)) return failf(r, "plant", "evaluation failed");
    r->last = s;
    if (s.loop_violation_m > r->st.viol_max_m) r->st.viol_max_m = s.loop_violation_m;
    lindy_plant_fill_truth(r, &s, k, &m);
    if (publish_rig(r, faults, &s, &m)) return -1;
    int rc = lindy_lcm_publish_ground_truth(&r->link, NULL, &m);
    if (rc) return failf(r, "publish ground truth", lindy_lcm_strerror(rc));
    return r->log ? log_truth(r, &m) : 0;
}
