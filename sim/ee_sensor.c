/* The end-effector sensor; see ee_sensor.h. */
#define _DEFAULT_SOURCE
#include "ee_sensor.h"

#include <math.h>
#include <string.h>

#include "faults.h"
#include "kin/pose_se3.h"
#include "wire_pose.h"

#define EE_NOISE_STREAM 0xee5e4505ULL /* the sensor's draws, apart from every fault's */

int lindy_ee_sensor_init(lindy_ee_sensor_t *s, double noise_m, double noise_deg, double latency_s, uint64_t seed)
{
    if (!s || !(noise_m >= 0) || !(noise_deg >= 0) || !isfinite(noise_m) || !isfinite(noise_deg) || !(latency_s >= 0) ||
        latency_s > LINDY_EE_SENSOR_LATENCY_MAX_S)
        return -1;
    memset(s, 0, sizeof *s);
    s->noise_m = noise_m;
    s->noise_rad = noise_deg * M_PI / 180.0;
    s->latency_us = (int64_t)llround(latency_s * 1e6);
    s->seed = seed;
    return 0;
}

/* Draw `axis` of period seq, uniform in +-a: it depends on the seed, the sample's period and the axis only. */
static double draw(const lindy_ee_sensor_t *s, int64_t seq, int axis, double a)
{
    const double u = lindy_faults_uniform(lindy_faults_hash(s->seed, EE_NOISE_STREAM, (uint64_t)seq, (uint64_t)axis));
    return a * (2.0 * u - 1.0);
}

/* The slot of the sample of period seq, or NULL for a period not after the last one. */
static lindy_ee_sample_t *slot(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us)
{
    const int last = (s->next - 1 + LINDY_EE_SENSOR_RING) % LINDY_EE_SENSOR_RING;
    if (s->count > 0 && (seq <= s->ring[last].seq || t_us <= s->ring[last].t_us)) return NULL;
    lindy_ee_sample_t *n = &s->ring[s->next];
    memset(n, 0, sizeof *n);
    n->seq = seq;
    n->t_us = t_us;
    return n;
}

/* Takes the sample slot() gave and delivers the newest one old enough. */
static int deliver(lindy_ee_sensor_t *s, int64_t t_us, lindy_ee_sample_t *out)
{
    s->next = (s->next + 1) % LINDY_EE_SENSOR_RING;
    if (s->count < LINDY_EE_SENSOR_RING) s->count++;
    /* newest first: the first sample old enough */
    for (int k = 0; k < s->count; k++) {
        const lindy_ee_sample_t *c = &s->ring[(s->next - 1 - k + 2 * LINDY_EE_SENSOR_RING) % LINDY_EE_SENSOR_RING];
        if (t_us - c->t_us >= s->latency_us) {
            *out = *c;
            return 1;
        }
    }
    return 0;
}

int lindy_ee_sensor_step(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us, const double pose[4], lindy_ee_sample_t *out)
{
    if (!s || !pose || !out) return -1;
    lindy_ee_sample_t *n = slot(s, seq, t_us);
    if (!n) return -1;
    double x[LINDY_WIRE_X4_DIM];
    for (int i = 0; i < 4; i++) x[i] = pose[i] + draw(s, seq, i, i < 3 ? s->noise_m : s->noise_rad);
    lindy_wire_from_x4(x, n->pose);
    return deliver(s, t_us, out);
}

int lindy_ee_sensor_step_se3(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us, const double e[3], const double rot[9],
                             lindy_ee_sample_t *out)
{
    if (!s || !e || !rot || !out) return -1;
    lindy_ee_sample_t *n = slot(s, seq, t_us);
    if (!n) return -1;
    lindy_real_t nz[3], turn[9], noisy[9], eye[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, r[3];
    for (int i = 0; i < 3; i++) {
        n->pose[i] = e[i] + draw(s, seq, i, s->noise_m);
        nz[i] = (lindy_real_t)draw(s, seq, 3 + i, s->noise_rad);
    }
    /* the measured orientation exp([n]x) R, on the wire as its rotation vector */
    lindy_se3_rot_exp(nz, turn);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double acc = 0;
            for (int k = 0; k < 3; k++) acc += (double)turn[3 * i + k] * rot[3 * k + j];
            noisy[3 * i + j] = (lindy_real_t)acc;
        }
    lindy_se3_rot_log(noisy, eye, r);
    for (int i = 0; i < 3; i++) n->pose[3 + i] = (double)r[i];
    return deliver(s, t_us, out);
}
