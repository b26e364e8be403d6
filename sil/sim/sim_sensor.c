/* stride simulator — encoder and IMU imperfections (see sim_sensor.h). */
#include "sim_sensor.h"

#include <errno.h>
#include <math.h>
#include <string.h>

void sim_imu_truth(const sim_truth_t *t, sim_imu_sample_t *out)
{
    for (int i = 0; i < 4; ++i) out->quat[i] = t->pelvis_quat[i];
    for (int i = 0; i < 3; ++i) /* body rate = R^T w_world */
        out->rate_rad_s[i] = t->pelvis_R[i] * t->pelvis_omega_rad_s[0] + t->pelvis_R[3 + i] * t->pelvis_omega_rad_s[1] +
                             t->pelvis_R[6 + i] * t->pelvis_omega_rad_s[2];
}

static int in_range(double v, double lo, double hi)
{
    return isfinite(v) && v >= lo && v <= hi;
}

int sim_sensors_init(sim_sensors_t *ss, const sim_worldfile_t *wf, const robot_t *r, double period_s,
                     const sim_truth_t *t0)
{
    if (!ss || !r || !t0 || !isfinite(period_s) || !(period_s > 0.0)) return -EINVAL;
    sim_encoder_err_t enc[STRIDE_NUM_JOINTS];
    sim_imu_err_t imu;
    memset(enc, 0, sizeof enc);
    memset(&imu, 0, sizeof imu);
    if (wf) {
        memcpy(enc, wf->encoder, sizeof enc);
        imu = wf->imu;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (!in_range(enc[j].noise_rad, 0.0, 0.05) || !in_range(enc[j].offset_rad, -0.1, 0.1)) return -EINVAL;
    if (!in_range(imu.noise_rad, 0.0, 0.1) || !in_range(imu.rate_noise_rad_s, 0.0, 1.0) ||
        !in_range(imu.bias_rad_s, -0.5, 0.5) || !in_range(imu.drift_rad_s_sqrt_s, 0.0, 1.0) ||
        imu.latency_ticks > SIM_IMU_MAX_LATENCY || imu.period_ticks > SIM_IMU_MAX_PERIOD)
        return -EINVAL;
    memset(ss, 0, sizeof *ss);
    uint64_t seed = wf ? wf->seed : 1u;
    memcpy(ss->enc, enc, sizeof enc);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) sim_rng_seed(&ss->enc_rng[j], seed, SIM_RNG_ENCODER + j);
    ss->imu = imu;
    ss->period_ticks = imu.period_ticks ? imu.period_ticks : r->imu.period_ticks ? r->imu.period_ticks : 1u;
    ss->period_s = period_s;
    sim_rng_seed(&ss->att_rng, seed, SIM_RNG_IMU_ATT);
    sim_rng_seed(&ss->rate_rng, seed, SIM_RNG_IMU_RATE);
    sim_rng_seed(&ss->bias_rng, seed, SIM_RNG_IMU_BIAS);
    for (int i = 0; i < 3; ++i) {
        double b = fabs(imu.bias_rad_s);
        ss->bias_rad_s[i] = b > 0.0 ? (sim_rng_uniform(&ss->bias_rng) < 0.5 ? -b : b) : 0.0;
    }
    sim_imu_truth(t0, &ss->first);
    for (unsigned k = 0; k < SIM_IMU_RING; ++k) ss->ring[k] = ss->first;
    return 0;
}

double sim_sensors_encoder(sim_sensors_t *ss, unsigned j, double q_rad)
{
    const sim_encoder_err_t *e = &ss->enc[j];
    double q = q_rad;
    if (e->offset_rad < 0.0 || e->offset_rad > 0.0) q += e->offset_rad;
    if (e->noise_rad > 0.0) q += e->noise_rad * sim_rng_gauss(&ss->enc_rng[j]);
    return q;
}

/* q (x) exp(e / 2) for a small rotation vector e (body frame). */
static void rotate_body(double q[4], const double e[3])
{
    double a = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (!(a > 0.0)) return;
    double c = cos(0.5 * a), s = sin(0.5 * a) / a;
    double d[4] = {c, s * e[0], s * e[1], s * e[2]};
    double o[4] = {q[0] * d[0] - q[1] * d[1] - q[2] * d[2] - q[3] * d[3],
                   q[0] * d[1] + q[1] * d[0] + q[2] * d[3] - q[3] * d[2],
                   q[0] * d[2] - q[1] * d[3] + q[2] * d[0] + q[3] * d[1],
                   q[0] * d[3] + q[1] * d[2] - q[2] * d[1] + q[3] * d[0]};
    double n = sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2] + o[3] * o[3]);
    for (int i = 0; i < 4; ++i) q[i] = o[i] / n;
}

int sim_sensors_imu(sim_sensors_t *ss, uint64_t tick, const sim_truth_t *t, sim_imu_sample_t *out)
{
    const sim_imu_err_t *e = &ss->imu;
    sim_imu_truth(t, &ss->ring[tick % SIM_IMU_RING]);
    if (e->drift_rad_s_sqrt_s > 0.0) {
        double sd = e->drift_rad_s_sqrt_s * sqrt(ss->period_s);
        for (int i = 0; i < 3; ++i) ss->bias_rad_s[i] += sd * sim_rng_gauss(&ss->bias_rng);
    }
    if (tick == 0u || (tick - 1u) % ss->period_ticks != 0u) return 0;
    *out = tick >= e->latency_ticks ? ss->ring[(tick - e->latency_ticks) % SIM_IMU_RING] : ss->first;
    if (e->noise_rad > 0.0) {
        double v[3];
        for (int i = 0; i < 3; ++i) v[i] = e->noise_rad * sim_rng_gauss(&ss->att_rng);
        rotate_body(out->quat, v);
    }
    for (int i = 0; i < 3; ++i) {
        if (e->rate_noise_rad_s > 0.0) out->rate_rad_s[i] += e->rate_noise_rad_s * sim_rng_gauss(&ss->rate_rng);
        if (ss->bias_rad_s[i] < 0.0 || ss->bias_rad_s[i] > 0.0) out->rate_rad_s[i] += ss->bias_rad_s[i];
    }
    return 1;
}
