/* The CAN faults between the simulator and the controller (sim_canfault.h), one at a time on
 * hand-made frames of the robot table (replies of every drive, the IMU's two frames, SYNC):
 *   nothing on: every frame through, in order; drop p: the share lost within 4 sigma of p;
 *   delay N: a tick's frames come out exactly N ticks later, in order; reorder 1: every pair
 *   swapped; corrupt 1: every reply and IMU frame refused by the controller's own decoders;
 *   bus-off T0, D: silence on both lanes for exactly D / period ticks, one BUSOFF error frame
 *   at the first and one RESTARTED after; error 1: one error-warning frame per tick; the SYNC
 *   never touched and last; the same seed the same frames, another seed others; bad settings
 *   refused with nothing changed. */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "imu.h"
#include "servo.h"
#include "sim_canfault.h"

#define P 0.001

static sim_worldfile_t WF;
static sim_canfault_t CF;

static void wf_reset(void)
{
    sim_worldfile_default(&WF);
}

/* One tick's frames as the simulator makes them: the reply of every drive, both IMU frames,
 * the SYNC last. Returns the count. */
static unsigned tick_frames(sim_frame_t *out, unsigned tick)
{
    const robot_t *r = robot_table();
    unsigned n = 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        servo_reply_t rep = {r->joint[j].drive.motor_id, 0.01 * (double)tick, 0.1 * (double)j, 1.0};
        memset(&out[n], 0, sizeof out[n]);
        ck_assert_int_eq(servo_encode_reply(&r->joint[j].drive, &rep, &out[n].f, NULL), 0);
        out[n].bus = r->joint[j].drive.bus;
        n++;
    }
    imu_quat_t q = {1.0, 0.0, 0.0, 0.0};
    double w[3] = {0.1, -0.2, 0.3};
    memset(&out[n], 0, sizeof out[n]);
    ck_assert_int_eq(imu_encode_quat(r->imu.quat_id, &q, &out[n].f), 0);
    out[n++].bus = r->imu.quat_bus;
    memset(&out[n], 0, sizeof out[n]);
    ck_assert_int_eq(imu_encode_rate(r->imu.rate_id, w, &out[n].f, NULL), 0);
    out[n++].bus = r->imu.rate_bus;
    memset(&out[n], 0, sizeof out[n]);
    out[n].bus = 0;
    out[n].f.id = 0x080;
    out[n].f.len = 1;
    out[n].f.data[0] = (uint8_t)tick;
    n++;
    return n;
}

static int same(const sim_frame_t *a, const sim_frame_t *b)
{
    return a->bus == b->bus && a->f.id == b->f.id && a->f.flags == b->f.flags && a->f.len == b->f.len &&
           memcmp(a->f.data, b->f.data, a->f.len) == 0;
}

static int is_sync(const sim_frame_t *f)
{
    return f->bus == 0 && f->f.id == 0x080 && f->f.flags == 0;
}

START_TEST(test_nothing_on_passes_everything_in_order)
{
    sim_frame_t in[32], out[64];
    wf_reset();
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    ck_assert_int_eq(CF.on, 0);
    unsigned n = tick_frames(in, 7);
    ck_assert_uint_eq(sim_canfault_pass(&CF, SIM_CF_TO_CTRL, 7, in, n, out, 64), n);
    for (unsigned i = 0; i < n; ++i) ck_assert(same(&in[i], &out[i]));
    ck_assert_int_eq(sim_canfault_init(&CF, NULL, robot_table(), P), 0);
    ck_assert_uint_eq(sim_canfault_pass(&CF, SIM_CF_TO_SIM, 7, in, n, out, 64), n);
    ck_assert(same(&in[n - 1], &out[n - 1]));
}
END_TEST

START_TEST(test_drop_share)
{
    sim_frame_t in[32], out[64];
    wf_reset();
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) WF.can[b].drop_p = 0.25;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    uint64_t sent = 0, got = 0;
    for (unsigned t = 0; t < 3000; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, out, 64);
        ck_assert(is_sync(&out[m - 1])); /* the SYNC is never dropped, and comes last */
        sent += n - 1u;
        got += m - 1u;
    }
    uint64_t dropped = 0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        sim_cf_counts_t c;
        sim_canfault_counts(&CF, b, &c);
        dropped += c.dropped;
    }
    ck_assert_uint_eq(dropped, sent - got);
    double share = (double)dropped / (double)sent, sd = sqrt(0.25 * 0.75 / (double)sent);
    ck_assert_double_lt(fabs(share - 0.25), 4.0 * sd); /* 42000 frames: 0.25 +- 0.0085 */
}
END_TEST

START_TEST(test_delay_whole_ticks)
{
    sim_frame_t in[10][32], out[64];
    unsigned n[10];
    wf_reset();
    WF.can[1].delay_ticks = 3;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    for (unsigned t = 0; t < 10; ++t) {
        n[t] = tick_frames(in[t], t);
        unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in[t], n[t], out, 64);
        /* bus 1's frames of this tick out now: those of tick t - 3, in their order */
        unsigned k = 0;
        for (unsigned i = 0; i < m; ++i) {
            if (out[i].bus != 1) continue;
            ck_assert_uint_ge(t, 3);
            while (in[t - 3u][k].bus != 1) k++;
            ck_assert(same(&out[i], &in[t - 3u][k]));
            k++;
        }
        unsigned on1 = 0;
        for (unsigned i = 0; i < n[t]; ++i) on1 += in[t][i].bus == 1;
        unsigned out1 = 0;
        for (unsigned i = 0; i < m; ++i) out1 += out[i].bus == 1;
        ck_assert_uint_eq(out1, t < 3 ? 0 : on1);
        ck_assert_uint_eq(m - out1, n[t] - on1); /* the other buses: no delay */
    }
}
END_TEST

START_TEST(test_reorder_swaps_pairs)
{
    sim_frame_t in[32], out[64];
    wf_reset();
    WF.can[2].reorder_p = 1.0;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    unsigned n = tick_frames(in, 1);
    unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, 1, in, n, out, 64);
    ck_assert_uint_eq(m, n);
    sim_frame_t b2[8], o2[8];
    unsigned nb = 0, no = 0;
    for (unsigned i = 0; i < n; ++i)
        if (in[i].bus == 2) b2[nb++] = in[i];
    for (unsigned i = 0; i < m; ++i)
        if (out[i].bus == 2) o2[no++] = out[i];
    ck_assert_uint_eq(nb, no);
    ck_assert_uint_ge(nb, 3);
    for (unsigned i = 0; i + 1u < nb; i += 2) {
        ck_assert(same(&o2[i], &b2[i + 1u]));
        ck_assert(same(&o2[i + 1u], &b2[i]));
    }
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_CTRL][2].c.reordered, nb / 2u);
}
END_TEST

START_TEST(test_corrupt_is_refused_by_the_decoders)
{
    const robot_t *r = robot_table();
    sim_frame_t in[32], out[64];
    wf_reset();
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) WF.can[b].corrupt_p = 1.0;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, r, P), 0);
    unsigned refused = 0, total = 0, by_field = 0;
    for (unsigned t = 0; t < 200; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, out, 64);
        ck_assert_uint_eq(m, n);
        for (unsigned i = 0; i < m; ++i) {
            if (is_sync(&out[i])) {
                ck_assert(same(&out[i], &in[n - 1]));
                continue;
            }
            servo_reply_t rep;
            imu_quat_t q;
            double w[3];
            total++;
            int k = imu_decode(&r->imu, out[i].bus, &out[i].f, &q, w, NULL);
            if (k == -ENOENT) k = servo_decode_reply(r, out[i].bus, &out[i].f, &rep, NULL);
            else ck_assert_int_lt(k, 0); /* an IMU frame, refused */
            if (k < 0) refused++;
            if (out[i].f.len == in[i].f.len) by_field++;
        }
    }
    ck_assert_uint_eq(refused, total);
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_CTRL][0].c.corrupted + CF.lane[SIM_CF_TO_CTRL][1].c.corrupted +
                          CF.lane[SIM_CF_TO_CTRL][2].c.corrupted + CF.lane[SIM_CF_TO_CTRL][3].c.corrupted,
                      total);
    /* both kinds drawn: a bad field (length kept) in about half the replies and orientations */
    ck_assert_uint_gt(by_field, total / 4u);
    ck_assert_uint_lt(by_field, total * 3u / 4u);
}
END_TEST

START_TEST(test_busoff_episode)
{
    sim_frame_t in[32], out[64];
    wf_reset();
    WF.can[3].busoff_t_s = 0.005;
    WF.can[3].busoff_dur_s = 0.003;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    for (unsigned t = 0; t < 12; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, out, 64);
        unsigned data3 = 0, err = 0;
        uint32_t bits = 0;
        for (unsigned i = 0; i < m; ++i) {
            if (out[i].bus != 3) continue;
            if (out[i].f.flags & HAL_CAN_FLAG_ERR) {
                err++;
                bits = out[i].f.id;
            } else {
                data3++;
            }
        }
        int off = t >= 5 && t < 8;
        ck_assert_int_eq(data3 == 0, off);
        ck_assert_uint_eq(err, (t == 5 || t == 8) ? 1u : 0u);
        if (t == 5) ck_assert_uint_eq(bits, HAL_CAN_ERR_BUSOFF);
        if (t == 8) ck_assert_uint_eq(bits, HAL_CAN_ERR_RESTARTED);
        /* the controller's commands on bus 3 are lost the same ticks */
        sim_frame_t cmd = {3, {0}}, got[4];
        cmd.f.id = robot_table()->joint[9].drive.cmd_id;
        cmd.f.len = 8;
        ck_assert_uint_eq(sim_canfault_pass(&CF, SIM_CF_TO_SIM, t, &cmd, 1, got, 4), off ? 0 : 1);
    }
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_CTRL][3].c.busoff_ticks, 3);
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_CTRL][3].c.error_frames, 2);
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_SIM][3].c.busoff_lost, 3);
}
END_TEST

START_TEST(test_error_frames_per_tick)
{
    sim_frame_t in[32], out[64];
    wf_reset();
    WF.can[0].error_p = 1.0;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    for (unsigned t = 0; t < 5; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned m = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, out, 64);
        ck_assert_uint_eq(m, n + 1u);
        ck_assert(is_sync(&out[m - 1u]));
        unsigned err = 0;
        for (unsigned i = 0; i < m; ++i) {
            if (!(out[i].f.flags & HAL_CAN_FLAG_ERR)) continue;
            err++;
            ck_assert_uint_eq(out[i].f.id, HAL_CAN_ERR_WARNING);
            ck_assert_uint_eq(out[i].bus, 0);
        }
        ck_assert_uint_eq(err, 1);
    }
    ck_assert_uint_eq(CF.lane[SIM_CF_TO_CTRL][0].c.error_frames, 5);
}
END_TEST

START_TEST(test_seeded)
{
    sim_frame_t in[32], a[64], b[64];
    static sim_canfault_t other;
    unsigned diff = 0;
    wf_reset();
    for (unsigned k = 0; k < STRIDE_MAX_BUSES; ++k) WF.can[k].drop_p = 0.3;
    WF.seed = 42;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    ck_assert_int_eq(sim_canfault_init(&other, &WF, robot_table(), P), 0);
    for (unsigned t = 0; t < 100; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned ma = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, a, 64);
        unsigned mb = sim_canfault_pass(&other, SIM_CF_TO_CTRL, t, in, n, b, 64);
        ck_assert_uint_eq(ma, mb);
        for (unsigned i = 0; i < ma; ++i) ck_assert(same(&a[i], &b[i]));
    }
    WF.seed = 43;
    ck_assert_int_eq(sim_canfault_init(&other, &WF, robot_table(), P), 0);
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    WF.seed = 42;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    for (unsigned t = 0; t < 100; ++t) {
        unsigned n = tick_frames(in, t);
        unsigned ma = sim_canfault_pass(&CF, SIM_CF_TO_CTRL, t, in, n, a, 64);
        unsigned mb = sim_canfault_pass(&other, SIM_CF_TO_CTRL, t, in, n, b, 64);
        diff += ma != mb;
    }
    ck_assert_uint_gt(diff, 50);
}
END_TEST

START_TEST(test_bad_settings_refused)
{
    wf_reset();
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    WF.can[0].drop_p = 0.5;
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), 0);
    sim_canfault_t before = CF;
#define REFUSED(field, value)                                                  \
    wf_reset();                                                                \
    WF.can[2].field = value;                                                   \
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), P), -EINVAL);  \
    ck_assert_int_eq(memcmp(&CF, &before, sizeof CF), 0)
    REFUSED(drop_p, 1.5);
    REFUSED(drop_p, -0.1);
    REFUSED(reorder_p, NAN);
    REFUSED(corrupt_p, 2.0);
    REFUSED(error_p, INFINITY);
    REFUSED(delay_ticks, 21u);
    REFUSED(busoff_dur_s, -1.0);
#undef REFUSED
    wf_reset();
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, robot_table(), 0.0), -EINVAL);
    ck_assert_int_eq(sim_canfault_init(&CF, &WF, NULL, P), -EINVAL);
}
END_TEST

static Suite *sim_canfault_suite(void)
{
    Suite *s = suite_create("sim_canfault");
    TCase *tc = tcase_create("faults");
    tcase_add_test(tc, test_nothing_on_passes_everything_in_order);
    tcase_add_test(tc, test_drop_share);
    tcase_add_test(tc, test_delay_whole_ticks);
    tcase_add_test(tc, test_reorder_swaps_pairs);
    tcase_add_test(tc, test_corrupt_is_refused_by_the_decoders);
    tcase_add_test(tc, test_busoff_episode);
    tcase_add_test(tc, test_error_frames_per_tick);
    tcase_add_test(tc, test_seeded);
    tcase_add_test(tc, test_bad_settings_refused);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_canfault_suite)
