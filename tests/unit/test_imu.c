/* Check suite: the IMU frame codec (firmware/core/imu.h). Goldens packed by hand: int16
 * big-endian two's complement, raw = round(value * 32767) for the quaternion and
 * raw = round(value / 0.001) for the rate. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "can_test_frames.h"
#include "check_main.h"
#include "imu.h"

#define TEST_PI 3.14159265358979323846

START_TEST(test_quat_golden_identity)
{
    /* (1, 0, 0, 0): w = 32767 = 0x7FFF. */
    const uint8_t golden[8] = {0x7F, 0xFF, 0, 0, 0, 0, 0, 0};
    imu_quat_t q = {1.0, 0.0, 0.0, 0.0}, out;
    hal_can_frame_t f;
    ck_assert_int_eq(imu_encode_quat(0x0A1, &q, &f), 0);
    ck_assert_uint_eq(f.id, 0x0A1u);
    ck_assert_uint_eq(f.len, 8u);
    ck_assert_uint_eq(f.flags, 0u);
    ck_assert_mem_eq(f.data, golden, 8);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), 0);
    ck_assert_double_eq_tol(out.w, 1.0, 1e-15);
    ck_assert_double_eq_tol(out.x, 0.0, 1e-15);
    ck_assert_double_eq_tol(imu_tilt_rad(&out), 0.0, 1e-12);
}
END_TEST

START_TEST(test_quat_golden_signed)
{
    /* (0.6, 0, -0.8, 0): 0.6 * 32767 = 19660.2 -> 19660 = 0x4CCC;
     * -0.8 * 32767 = -26213.6 -> -26214 -> 65536 - 26214 = 39322 = 0x999A. */
    const uint8_t golden[8] = {0x4C, 0xCC, 0x00, 0x00, 0x99, 0x9A, 0x00, 0x00};
    imu_quat_t q = {0.6, 0.0, -0.8, 0.0}, out;
    hal_can_frame_t f;
    ck_assert_int_eq(imu_encode_quat(0x0A1, &q, &f), 0);
    ck_assert_mem_eq(f.data, golden, 8);

    hal_can_frame_t g = test_frame(0x0A1, 8, golden);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &g, &out), 0);
    /* Normalised from (19660, 0, -26214, 0) / 32767. */
    const double n = sqrt(19660.0 * 19660.0 + 26214.0 * 26214.0);
    ck_assert_double_eq_tol(out.w, 19660.0 / n, 1e-15);
    ck_assert_double_eq_tol(out.y, -26214.0 / n, 1e-15);
    ck_assert_double_eq_tol(out.x, 0.0, 1e-15);
    /* A rotation about y: body z tilts by the angle whose cosine is R33 = 1 - 2 y^2. */
    ck_assert_double_eq_tol(imu_tilt_rad(&out), acos(1.0 - 2.0 * out.y * out.y), 1e-12);
    ck_assert_double_eq_tol(imu_tilt_rad(&q), acos(1.0 - 2.0 * 0.64), 1e-12);

    /* 90 deg about x: cos 45 = sin 45 = 0.70710678 -> 23169.77 -> 23170 = 0x5A82. */
    const double h = sqrt(0.5);
    imu_quat_t qx = {h, h, 0.0, 0.0};
    const uint8_t golden_x[8] = {0x5A, 0x82, 0x5A, 0x82, 0, 0, 0, 0};
    ck_assert_int_eq(imu_encode_quat(0x0A1, &qx, &f), 0);
    ck_assert_mem_eq(f.data, golden_x, 8);
    ck_assert_double_eq_tol(imu_tilt_rad(&qx), TEST_PI / 2.0, 1e-12);
}
END_TEST

START_TEST(test_quat_rejects)
{
    imu_quat_t out = {9.0, 9.0, 9.0, 9.0};
    const imu_quat_t untouched = out;
    hal_can_frame_t f;
    /* Norm 0.5: (16384, 0, 0, 0). */
    const uint8_t half[8] = {0x40, 0x00, 0, 0, 0, 0, 0, 0};
    f = test_frame(0x0A1, 8, half);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -ERANGE);
    const uint8_t zero[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    f = test_frame(0x0A1, 8, zero);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -ERANGE);
    /* Norm 2: all four components at 1.0. */
    const uint8_t big[8] = {0x7F, 0xFF, 0x7F, 0xFF, 0x7F, 0xFF, 0x7F, 0xFF};
    f = test_frame(0x0A1, 8, big);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -ERANGE);
    const uint8_t ident[8] = {0x7F, 0xFF, 0, 0, 0, 0, 0, 0};
    f = test_frame(0x0A1, 7, ident);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -EINVAL);
    f = test_frame(0x0A2, 8, ident);
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -ENOENT);
    f = test_frame(0x0A1, 8, ident);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -EPROTO);
    f.flags = HAL_CAN_FLAG_ERR;
    ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), -EIO);
    ck_assert_mem_eq(&out, &untouched, sizeof out);

    /* Encoder: non-finite and non-unit input refused, frame untouched. */
    hal_can_frame_t g;
    memset(&g, 0x33, sizeof g);
    const hal_can_frame_t before = g;
    imu_quat_t bad = {NAN, 0.0, 0.0, 0.0};
    ck_assert_int_eq(imu_encode_quat(0x0A1, &bad, &g), -EINVAL);
    imu_quat_t inf = {1.0, INFINITY, 0.0, 0.0};
    ck_assert_int_eq(imu_encode_quat(0x0A1, &inf, &g), -EINVAL);
    imu_quat_t off = {1.1, 0.0, 0.0, 0.0};
    ck_assert_int_eq(imu_encode_quat(0x0A1, &off, &g), -ERANGE);
    imu_quat_t ok = {1.0, 0.0, 0.0, 0.0};
    ck_assert_int_eq(imu_encode_quat(0x800, &ok, &g), -EINVAL);
    ck_assert_mem_eq(&g, &before, sizeof g);
}
END_TEST

START_TEST(test_rate_golden)
{
    /* (0.5, -1.234, 32.767) rad/s: 500 = 0x01F4; -1234 -> 65536 - 1234 = 64302 = 0xFB2E;
     * 32767 = 0x7FFF. */
    const uint8_t golden[6] = {0x01, 0xF4, 0xFB, 0x2E, 0x7F, 0xFF};
    const double w[3] = {0.5, -1.234, 32.767};
    hal_can_frame_t f;
    unsigned clamped = 9u;
    ck_assert_int_eq(imu_encode_rate(0x0A2, w, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 0u);
    ck_assert_uint_eq(f.id, 0x0A2u);
    ck_assert_uint_eq(f.len, 6u);
    ck_assert_mem_eq(f.data, golden, 6);
    double out[3];
    ck_assert_int_eq(imu_decode_rate(0x0A2, &f, out), 0);
    ck_assert_double_eq_tol(out[0], 0.5, 1e-12);
    ck_assert_double_eq_tol(out[1], -1.234, 1e-12);
    ck_assert_double_eq_tol(out[2], 32.767, 1e-12);

    /* Saturation: 40 -> 32767 = 7FFF, -40 -> -32767 = 8001, 0.0004 -> 0. */
    const double sat[3] = {40.0, -40.0, 0.0004};
    const uint8_t golden_sat[6] = {0x7F, 0xFF, 0x80, 0x01, 0x00, 0x00};
    ck_assert_int_eq(imu_encode_rate(0x0A2, sat, &f, &clamped), 0);
    ck_assert_uint_eq(clamped, 3u);
    ck_assert_mem_eq(f.data, golden_sat, 6);
    /* -32768 on the wire decodes (from some other IMU) as -32.768 rad/s. */
    const uint8_t minraw[6] = {0x80, 0x00, 0, 0, 0, 0};
    hal_can_frame_t g = test_frame(0x0A2, 6, minraw);
    ck_assert_int_eq(imu_decode_rate(0x0A2, &g, out), 0);
    ck_assert_double_eq_tol(out[0], -32.768, 1e-12);
}
END_TEST

START_TEST(test_rate_rejects)
{
    const double nan3[3] = {0.0, NAN, 0.0};
    hal_can_frame_t f;
    memset(&f, 0x11, sizeof f);
    const hal_can_frame_t before = f;
    ck_assert_int_eq(imu_encode_rate(0x0A2, nan3, &f, NULL), -EINVAL);
    ck_assert_mem_eq(&f, &before, sizeof f);
    double out[3] = {7.0, 7.0, 7.0};
    const uint8_t b[8] = {0};
    f = test_frame(0x0A2, 8, b);
    ck_assert_int_eq(imu_decode_rate(0x0A2, &f, out), -EINVAL);
    f = test_frame(0x0A1, 6, b);
    ck_assert_int_eq(imu_decode_rate(0x0A2, &f, out), -ENOENT);
    f = test_frame(0x0A2, 6, b);
    f.flags = HAL_CAN_FLAG_EXT;
    ck_assert_int_eq(imu_decode_rate(0x0A2, &f, out), -EPROTO);
    ck_assert_double_eq(out[0], 7.0);
}
END_TEST

START_TEST(test_tilt_ignores_yaw)
{
    /* q = qz(0.7) * qx(0.3), multiplied out by hand (Hamilton product):
     * (ca cb, ca sb, sa sb, sa cb) with a = 0.35, b = 0.15. The tilt is 0.3, whatever the yaw. */
    const double ca = cos(0.35), sa = sin(0.35), cb = cos(0.15), sb = sin(0.15);
    imu_quat_t q = {ca * cb, ca * sb, sa * sb, sa * cb};
    ck_assert_double_eq_tol(imu_tilt_rad(&q), 0.3, 1e-12);
    /* Pure yaw: no tilt. */
    imu_quat_t yaw = {cos(1.2), 0.0, 0.0, sin(1.2)};
    ck_assert_double_eq_tol(imu_tilt_rad(&yaw), 0.0, 1e-12);
    /* Upside down (pi about x). */
    imu_quat_t flip = {0.0, 1.0, 0.0, 0.0};
    ck_assert_double_eq_tol(imu_tilt_rad(&flip), TEST_PI, 1e-12);
    /* Tiny tilt stays accurate (acos of R33 would lose it). */
    imu_quat_t tiny = {cos(0.5e-7), sin(0.5e-7), 0.0, 0.0};
    ck_assert_double_eq_tol(imu_tilt_rad(&tiny), 1e-7, 1e-15);
    /* Garbage gives the worst tilt, never NaN. */
    imu_quat_t nanq = {NAN, 0.0, 0.0, 0.0};
    ck_assert_double_eq_tol(imu_tilt_rad(&nanq), TEST_PI, 1e-15);
    imu_quat_t zero = {0.0, 0.0, 0.0, 0.0};
    ck_assert_double_eq_tol(imu_tilt_rad(&zero), TEST_PI, 1e-15);
    ck_assert_double_eq_tol(imu_tilt_rad(NULL), TEST_PI, 1e-15);
}
END_TEST

START_TEST(test_decode_against_table)
{
    robot_imu_t imu;
    memset(&imu, 0, sizeof imu);
    imu.quat_bus = 1;
    imu.quat_id = 0x0A1;
    imu.rate_bus = 3;
    imu.rate_id = 0x0A2;
    imu.period_ticks = 4;
    imu_rx_stats_t st;
    memset(&st, 0, sizeof st);
    imu_quat_t q;
    double w[3];
    const uint8_t ident[8] = {0x7F, 0xFF, 0, 0, 0, 0, 0, 0};
    const uint8_t rate[6] = {0x01, 0xF4, 0xFB, 0x2E, 0x7F, 0xFF};
    hal_can_frame_t f = test_frame(0x0A1, 8, ident);
    ck_assert_int_eq(imu_decode(&imu, 1, &f, &q, w, &st), IMU_FRAME_QUAT);
    ck_assert_double_eq_tol(q.w, 1.0, 1e-15);
    ck_assert_int_eq(imu_decode(&imu, 3, &f, &q, w, &st), -EXDEV);
    f = test_frame(0x0A2, 6, rate);
    ck_assert_int_eq(imu_decode(&imu, 3, &f, &q, w, &st), IMU_FRAME_RATE);
    ck_assert_double_eq_tol(w[1], -1.234, 1e-12);
    ck_assert_int_eq(imu_decode(&imu, 1, &f, &q, w, &st), -EXDEV);
    f = test_frame(0x0A2, 5, rate);
    ck_assert_int_eq(imu_decode(&imu, 3, &f, &q, w, &st), -EINVAL);
    const uint8_t half[8] = {0x40, 0x00, 0, 0, 0, 0, 0, 0};
    f = test_frame(0x0A1, 8, half);
    ck_assert_int_eq(imu_decode(&imu, 1, &f, &q, w, &st), -ERANGE);
    f = test_frame(0x0A1, 8, ident);
    f.flags = HAL_CAN_FLAG_RTR;
    ck_assert_int_eq(imu_decode(&imu, 1, &f, &q, w, &st), -EPROTO);
    f = test_frame(0x105, 6, rate); /* a drive reply: not the IMU's, not counted */
    ck_assert_int_eq(imu_decode(&imu, 1, &f, &q, w, &st), -ENOENT);
    ck_assert_uint_eq(st.quat_ok, 1u);
    ck_assert_uint_eq(st.rate_ok, 1u);
    ck_assert_uint_eq(st.wrong_bus, 2u);
    ck_assert_uint_eq(st.bad_len, 1u);
    ck_assert_uint_eq(st.bad_norm, 1u);
    ck_assert_uint_eq(st.not_data, 1u);

    /* The real table's IMU decodes its own frames on its own buses. */
    const robot_imu_t *ri = &robot_table()->imu;
    imu_quat_t one = {1.0, 0.0, 0.0, 0.0};
    ck_assert_int_eq(imu_encode_quat(ri->quat_id, &one, &f), 0);
    ck_assert_int_eq(imu_decode(ri, ri->quat_bus, &f, &q, w, NULL), IMU_FRAME_QUAT);
    ck_assert_int_eq(imu_encode_rate(ri->rate_id, w, &f, NULL), 0);
    ck_assert_int_eq(imu_decode(ri, ri->rate_bus, &f, &q, w, NULL), IMU_FRAME_RATE);
}
END_TEST

START_TEST(test_round_trip)
{
    /* Random-ish unit quaternions round-trip within the int16 step. */
    for (int i = 0; i < 500; i++) {
        const double a = 0.013 * i, b = 0.029 * i, c = 0.007 * i;
        imu_quat_t q = {cos(a) * cos(b), sin(a) * cos(c), cos(a) * sin(b), sin(a) * sin(c)};
        const double n = sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
        q.w /= n; q.x /= n; q.y /= n; q.z /= n;
        hal_can_frame_t f;
        imu_quat_t out;
        ck_assert_int_eq(imu_encode_quat(0x0A1, &q, &f), 0);
        ck_assert_int_eq(imu_decode_quat(0x0A1, &f, &out), 0);
        ck_assert_double_le(fabs(out.w - q.w), 1.0 / 32767.0);
        ck_assert_double_le(fabs(out.x - q.x), 1.0 / 32767.0);
        ck_assert_double_le(fabs(out.y - q.y), 1.0 / 32767.0);
        ck_assert_double_le(fabs(out.z - q.z), 1.0 / 32767.0);
        ck_assert_double_le(fabs(imu_tilt_rad(&out) - imu_tilt_rad(&q)), 1e-3);
    }
}
END_TEST

static Suite *imu_suite(void)
{
    Suite *s = suite_create("imu");
    TCase *tc = tcase_create("codec");
    tcase_add_test(tc, test_quat_golden_identity);
    tcase_add_test(tc, test_quat_golden_signed);
    tcase_add_test(tc, test_quat_rejects);
    tcase_add_test(tc, test_rate_golden);
    tcase_add_test(tc, test_rate_rejects);
    tcase_add_test(tc, test_tilt_ignores_yaw);
    tcase_add_test(tc, test_decode_against_table);
    tcase_add_test(tc, test_round_trip);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(imu_suite)
