/* The end-effector sensor; see ee_sensor.h. */
#define _DEFAULT_SOURCE
#include "ee_sensor.h"

#include <math.h>
#include <string.h>

#include "faults.h"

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

int lindy_ee_sensor_step(lindy_ee_sensor_t *s, int64_t seq, int64_t t_us, const double pose[4], lindy_ee_sample_t *out)
{
    if (!s || !pose || !out) return -1;
    const int last = (s->next - 1 + LINDY_EE_SENSOR_RING) % LINDY_EE_SENSOR_RING;
    if (s->count > 0 && (seq <= s->ring[last].seq || t_us <= s->ring[last].t_us)) return -1;
    lindy_ee_sample_t *n = &s->ring[s->next];
    n->seq = seq;
    n->t_us = t_us;
    for (int i = 0; i < 4; i++) {
        const double a = i < 3 ? s->noise_m : s->noise_rad;
        /* the draw depends on the seed, the sample's period and the axis only */
        const double u = lindy_faults_uniform(lindy_faults_hash(s->seed, EE_NOISE_STREAM, (uint64_t)seq, (uint64_t)i));
        n->pose[i] = pose[i] + a * (2.0 * u - 1.0);
    }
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
