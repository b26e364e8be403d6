/* stride — the torso IMU's CAN frames (see imu.h for the layout). */
#include "imu.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

#define IMU_PI 3.14159265358979323846

/* Round to the nearest int16 count, saturating at +-IMU_RAW_MAX. *sat set when it saturated
 * (a value that rounds onto the end is not saturated). v is finite. */
static int16_t to_raw(double v, int *sat)
{
    const double lim = (double)IMU_RAW_MAX;
    const double r = v >= 0.0 ? floor(v + 0.5) : -floor(-v + 0.5);
    *sat = 0;
    if (r > lim) {
        *sat = 1;
        return (int16_t)IMU_RAW_MAX;
    }
    if (r < -lim) {
        *sat = 1;
        return (int16_t)-IMU_RAW_MAX;
    }
    return (int16_t)r;
}

static void put16(uint8_t *b, int16_t v)
{
    const uint16_t u = (uint16_t)v;
    b[0] = (uint8_t)(u >> 8);
    b[1] = (uint8_t)(u & 0xFFu);
}

static double get16(const uint8_t *b)
{
    const uint16_t u = (uint16_t)(((unsigned)b[0] << 8) | b[1]);
    const int32_t s = u >= 0x8000u ? (int32_t)u - 65536 : (int32_t)u;
    return (double)s;
}

static int frame_check(uint16_t id, const hal_can_frame_t *f, uint8_t len)
{
    if ((f->flags & HAL_CAN_FLAG_ERR) != 0u) {
        return -EIO;
    }
    if ((f->flags & (HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_EXT)) != 0u) {
        return -EPROTO;
    }
    if (f->id != id) {
        return -ENOENT;
    }
    if (f->len != len) {
        return -EINVAL;
    }
    return 0;
}

int imu_encode_quat(uint16_t id, const imu_quat_t *q, hal_can_frame_t *f)
{
    if (q == NULL || f == NULL || id > HAL_CAN_SFF_MASK) {
        return -EINVAL;
    }
    if (!isfinite(q->w) || !isfinite(q->x) || !isfinite(q->y) || !isfinite(q->z)) {
        return -EINVAL;
    }
    const double n = sqrt(q->w * q->w + q->x * q->x + q->y * q->y + q->z * q->z);
    if (!(fabs(n - 1.0) <= IMU_QUAT_NORM_TOL)) {
        return -ERANGE;
    }
    const double c[4] = {q->w / n, q->x / n, q->y / n, q->z / n};
    hal_can_frame_init(f, id, (uint8_t)IMU_QUAT_LEN);
    for (unsigned i = 0; i < 4u; i++) {
        int sat;
        put16(&f->data[2u * i], to_raw(c[i] * IMU_QUAT_SCALE, &sat));
    }
    return 0;
}

int imu_decode_quat(uint16_t id, const hal_can_frame_t *f, imu_quat_t *out)
{
    if (f == NULL || out == NULL) {
        return -EINVAL;
    }
    int err = frame_check(id, f, (uint8_t)IMU_QUAT_LEN);
    if (err) {
        return err;
    }
    double c[4];
    for (unsigned i = 0; i < 4u; i++) {
        c[i] = get16(&f->data[2u * i]) / IMU_QUAT_SCALE;
    }
    const double n = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3]);
    if (!(fabs(n - 1.0) <= IMU_QUAT_NORM_TOL)) {
        return -ERANGE;
    }
    out->w = c[0] / n;
    out->x = c[1] / n;
    out->y = c[2] / n;
    out->z = c[3] / n;
    return 0;
}

int imu_encode_rate(uint16_t id, const double w_rad_s[3], hal_can_frame_t *f, unsigned *clamped)
{
    if (w_rad_s == NULL || f == NULL || id > HAL_CAN_SFF_MASK) {
        return -EINVAL;
    }
    for (unsigned i = 0; i < 3u; i++) {
        if (!isfinite(w_rad_s[i])) {
            return -EINVAL;
        }
    }
    unsigned cl = 0u;
    hal_can_frame_init(f, id, (uint8_t)IMU_RATE_LEN);
    for (unsigned i = 0; i < 3u; i++) {
        int sat;
        put16(&f->data[2u * i], to_raw(w_rad_s[i] / IMU_RATE_LSB_RAD_S, &sat));
        if (sat) {
            cl |= 1u << i;
        }
    }
    if (clamped != NULL) {
        *clamped = cl;
    }
    return 0;
}

int imu_decode_rate(uint16_t id, const hal_can_frame_t *f, double w_rad_s[3])
{
    if (f == NULL || w_rad_s == NULL) {
        return -EINVAL;
    }
    int err = frame_check(id, f, (uint8_t)IMU_RATE_LEN);
    if (err) {
        return err;
    }
    for (unsigned i = 0; i < 3u; i++) {
        w_rad_s[i] = get16(&f->data[2u * i]) * IMU_RATE_LSB_RAD_S;
    }
    return 0;
}

static int count(imu_rx_stats_t *st, int ret)
{
    if (st != NULL) {
        switch (ret) {
        case IMU_FRAME_QUAT: st->quat_ok++; break;
        case IMU_FRAME_RATE: st->rate_ok++; break;
        case -EPROTO: st->not_data++; break;
        case -EINVAL: st->bad_len++; break;
        case -ERANGE: st->bad_norm++; break;
        case -EXDEV: st->wrong_bus++; break;
        default: break;
        }
    }
    return ret;
}

int imu_decode(const robot_imu_t *imu, unsigned bus, const hal_can_frame_t *f, imu_quat_t *q,
               double w_rad_s[3], imu_rx_stats_t *st)
{
    if (imu == NULL || f == NULL || q == NULL || w_rad_s == NULL) {
        return -EINVAL;
    }
    if ((f->flags & HAL_CAN_FLAG_ERR) != 0u) {
        return -ENOENT; /* error frames are the bus's business, not the IMU's */
    }
    if (f->id == imu->quat_id) {
        if (bus != imu->quat_bus) {
            return count(st, -EXDEV);
        }
        int err = imu_decode_quat(imu->quat_id, f, q);
        return count(st, err ? err : IMU_FRAME_QUAT);
    }
    if (f->id == imu->rate_id) {
        if (bus != imu->rate_bus) {
            return count(st, -EXDEV);
        }
        int err = imu_decode_rate(imu->rate_id, f, w_rad_s);
        return count(st, err ? err : IMU_FRAME_RATE);
    }
    return -ENOENT;
}

double imu_tilt_rad(const imu_quat_t *q)
{
    if (q == NULL || !isfinite(q->w) || !isfinite(q->x) || !isfinite(q->y) || !isfinite(q->z)) {
        return IMU_PI;
    }
    const double a = sqrt(q->x * q->x + q->y * q->y);
    const double b = sqrt(q->w * q->w + q->z * q->z);
    if (!(a > 0.0) && !(b > 0.0)) {
        return IMU_PI;
    }
    return 2.0 * atan2(a, b);
}
