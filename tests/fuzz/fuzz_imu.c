/* stride — fuzz target: the IMU frame decoder (firmware/core/imu.h) on frames from the bus.
 *
 * Input: byte 0 the bus, bytes 1..4 the id (little-endian; masked to 11 bits and folded onto
 * the table's two IMU ids unless bit 7 of byte 5 is set), byte 5 the flags, byte 6 the length,
 * then up to 8 data bytes (missing bytes read as 0).
 *
 * Checked beyond "no crash":
 *   - imu_decode agrees with imu_decode_quat / imu_decode_rate on the same frame;
 *   - a refused frame leaves q and w untouched and moves exactly the counter of its errno
 *     (none for -ENOENT: a frame on another id, or an error frame, whose id holds error bits);
 *   - an accepted quaternion has norm 1 and its raw norm was within IMU_QUAT_NORM_TOL of 1;
 *     encoding it again and decoding gives it back within the int16 rounding (1e-4);
 *   - an accepted rate is within +-IMU_RAW_MAX counts and imu_encode_rate gives back the same
 *     6 bytes (but for raw -32768, which the encoder saturates to -32767).
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "fuzz_check.h"
#include "imu.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int16_t be16(const uint8_t *b)
{
    return (int16_t)(uint16_t)((unsigned)b[0] << 8 | b[1]);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const robot_imu_t *imu = &robot_table()->imu;
    uint8_t b[15];
    memset(b, 0, sizeof b);
    memcpy(b, data, size < sizeof b ? size : sizeof b);
    const unsigned bus = b[0] % (STRIDE_MAX_BUSES + 1u);
    hal_can_frame_t f;
    memset(&f, 0, sizeof f);
    f.id = (uint32_t)b[1] | (uint32_t)b[2] << 8 | (uint32_t)b[3] << 16 | (uint32_t)b[4] << 24;
    if ((b[5] & 0x80u) == 0u) {
        const uint32_t ids[3] = {imu->quat_id, imu->rate_id, f.id & 0x7ffu};
        f.id = ids[(f.id >> 11) % 3u];
    }
    f.flags = b[5] & 0x7fu;
    f.len = b[6] % 16u < 9u ? b[6] % 16u : b[6];
    memcpy(f.data, b + 7, HAL_CAN_MAX_DLEN);

    imu_quat_t q, q0;
    double w[3], w0[3];
    memset(&q0, 0x5a, sizeof q0);
    memset(w0, 0x5a, sizeof w0);
    q = q0;
    memcpy(w, w0, sizeof w);
    imu_rx_stats_t st, st0;
    memset(&st0, 0, sizeof st0);
    st = st0;
    const int k = imu_decode(imu, bus, &f, &q, w, &st);
    const uint32_t total = st.quat_ok + st.rate_ok + st.not_data + st.bad_len + st.bad_norm +
                           st.wrong_bus;
    if (k < 0) {
        FUZZ_CHECK(memcmp(&q, &q0, sizeof q) == 0 && memcmp(w, w0, sizeof w) == 0);
        switch (k) {
        case -ENOENT:
            /* error frames are not the IMU's whatever their id (it holds error bits) */
            FUZZ_CHECK(total == 0u && ((f.flags & HAL_CAN_FLAG_ERR) != 0u ||
                                       (f.id != imu->quat_id && f.id != imu->rate_id)));
            break;
        case -EIO:
        case -EPROTO: FUZZ_CHECK(total == 1u && st.not_data == 1u); break;
        case -EINVAL: FUZZ_CHECK(total == 1u && st.bad_len == 1u); break;
        case -ERANGE: FUZZ_CHECK(total == 1u && st.bad_norm == 1u); break;
        case -EXDEV: FUZZ_CHECK(total == 1u && st.wrong_bus == 1u); break;
        default: FUZZ_CHECK(k == -ENOENT); /* an errno the contract does not name */
        }
        return 0;
    }
    FUZZ_CHECK(total == 1u);
    FUZZ_CHECK((f.flags & (HAL_CAN_FLAG_EXT | HAL_CAN_FLAG_RTR | HAL_CAN_FLAG_ERR)) == 0u);
    if (k == IMU_FRAME_QUAT) {
        FUZZ_CHECK(st.quat_ok == 1u && f.id == imu->quat_id && bus == imu->quat_bus);
        FUZZ_CHECK(memcmp(w, w0, sizeof w) == 0);
        imu_quat_t q1 = q0;
        FUZZ_CHECK(imu_decode_quat(imu->quat_id, &f, &q1) == 0 && memcmp(&q, &q1, sizeof q) == 0);
        double raw_n2 = 0.0;
        for (unsigned i = 0; i < 4u; i++) {
            const double c = (double)be16(f.data + 2u * i) / IMU_QUAT_SCALE;
            raw_n2 += c * c;
        }
        FUZZ_CHECK(fabs(sqrt(raw_n2) - 1.0) <= IMU_QUAT_NORM_TOL);
        const double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
        FUZZ_CHECK(fabs(n - 1.0) < 1e-12);
        hal_can_frame_t g;
        FUZZ_CHECK(imu_encode_quat(imu->quat_id, &q, &g) == 0);
        imu_quat_t q2;
        FUZZ_CHECK(imu_decode_quat(imu->quat_id, &g, &q2) == 0);
        FUZZ_CHECK(fabs(q2.w - q.w) < 1e-4 && fabs(q2.x - q.x) < 1e-4 && fabs(q2.y - q.y) < 1e-4 &&
                   fabs(q2.z - q.z) < 1e-4);
        const double tilt = imu_tilt_rad(&q);
        FUZZ_CHECK(tilt >= 0.0 && tilt <= 3.14159265358979324);
        return 0;
    }
    FUZZ_CHECK(k == IMU_FRAME_RATE);
    FUZZ_CHECK(st.rate_ok == 1u && f.id == imu->rate_id && bus == imu->rate_bus);
    FUZZ_CHECK(memcmp(&q, &q0, sizeof q) == 0);
    double w1[3];
    FUZZ_CHECK(imu_decode_rate(imu->rate_id, &f, w1) == 0 && memcmp(w, w1, sizeof w) == 0);
    for (unsigned i = 0; i < 3u; i++) {
        FUZZ_CHECK(fabs(w[i]) <= (double)(IMU_RAW_MAX + 1) * IMU_RATE_LSB_RAD_S + 1e-9);
    }
    hal_can_frame_t g;
    unsigned clamped = 0u;
    FUZZ_CHECK(imu_encode_rate(imu->rate_id, w, &g, &clamped) == 0);
    for (unsigned i = 0; i < 3u; i++) {
        const int16_t in = be16(f.data + 2u * i), out = be16(g.data + 2u * i);
        FUZZ_CHECK(out == in || (in == -32768 && out == -IMU_RAW_MAX));
    }
    return 0;
}
