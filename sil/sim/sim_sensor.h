/* stride simulator — the sensors' imperfections: joint encoders and the torso IMU (the world
 * file's `encoder` and `imu` lines, sim_worldfile.h).
 *
 * Encoder (per joint): the angle a drive reports is q + offset + noise N(0, sd), drawn once per
 * reply (stream SIM_RNG_ENCODER + joint); the MIT frame's 16-bit quantisation comes on top, in
 * the codec. The drive's own loop (its PD on the wire gains) closes on the true angle: the
 * errors are those of the reading the controller gets. Velocity and torque are reported true.
 *
 * IMU (both frames, every period ticks: the world file's period, else the robot table's):
 *   - latency L ticks: the frames of tick k carry the state after tick k - L (a ring of the last
 *     SIM_IMU_MAX_LATENCY + 1 states; before L ticks have run, the starting state);
 *   - orientation: q_meas = q (x) exp(e / 2), e a rotation vector in the body frame with each
 *     component N(0, noise) (stream SIM_RNG_IMU_ATT), drawn per frame;
 *   - rate (body frame): w + bias + N(0, rate_noise) per axis (stream SIM_RNG_IMU_RATE), per
 *     frame; the bias starts at +-bias on each axis, its sign drawn per axis at init, and walks
 *     by N(0, drift sqrt(period_s)) per axis every tick (stream SIM_RNG_IMU_BIAS).
 * The controller latches damping when no orientation frame came for 25 ticks (ctrl.h,
 * imu_stale_ticks): its age reaches period - 1 just before a frame, so a period of up to 25
 * ticks keeps the IMU fresh and 26..50 (the world file allows 50) latches imu-stale damping
 * (walksim straight: at 26 ms, before the stand; tests/sil/test_sil_disturb.sh). A latency
 * delays every frame alike and does not change their spacing.
 *
 * With nothing on (no world file, or zero noise, offset, bias, drift and latency, the table's
 * period) every reading is the truth bit for bit and no number is drawn.
 *
 * No allocation; O(1) per call except init. Not RT code (the simulator's).
 */
#ifndef STRIDE_SIM_SENSOR_H
#define STRIDE_SIM_SENSOR_H

#include <stdint.h>

#include "robot.h"
#include "sim_rng.h"
#include "sim_world.h"
#include "sim_worldfile.h"

#define SIM_IMU_MAX_LATENCY 50u
#define SIM_IMU_MAX_PERIOD 50u
#define SIM_IMU_RING (SIM_IMU_MAX_LATENCY + 1u)
/* random streams (sim_rng.h) */
#define SIM_RNG_ENCODER 100u  /* + joint */
#define SIM_RNG_IMU_ATT 300u
#define SIM_RNG_IMU_RATE 301u
#define SIM_RNG_IMU_BIAS 302u

/* What the IMU frames of a tick carry. */
typedef struct {
    double quat[4];        /* w, x, y, z: torso in the world */
    double rate_rad_s[3];  /* body frame */
} sim_imu_sample_t;

typedef struct {
    sim_encoder_err_t enc[STRIDE_NUM_JOINTS];
    sim_rng_t enc_rng[STRIDE_NUM_JOINTS];
    sim_imu_err_t imu;
    uint32_t period_ticks;           /* in use */
    double period_s;                 /* the controller tick */
    sim_rng_t att_rng, rate_rng, bias_rng;
    double bias_rad_s[3];            /* the rate bias now */
    sim_imu_sample_t ring[SIM_IMU_RING]; /* the true state after tick k at k % SIM_IMU_RING */
    sim_imu_sample_t first;          /* the starting state */
} sim_sensors_t;

/* The true IMU sample of a state (body rate = R^T w_world). */
void sim_imu_truth(const sim_truth_t *t, sim_imu_sample_t *out);

/* From world file wf (NULL: the perfect sensors) and the robot table's IMU period; t0 is the
 * starting state. -EINVAL for a value outside sim_worldfile.h's ranges or period_s <= 0. */
int sim_sensors_init(sim_sensors_t *ss, const sim_worldfile_t *wf, const robot_t *r, double period_s,
                     const sim_truth_t *t0);

/* The angle drive j reports for true angle q_rad (draws one number when its noise is on). */
double sim_sensors_encoder(sim_sensors_t *ss, unsigned j, double q_rad);

/* Once per tick, after the physics of tick `tick` (1 = the first): record the state, walk the
 * bias; returns 1 with *out the frames' content when the IMU sends this tick ((tick - 1) %
 * period == 0), else 0. */
int sim_sensors_imu(sim_sensors_t *ss, uint64_t tick, const sim_truth_t *t, sim_imu_sample_t *out);

#endif /* STRIDE_SIM_SENSOR_H */
