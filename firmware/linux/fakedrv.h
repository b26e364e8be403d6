/* stride — in-process stand-in drives and IMU for walkctl --loopback (benchmarks, bench tests
 * without hardware or simulator). The tests' and benches' array form of one tick is
 * fakedrv_answer (tests/support/fakedrv_answer.h).
 *
 * Each of the robot table's twelve drives answers every frame addressed to it, as the MIT-mode
 * firmware does: enter / exit / zero special frames and commands alike get a reply. The model is
 * an ideal servo: in motor mode the joint is where the last command put it (position p, velocity
 * v) and reports the command's torque field (at that point the impedance law adds nothing); out
 * of motor mode it stays where it is and reports zero torque. It is not a
 * physics model, only enough for the loop to run its full per-tick work: decode, pattern,
 * kinematics, PD, encode, and the bus traffic. The stand-in IMU (fakedrv_imu) reports an
 * upright, still torso at the robot table's IMU period, so the controller's IMU path (decode,
 * tilt and freshness checks, torso feedback) runs as on the robot.
 *
 * RT-safe: fakedrv_handle is O(joints), no allocation, no I/O.
 */
#ifndef STRIDE_FAKEDRV_H
#define STRIDE_FAKEDRV_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"
#include "stride_config.h"

typedef struct {
    const robot_t *robot;
    /* the drives' side: shaft units, from each drive's zero (the table's calibration) */
    double q_rad[STRIDE_NUM_JOINTS];
    double qd_rad_s[STRIDE_NUM_JOINTS];
    double tau_Nm[STRIDE_NUM_JOINTS];
    uint8_t motor_mode[STRIDE_NUM_JOINTS];
    uint64_t frames;  /* frames handled */
    uint64_t ignored; /* frames addressed to no drive on that bus, or malformed */
} fakedrv_t;

/* All drives out of motor mode at the joint angles q0_rad (NULL: the zero pose), held as shaft
 * angles through the table's calibration. */
void fakedrv_init(fakedrv_t *d, const robot_t *robot, const double *q0_rad);

/* Handle one frame the controller sent on `bus`. Returns 1 with *reply filled (to be delivered
 * back on the same bus), 0 when no drive answers it (counted in ignored). */
int fakedrv_handle(fakedrv_t *d, unsigned bus, const hal_can_frame_t *in, hal_can_frame_t *reply);

/* The IMU frames due at controller tick `tick` (every robot->imu.period_ticks ticks, from tick
 * 0): the orientation frame (identity) and the rate frame (zero), with their buses. Returns how
 * many were written (0 or 2). */
unsigned fakedrv_imu(const fakedrv_t *d, uint64_t tick, hal_can_frame_t out[2], unsigned bus[2]);

/* Drives still in motor mode. */
unsigned fakedrv_in_motor_mode(const fakedrv_t *d);

#endif /* STRIDE_FAKEDRV_H */
