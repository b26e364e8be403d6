/* stride — the torso IMU's CAN frames: pure encode (simulator side) / decode (controller side).
 *
 * Two frames, ids and buses from the robot table (robot_imu_t), both sent every
 * robot_imu_t.period_ticks ticks:
 *
 *   orientation (IMU_QUAT_LEN = 8 bytes, id imu.quat_id on bus imu.quat_bus):
 *     bytes 0..1 w, 2..3 x, 4..5 y, 6..7 z: int16, big-endian two's complement,
 *     value = raw / IMU_QUAT_SCALE (raw 32767 is 1.0).
 *     The unit quaternion of the torso (pelvis) frame in the world frame:
 *     v_world = R(q) v_body. World: x forward, y left, z up.
 *   angular rate (IMU_RATE_LEN = 6 bytes, id imu.rate_id on bus imu.rate_bus):
 *     bytes 0..1 x, 2..3 y, 4..5 z: int16, big-endian, value = raw * IMU_RATE_LSB_RAD_S,
 *     in the body frame (what a gyro on the torso measures). Range +-32.767 rad/s.
 *
 * Encoding rounds to the nearest raw value and saturates at +-32767 (both signs alike).
 * A decoded quaternion must have a norm within IMU_QUAT_NORM_TOL of 1 (the int16 rounding
 * moves it by less than 1e-4); it is returned normalised.
 *
 * Double precision. Everything is RT-safe: O(1), no syscalls, nothing global.
 */
#ifndef STRIDE_IMU_H
#define STRIDE_IMU_H

#include <stdint.h>
#include "hal_can.h"
#include "robot.h"

#define IMU_QUAT_LEN 8u
#define IMU_RATE_LEN 6u
#define IMU_QUAT_SCALE 32767.0        /* raw per unit */
#define IMU_RATE_LSB_RAD_S 0.001      /* rad/s per raw count */
#define IMU_RAW_MAX 32767             /* encoders saturate to +-IMU_RAW_MAX */
#define IMU_QUAT_NORM_TOL 0.01        /* | |q| - 1 | accepted on encode and decode */

typedef struct {
    double w, x, y, z;
} imu_quat_t;

/* What imu_decode() found. */
typedef enum {
    IMU_FRAME_QUAT = 1,
    IMU_FRAME_RATE = 2
} imu_frame_kind_t;

/* Counters of imu_decode(), caller-owned (zero once); the decoder only increments. */
typedef struct {
    uint32_t quat_ok;
    uint32_t rate_ok;
    uint32_t not_data;  /* RTR or 29-bit frame on an IMU id               -> -EPROTO */
    uint32_t bad_len;   /* wrong length                                  -> -EINVAL */
    uint32_t bad_norm;  /* quaternion norm off 1 by more than the tolerance -> -ERANGE */
    uint32_t wrong_bus; /* an IMU id on another bus than the table's      -> -EXDEV */
} imu_rx_stats_t;

/* Encode the orientation frame. q must be finite with a norm within IMU_QUAT_NORM_TOL of 1; it
 * is normalised before rounding. Returns 0, or -EINVAL (non-finite, id beyond 11 bits),
 * -ERANGE (norm off); *f untouched on error. */
int imu_encode_quat(uint16_t id, const imu_quat_t *q, hal_can_frame_t *f);

/* Decode the orientation frame. Returns 0 with *out normalised; -EIO error frame, -EPROTO
 * RTR / 29-bit, -ENOENT f->id != id, -EINVAL length != 8, -ERANGE norm off (*out untouched). */
int imu_decode_quat(uint16_t id, const hal_can_frame_t *f, imu_quat_t *out);

/* Encode the angular-rate frame from w_rad_s[3] (body x, y, z). Components beyond +-32.767 rad/s
 * saturate; *clamped (may be NULL) gets bit i set for each component i that did.
 * Returns 0, or -EINVAL (non-finite, id beyond 11 bits; *f untouched). */
int imu_encode_rate(uint16_t id, const double w_rad_s[3], hal_can_frame_t *f, unsigned *clamped);

/* Decode the angular-rate frame into w_rad_s[3]. Returns 0, or -EIO/-EPROTO/-ENOENT as above,
 * -EINVAL for a length other than 6 (w_rad_s untouched). */
int imu_decode_rate(uint16_t id, const hal_can_frame_t *f, double w_rad_s[3]);

/* Controller side: decode any frame that arrived on bus `bus` against the table's IMU.
 * Returns IMU_FRAME_QUAT (with *q filled) or IMU_FRAME_RATE (with w_rad_s filled); -ENOENT
 * when the frame's id is neither IMU id, or it is an error frame (neither is counted: some other
 * frame, and error frames are the bus's to count, not the IMU's); -EXDEV when it
 * came on the wrong bus; else the error of the decoder above. Counted in *st (may be NULL). */
int imu_decode(const robot_imu_t *imu, unsigned bus, const hal_can_frame_t *f, imu_quat_t *q,
               double w_rad_s[3], imu_rx_stats_t *st);

/* Torso tilt: the angle between the body z axis and the world z axis, in [0, pi] rad,
 * independent of yaw: 2 atan2(sqrt(x^2 + y^2), sqrt(w^2 + z^2)) (well conditioned near 0,
 * unlike acos of R33). A quaternion that is not finite or has zero norm gives pi, the worst
 * tilt, so that a limit check on it trips rather than passes. */
double imu_tilt_rad(const imu_quat_t *q);

#endif /* STRIDE_IMU_H */
