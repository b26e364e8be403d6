/* Check suite for firmware/core/cmd.c: command validation. Golden numbers are worked out by
 * hand in the comments (a step period of 0.5 s, a bucket of 5 tokens refilled at 2 per second). */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "check_main.h"
#include "cmd.h"

static gait_params_t test_gait(void)
{
    gait_params_t p;
    memset(&p, 0, sizeof p);
    p.z_c_m = 0.5;
    p.g_mps2 = 9.80665;
    p.t_single_s = 0.4;
    p.t_double_s = 0.1;
    p.weight_a = 10.0;
    p.weight_b = 1.0;
    p.foot_sep_m = 0.2;
    p.lift_m = 0.05;
    p.max_length_m = 0.3;
    p.max_lateral_m = 0.1;
    p.max_turn_rad = 0.4;
    p.foot_length_m = 0.21;
    p.foot_width_m = 0.10;
    return p;
}

static cmd_limits_t test_limits(void)
{
    gait_params_t p = test_gait();
    cmd_limits_t lim;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 2.0, 5.0, &lim), 0);
    return lim;
}

static cmd_t steps_cmd(int64_t seq, double len, double lat, double turn)
{
    cmd_t c;
    memset(&c, 0, sizeof c);
    c.seq = seq;
    c.kind = CMD_KIND_STEPS;
    c.n_steps = 2;
    c.steps[0].length_m = len;
    c.steps[0].lateral_m = lat;
    c.steps[0].turn_rad = turn;
    c.steps[1] = c.steps[0];
    return c;
}

START_TEST(limits_from_gait_checks)
{
    gait_params_t p = test_gait();
    cmd_limits_t lim;
    memset(&lim, 0x5A, sizeof lim);
    cmd_limits_t before = lim;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 0.0, 5.0, &lim), -EINVAL);
    ck_assert_int_eq(cmd_limits_from_gait(&p, 2.0, 0.5, &lim), -EINVAL);
    ck_assert_int_eq(cmd_limits_from_gait(&p, (double)NAN, 5.0, &lim), -EINVAL);
    p.t_single_s = -0.5;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 2.0, 5.0, &lim), -EINVAL);
    p = test_gait();
    p.max_length_m = (double)INFINITY;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 2.0, 5.0, &lim), -EINVAL);
    ck_assert_int_eq(memcmp(&lim, &before, sizeof lim), 0);
    p = test_gait();
    ck_assert_int_eq(cmd_limits_from_gait(&p, 2.0, 5.0, &lim), 0);
    ck_assert_double_eq_tol(lim.step_period_s, 0.5, 1e-15);
    ck_assert_double_eq_tol(lim.max_length_m, 0.3, 1e-15);
}
END_TEST

START_TEST(steps_accepted_and_copied)
{
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_t c = steps_cmd(1, 0.25, -0.05, 0.3), out;
    cmd_verdict_t vd;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 1.0, &out, &vd), 0);
    ck_assert_int_eq(vd.reason, CMD_R_OK);
    ck_assert_int_eq(vd.seq_jump, 0);
    ck_assert_int_eq(out.kind, CMD_KIND_STEPS);
    ck_assert_int_eq(out.n_steps, 2);
    ck_assert_double_eq_tol(out.steps[1].length_m, 0.25, 1e-15);
    ck_assert_double_eq_tol(out.steps[1].lateral_m, -0.05, 1e-15);
    ck_assert_double_eq_tol(out.steps[1].turn_rad, 0.3, 1e-15);
    ck_assert_int_eq(v.last_seq, 1);
    ck_assert_uint_eq(v.n_accepted, 1);
    /* exactly at the limit is inside */
    c = steps_cmd(2, 0.3, 0.1, -0.4);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 1.0, &out, &vd), 0);
    /* just past it is not */
    c = steps_cmd(3, 0.3000001, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 1.0, &out, &vd), -ERANGE);
    ck_assert_int_eq(vd.reason, CMD_R_RANGE);
}
END_TEST

START_TEST(velocity_turned_into_steps)
{
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_t c, out;
    cmd_verdict_t vd;
    memset(&c, 0, sizeof c);
    c.seq = 1;
    c.kind = CMD_KIND_VELOCITY;
    c.n_steps = 3;
    c.vx_mps = 0.4;          /* 0.4 m/s x 0.5 s = 0.2 m per step */
    c.vy_mps = -0.1;         /* -0.05 m */
    c.yaw_rate_rad_s = 0.6;  /* 0.3 rad */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
    ck_assert_int_eq(out.n_steps, 3);
    for (int i = 0; i < 3; i++) {
        ck_assert_double_eq_tol(out.steps[i].length_m, 0.2, 1e-15);
        ck_assert_double_eq_tol(out.steps[i].lateral_m, -0.05, 1e-15);
        ck_assert_double_eq_tol(out.steps[i].turn_rad, 0.3, 1e-15);
    }
    /* 0.7 m/s x 0.5 s = 0.35 m > 0.3 m */
    c.seq = 2;
    c.vx_mps = 0.7;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    /* a finite velocity whose step overflows to infinity */
    c.vx_mps = DBL_MAX;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    c.vx_mps = 0.1;
    c.n_steps = 0;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -EINVAL);
    ck_assert_int_eq(vd.reason, CMD_R_COUNT);
    ck_assert_uint_eq(v.n_accepted, 1);
    ck_assert_uint_eq(v.n_rejected, 3);
}
END_TEST

START_TEST(sequence_rules)
{
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_t c, out;
    cmd_verdict_t vd;
    memset(&c, 0, sizeof c);
    c.kind = CMD_KIND_STOP;
    c.seq = 0; /* numbers start at 1 */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -EALREADY);
    c.seq = -3;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ESTALE);
    c.seq = 1;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
    ck_assert_int_eq(vd.seq_jump, 0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -EALREADY);
    ck_assert_int_eq(vd.reason, CMD_R_REPLAY);
    c.seq = 5; /* a gap: accepted, noted */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
    ck_assert_int_eq(vd.seq_jump, 1);
    ck_assert_uint_eq(v.n_seq_jumps, 1);
    c.seq = 4;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ESTALE);
    ck_assert_int_eq(vd.reason, CMD_R_STALE);
    c.seq = 6;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
    ck_assert_int_eq(vd.seq_jump, 0);
    ck_assert_int_eq(v.last_seq, 6);
}
END_TEST

START_TEST(token_bucket)
{
    cmd_limits_t lim = test_limits(); /* 5 tokens, 2 per second */
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 10.0);
    cmd_t out;
    cmd_verdict_t vd;
    int64_t seq = 1;
    for (int i = 0; i < 5; i++) {
        cmd_t c = steps_cmd(seq++, 0.1, 0.0, 0.0);
        ck_assert_int_eq(cmd_validate(&v, &lim, &c, 10.0, &out, &vd), 0);
    }
    cmd_t c = steps_cmd(seq, 0.1, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 10.0, &out, &vd), -EBUSY);
    ck_assert_int_eq(vd.reason, CMD_R_RATE);
    /* 0.4 s later: 0.8 tokens, still refused */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 10.4, &out, &vd), -EBUSY);
    /* 0.5 s after the last acceptance: exactly 1 token (the refusals did not move the clock) */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 10.5, &out, &vd), 0);
    ck_assert_double_eq_tol(v.tokens, 0.0, 1e-12);
    /* emergency damping is not rate limited ... */
    cmd_t d;
    memset(&d, 0, sizeof d);
    d.kind = CMD_KIND_DAMP;
    d.seq = ++seq;
    ck_assert_int_eq(cmd_validate(&v, &lim, &d, 10.5, &out, &vd), 0);
    ck_assert_int_eq(out.kind, CMD_KIND_DAMP);
    /* ... but a replayed one is refused */
    ck_assert_int_eq(cmd_validate(&v, &lim, &d, 10.5, &out, &vd), -EALREADY);
    /* time going backwards is refused */
    c = steps_cmd(++seq, 0.1, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 10.0, &out, &vd), -EINVAL);
    ck_assert_int_eq(vd.reason, CMD_R_TIME);
    /* much later the bucket is full again but holds at most 5 */
    for (int i = 0; i < 5; i++) {
        c = steps_cmd(seq++, 0.1, 0.0, 0.0);
        ck_assert_int_eq(cmd_validate(&v, &lim, &c, 100.0, &out, &vd), 0);
    }
    c = steps_cmd(seq++, 0.1, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 100.0, &out, &vd), -EBUSY);
}
END_TEST

/* A small deterministic generator for the hostile commands. */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint32_t rng(void)
{
    rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
    return (uint32_t)(rng_state >> 33);
}
static double hostile_number(void)
{
    switch (rng() % 6u) {
    case 0: return (double)NAN;
    case 1: return (double)INFINITY;
    case 2: return -(double)INFINITY;
    case 3: return -(double)NAN;
    case 4: return 1e308;
    default: return 1.0 + (double)(rng() % 1000u) * 1e3;
    }
}

typedef enum { H_NONFINITE, H_HUGE, H_KIND, H_COUNT, H_REPLAY, H_STALE, H_TIME, H_FLOOD, H_NUM } hostile_t;

START_TEST(ten_thousand_hostile_commands)
{
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_t out;
    cmd_verdict_t vd;
    /* Accept five good commands at t = 1 s (seq 1..4, then a gap to 100), which empties the
     * bucket. */
    int64_t seqs[5] = {1, 2, 3, 4, 100};
    for (int i = 0; i < 5; i++) {
        cmd_t c = steps_cmd(seqs[i], 0.1, 0.0, 0.0);
        ck_assert_int_eq(cmd_validate(&v, &lim, &c, 1.0, &out, &vd), 0);
    }
    ck_assert_uint_eq(v.n_seq_jumps, 1);
    const double t_now = 1.2; /* 0.4 tokens: below one */
    cmd_validator_t before = v;
    uint64_t expect[CMD_R_NUM];
    memset(expect, 0, sizeof expect);
    cmd_t untouched;
    memset(&untouched, 0xA5, sizeof untouched);

    for (int i = 0; i < 10000; i++) {
        hostile_t h = (hostile_t)(rng() % (uint32_t)H_NUM);
        cmd_t c;
        memset(&c, 0, sizeof c);
        c.seq = 101 + (int64_t)(rng() % 1000u); /* fresh unless the case says otherwise */
        c.kind = (int32_t)(1u + rng() % 4u);
        c.n_steps = (int32_t)(1u + rng() % CMD_MAX_STEPS);
        for (unsigned k = 0; k < CMD_MAX_STEPS; k++) {
            c.steps[k].length_m = 0.01 * (double)(rng() % 20u);
            c.steps[k].lateral_m = 0.0;
            c.steps[k].turn_rad = 0.0;
        }
        c.vx_mps = 0.1;
        double t = t_now;
        cmd_reason_t want;
        switch (h) {
        case H_NONFINITE: {
            c.kind = (rng() & 1u) ? CMD_KIND_STEPS : CMD_KIND_VELOCITY;
            double bad = (double)NAN;
            if (rng() & 1u) bad = (rng() & 1u) ? (double)INFINITY : -(double)INFINITY;
            unsigned k = rng() % (unsigned)c.n_steps;
            switch (rng() % 3u) {
            case 0: c.steps[k].length_m = bad; c.vx_mps = bad; break;
            case 1: c.steps[k].lateral_m = bad; c.vy_mps = bad; break;
            default: c.steps[k].turn_rad = bad; c.yaw_rate_rad_s = bad; break;
            }
            want = CMD_R_NONFINITE;
            break;
        }
        case H_HUGE: {
            c.kind = (rng() & 1u) ? CMD_KIND_STEPS : CMD_KIND_VELOCITY;
            double huge = (rng() & 1u ? 1.0 : -1.0) * (0.31 + (double)(rng() % 100000u));
            if (rng() % 4u == 0u) huge = 1e308;
            unsigned k = rng() % (unsigned)c.n_steps;
            switch (rng() % 3u) {
            case 0: c.steps[k].length_m = huge; c.vx_mps = huge; break;
            case 1: c.steps[k].lateral_m = huge; c.vy_mps = huge; break;
            default: c.steps[k].turn_rad = huge; c.yaw_rate_rad_s = huge; break;
            }
            want = CMD_R_RANGE;
            break;
        }
        case H_KIND: {
            int32_t kinds[6] = {0, 5, -1, 127, INT32_MIN, INT32_MAX};
            c.kind = kinds[rng() % 6u];
            c.steps[0].length_m = hostile_number();
            want = CMD_R_KIND;
            break;
        }
        case H_COUNT: {
            int32_t counts[5] = {0, -1, 9, 1000, INT32_MIN};
            c.kind = (rng() & 1u) ? CMD_KIND_STEPS : CMD_KIND_VELOCITY;
            c.n_steps = counts[rng() % 5u];
            want = CMD_R_COUNT;
            break;
        }
        case H_REPLAY:
            c.seq = 100;
            want = CMD_R_REPLAY;
            break;
        case H_STALE: {
            int64_t stale[5] = {99, 1, 0, -1, INT64_MIN};
            c.seq = stale[rng() % 5u];
            want = CMD_R_STALE;
            break;
        }
        case H_TIME: {
            double times[4] = {0.5, 0.999, (double)NAN, -(double)INFINITY};
            t = times[rng() % 4u];
            want = CMD_R_TIME;
            break;
        }
        case H_FLOOD:
        case H_NUM:
        default:
            /* well-formed, fresh, inside the envelope: only the rate limit stops it */
            c.kind = (int32_t)(1u + rng() % 3u);
            want = CMD_R_RATE;
            break;
        }
        out = untouched;
        int err = cmd_validate(&v, &lim, &c, t, &out, &vd);
        ck_assert_msg(err < 0, "hostile command %d (case %d) was accepted", i, (int)h);
        ck_assert_int_eq(err, vd.err);
        ck_assert_msg(vd.reason == want, "command %d case %d: reason %d, want %d", i, (int)h,
                      (int)vd.reason, (int)want);
        ck_assert_int_eq(memcmp(&out, &untouched, sizeof out), 0);
        expect[want]++;
    }
    /* accepted state unchanged, every refusal counted by reason */
    ck_assert_int_eq(v.last_seq, before.last_seq);
    ck_assert_int_eq(memcmp(&v.tokens, &before.tokens, sizeof v.tokens), 0);
    ck_assert_int_eq(memcmp(&v.t_last_s, &before.t_last_s, sizeof v.t_last_s), 0);
    ck_assert_uint_eq(v.n_accepted, 5);
    ck_assert_uint_eq(v.n_rejected, 10000);
    ck_assert_uint_eq(v.n_seen, 10005);
    uint64_t total = 0;
    for (unsigned r = 0; r < CMD_R_NUM; r++) {
        ck_assert_uint_eq(v.n_by_reason[r], expect[r]);
        total += v.n_by_reason[r];
    }
    ck_assert_uint_eq(total, 10000);
    for (unsigned r = CMD_R_NONFINITE; r <= CMD_R_RATE; r++)
        ck_assert_msg(expect[r] > 500, "reason %u exercised %u times only", r, (unsigned)expect[r]);
    /* and it still works: half a second later there is a token for the next fresh command */
    cmd_t c = steps_cmd(101, 0.1, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 1.5, &out, &vd), 0);
    ck_assert_int_eq(v.last_seq, 101);
}
END_TEST

START_TEST(reason_strings)
{
    for (int r = 0; r < (int)CMD_R_NUM; r++) {
        const char *s = cmd_reason_str((cmd_reason_t)r);
        ck_assert_ptr_nonnull(s);
        ck_assert_uint_gt(strlen(s), 1);
        ck_assert_uint_lt(strlen(s), 64);
    }
    ck_assert_str_eq(cmd_reason_str((cmd_reason_t)77), "unknown");
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_count_malformed(&v);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_MALFORMED], 1);
    ck_assert_uint_eq(v.n_rejected, 1);
}
END_TEST

/* The receiver's refusals (the MAC check, tlm_auth.h): each its own counter, the accepted
 * state untouched; OK and values outside the enum are not counted. */
START_TEST(receiver_refusals_counted_by_reason)
{
    cmd_limits_t lim = test_limits();
    cmd_validator_t v;
    cmd_validator_init(&v, &lim, 0.0);
    cmd_t c = steps_cmd(3, 0.1, 0.0, 0.0), out;
    cmd_verdict_t vd;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.5, &out, &vd), 0);
    const cmd_validator_t before = v;
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_UNSIGNED), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_KEY), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_KEY), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_MAC), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_MAC), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_MAC), 0);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_OK), -EINVAL);
    ck_assert_int_eq(cmd_count_refused(&v, CMD_R_NUM), -EINVAL);
    ck_assert_int_eq(cmd_count_refused(&v, (cmd_reason_t)-1), -EINVAL);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_UNSIGNED], 1);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_KEY], 2);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_MAC], 3);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_OK], 0);
    ck_assert_uint_eq(v.n_rejected, 6);
    ck_assert_uint_eq(v.n_seen, 7);
    ck_assert_uint_eq(v.n_accepted, 1);
    ck_assert_int_eq(v.last_seq, 3);
    ck_assert_int_eq(memcmp(&v.tokens, &before.tokens, sizeof v.tokens), 0);
    ck_assert_int_eq(memcmp(&v.t_last_s, &before.t_last_s, sizeof v.t_last_s), 0);
    ck_assert_str_eq(cmd_reason_str(CMD_R_UNSIGNED), "unsigned: no MAC");
    ck_assert_str_eq(cmd_reason_str(CMD_R_KEY), "signed with another key");
    ck_assert_str_eq(cmd_reason_str(CMD_R_MAC), "MAC mismatch: forged or modified");
}
END_TEST

/* Terrain fields: the gait's step-up / step-down / slope limits and the legs' reach, each
 * refused with its own reason; flat steps as before; a refusal changes only the counters. */
START_TEST(terrain_refused_with_reason)
{
    gait_params_t p;
    cmd_limits_t lim;
    cmd_validator_t v;
    cmd_t c, out;
    cmd_verdict_t vd;
    gait_default_params(&p);
    ck_assert_int_eq(cmd_limits_from_gait(&p, 20.0, 5.0, &lim), 0);
    cmd_validator_init(&v, &lim, 0.0);
    c = steps_cmd(1, 0.25, 0.0, 0.0);
    c.steps[1].dz_m = 0.1; /* at the table's COM height the rear leg cannot follow */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    ck_assert_int_eq(vd.reason, CMD_R_REACH);
    c.steps[1].dz_m = 0.2; /* beyond max_step_up_m */
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    ck_assert_int_eq(vd.reason, CMD_R_TERRAIN);
    c.steps[1].dz_m = 0.0;
    c.steps[1].roll_rad = 0.4;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    ck_assert_int_eq(vd.reason, CMD_R_TERRAIN);
    c.steps[1].roll_rad = NAN;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -EINVAL);
    ck_assert_int_eq(vd.reason, CMD_R_NONFINITE);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_REACH], 1u);
    ck_assert_uint_eq(v.n_by_reason[CMD_R_TERRAIN], 2u);
    ck_assert_uint_eq(v.n_accepted, 0u);
    /* crouched, the stair is walkable, and carried to the output */
    p.z_c_m = 0.46;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 20.0, 5.0, &lim), 0);
    c.steps[1].roll_rad = 0.0;
    c.steps[1].dz_m = 0.1;
    c.steps[1].pitch_rad = -0.1;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
    ck_assert_double_eq_tol(out.steps[1].dz_m, 0.1, 1e-15);
    ck_assert_double_eq_tol(out.steps[1].pitch_rad, -0.1, 1e-15);
    ck_assert_str_eq(cmd_reason_str(CMD_R_REACH), "step beyond the legs' reach");
    /* limits from an incomplete gait (only the envelope set): terrain refused, flat accepted */
    memset(&p, 0, sizeof p);
    p.t_single_s = 0.4;
    p.t_double_s = 0.1;
    p.max_length_m = 0.3;
    p.max_lateral_m = 0.1;
    p.max_turn_rad = 0.4;
    ck_assert_int_eq(cmd_limits_from_gait(&p, 20.0, 5.0, &lim), 0);
    c.seq = 2;
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), -ERANGE);
    ck_assert_int_eq(vd.reason, CMD_R_TERRAIN);
    c = steps_cmd(2, 0.25, 0.0, 0.0);
    ck_assert_int_eq(cmd_validate(&v, &lim, &c, 0.0, &out, &vd), 0);
}
END_TEST

static Suite *cmd_suite(void)
{
    Suite *s = suite_create("cmd");
    TCase *tc = tcase_create("validate");
    tcase_add_test(tc, limits_from_gait_checks);
    tcase_add_test(tc, steps_accepted_and_copied);
    tcase_add_test(tc, velocity_turned_into_steps);
    tcase_add_test(tc, sequence_rules);
    tcase_add_test(tc, token_bucket);
    tcase_add_test(tc, ten_thousand_hostile_commands);
    tcase_add_test(tc, reason_strings);
    tcase_add_test(tc, receiver_refusals_counted_by_reason);
    tcase_add_test(tc, terrain_refused_with_reason);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(cmd_suite)
