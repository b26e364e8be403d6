/* The simulator's pushes and sensor imperfections (sim_push.h, sim_sensor.h), against numbers
 * found another way:
 *   - a push changes the robot's linear momentum by its impulse plus what the ground and
 *     gravity gave over the same substeps (ODE's contact feedback is the constraint force it
 *     applied, so the balance is exact to rounding);
 *   - a phase-timed push starts at the instant the pattern's footholds say (touchdown times from
 *     gait_footholds, not the support labels the simulator bisects);
 *   - frame=body turns the push with the pelvis heading, frame=world does not;
 *   - an encoder offset reads as that offset in the decoded reply (within half a quantum);
 *   - noise: the same seed gives the same frames, another seed other frames, at the sd asked;
 *   - the IMU's latency and period: frames every period ticks carrying the state of latency
 *     ticks before, and a rate bias of the size asked on every axis.
 * World files are filled in directly (the documented defaults, then the lines under test). */
#define _POSIX_C_SOURCE 200809L /* fmemopen */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "../unit/check_main.h"
#include "ctrl.h"
#include "imu.h"
#include "scenario.h"
#include "servo.h"
#include "sim.h"
#include "sim_io.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

static sim_t S;
static ctrl_t C;
static sim_inproc_t IP;
static sim_worldfile_t WF;

/* sim_worldfile_default's documented perfect robot, filled in here. */
static void wf_defaults(sim_worldfile_t *w)
{
    memset(w, 0, sizeof *w);
    w->seed = 1u;
    for (unsigned i = 0; i < SIM_WF_NUM_LINKS; ++i)
        w->link[i].mass_scale = w->link[i].inertia_scale = w->link[i].length_scale = 1.0;
    w->ground.mu = w->ground.erp = w->ground.cfm = w->ground.bounce = -1.0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) w->drive[j].silent_t_s = -1.0;
}

static sim_push_t *add_push(sim_worldfile_t *w, double force_N, double duration_s, double dir_deg)
{
    sim_push_t *p = &w->push[w->n_push++];
    memset(p, 0, sizeof *p);
    p->body = 0;
    p->when = SIM_PUSH_AT_TIME;
    p->at = 0.5;
    p->force_N = force_N;
    p->duration_s = duration_s;
    p->dir_rad = dir_deg * DEG;
    return p;
}

static void teardown(void)
{
    sim_free(&S);
}

/* ---- momentum ------------------------------------------------------------------------------ */
typedef struct {
    uint64_t k0, n;              /* the push's first substep and count (1 substep a tick) */
    double h_s;
    double p0[3], p1[3];         /* total linear momentum before / after */
    double ext_Ns[3];            /* ground contact + gravity impulse over the push's substeps */
    int have0, have1;
} momentum_t;

static void momentum_step(void *user, const sim_t *s)
{
    momentum_t *m = user;
    const sim_truth_t *t = &s->truth;
    uint64_t k = s->tick; /* the state at k h; the contact forces of substep k - 1 */
    if (k > m->k0 && k <= m->k0 + m->n) {
        for (int i = 0; i < 3; ++i)
            m->ext_Ns[i] += m->h_s * (t->foot_force_N[0][i] + t->foot_force_N[1][i] + t->body_force_N[i]);
        m->ext_Ns[2] -= m->h_s * t->mass_kg * STRIDE_GRAVITY_MPS2;
    }
    if (k == m->k0) {
        for (int i = 0; i < 3; ++i) m->p0[i] = t->mass_kg * t->com_vel_mps[i];
        m->have0 = 1;
    }
    if (k == m->k0 + m->n) {
        for (int i = 0; i < 3; ++i) m->p1[i] = t->mass_kg * t->com_vel_mps[i];
        m->have1 = 1;
    }
}

START_TEST(test_push_momentum)
{
    /* standing (the controller holds the posture), 100 N forward-left and a little up for 0.1 s:
     * 10 N s; one physics substep per tick so each substep's contact forces are seen */
    scenario_t scn;
    ctrl_config_t cc;
    sim_config_t sc;
    ck_assert_int_eq(scenario_by_name("stand", &scn), 0);
    wf_defaults(&WF);
    sim_push_t *p = add_push(&WF, 100.0, 0.1, 30.0);
    p->t_s = 5.0;
    p->up_rad = 10.0 * DEG;
    p->world_frame = 1;
    ctrl_default_config(&cc);
    ck_assert_int_eq(ctrl_init(&C, &cc, robot_table(), &scn), 0);
    sim_default_config(&sc);
    sc.substeps = 1;
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
    ck_assert_uint_eq(S.push.p[0].k0, 5000u);
    ck_assert_uint_eq(S.push.p[0].n_sub, 100u);
    momentum_t m;
    memset(&m, 0, sizeof m);
    m.k0 = S.push.p[0].k0;
    m.n = S.push.p[0].n_sub;
    m.h_s = sc.period_s;
    ck_assert_int_eq(sim_inproc_run(&IP, &S, &C, 30.0, momentum_step, &m), 0);
    ck_assert(m.have0 && m.have1);
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    ck_assert_double_ge(S.m.release_t_s, 0.0);
    ck_assert_double_lt(S.m.release_t_s, 5.0);
    double J[3] = {100.0 * 0.1 * cos(10.0 * DEG) * cos(30.0 * DEG), 100.0 * 0.1 * cos(10.0 * DEG) * sin(30.0 * DEG),
                   100.0 * 0.1 * sin(10.0 * DEG)};
    printf("push momentum: dp %.6f %.6f %.6f N s = push %.6f %.6f %.6f + ground and gravity %.6f %.6f %.6f\n",
           m.p1[0] - m.p0[0], m.p1[1] - m.p0[1], m.p1[2] - m.p0[2], J[0], J[1], J[2], m.ext_Ns[0], m.ext_Ns[1],
           m.ext_Ns[2]);
    for (int i = 0; i < 3; ++i) {
        ck_assert_double_eq_tol(S.push.p[0].force_N[i] * S.push.p[0].duration_s, J[i], 1e-9);
        ck_assert_double_eq_tol(m.p1[i] - m.p0[i], J[i] + m.ext_Ns[i], 1e-6);
    }
    /* the feet held: the ground's friction took about a fifth of the horizontal push back in the
     * same 0.1 s, so the balance checks the push and the contact together, not the push alone */
    ck_assert_double_gt(hypot(m.ext_Ns[0], m.ext_Ns[1]), 1.0);
    ck_assert_int_eq(S.push.p[0].state, SIM_PUSH_DONE);
    ck_assert_int_eq(S.push.p[0].where, SIM_PUSH_IN_STAND);
}
END_TEST

/* ---- phase timing -------------------------------------------------------------------------- */
/* Step n's touchdown from the pattern's footholds: [0], [1] the standing feet, [1 + n] step n. */
static double touchdown_s(const sim_t *s, unsigned n)
{
    static gait_t g;
    gait_sample_t smp;
    gait_foothold_t h[STRIDE_MAX_FOOTHOLDS];
    g = s->gait;
    for (double t = s->scn.t_walk_s; t < s->scn.t_walk_s + 20.0; t += 0.01)
        ck_assert_int_eq(gait_sample(&g, t, &smp), 0);
    uint32_t nh = gait_footholds(&g, h, STRIDE_MAX_FOOTHOLDS);
    ck_assert_uint_gt(nh, 1u + n);
    return h[1 + n].t_touchdown_s;
}

typedef struct {
    double first_force_t_s; /* controller time of the first tick with a push force */
    double start_heading_rad;
} first_force_t;

static void first_force_step(void *user, const sim_t *s)
{
    first_force_t *f = user;
    if (f->first_force_t_s < 0.0 && (fabs(s->push.tick_force_N[0]) > 0.0 || fabs(s->push.tick_force_N[1]) > 0.0)) {
        f->first_force_t_s = sim_time_s(s) - s->cfg.period_s; /* the tick began one period before */
        f->start_heading_rad = s->push.p[0].heading_rad;
    }
}

START_TEST(test_push_phase)
{
    scenario_t scn;
    sim_config_t sc;
    const double Ts = 0.4, Td = 0.1; /* the scenario's single and double support */
    ck_assert_int_eq(scenario_by_name("straight", &scn), 0);
    ck_assert_double_eq_tol(scn.gait.t_single_s, Ts, 1e-12);
    ck_assert_double_eq_tol(scn.gait.t_double_s, Td, 1e-12);
    wf_defaults(&WF);
    sim_push_t *a = add_push(&WF, 10.0, 0.1, 0.0); /* mid single support of step 4 */
    a->when = SIM_PUSH_AT_PHASE;
    a->step = 4;
    a->phase = SIM_PHASE_SS;
    a->at = 0.5;
    sim_push_t *b = add_push(&WF, 10.0, 0.02, 0.0); /* a quarter into the double support after step 4 */
    b->when = SIM_PUSH_AT_PHASE;
    b->step = 4;
    b->phase = SIM_PHASE_DS;
    b->at = 0.25;
    sim_push_t *c = add_push(&WF, 10.0, 0.02, 0.0); /* the lift-off of step 2 */
    c->when = SIM_PUSH_AT_PHASE;
    c->step = 2;
    c->phase = SIM_PHASE_SS;
    c->at = 0.0;
    sim_default_config(&sc);
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
    double td4 = touchdown_s(&S, 4), td1 = touchdown_s(&S, 1);
    printf("push phase: step 4 lands at %.6f s: mid ss at %.9f s (want %.9f), ds + 1/4 at %.9f s (want %.9f); "
           "step 2 lifts at %.9f s (want %.9f)\n", td4, S.push.p[0].t_want_s, td4 - 0.5 * Ts, S.push.p[1].t_want_s,
           td4 + 0.25 * Td, S.push.p[2].t_want_s, td1 + Td);
    ck_assert_double_eq_tol(S.push.p[0].t_want_s, td4 - 0.5 * Ts, 1e-8);
    ck_assert_double_eq_tol(S.push.p[1].t_want_s, td4 + 0.25 * Td, 1e-8);
    ck_assert_double_eq_tol(S.push.p[2].t_want_s, td1 + Td, 1e-8);
    /* the applied start: the first substep at or after it; the phase recorded there */
    double h = sc.period_s / (double)sc.substeps;
    for (unsigned i = 0; i < 3; ++i) {
        double st = S.push.p[i].start_t_s;
        ck_assert_double_ge(st, S.push.p[i].t_want_s - 1e-9);
        ck_assert_double_lt(st, S.push.p[i].t_want_s + h);
    }
    ck_assert_int_eq(S.push.p[0].where, SIM_PUSH_IN_SS);
    ck_assert_uint_eq(S.push.p[0].step, 4u);
    ck_assert_double_eq_tol(S.push.p[0].at, 0.5, h / Ts);
    ck_assert_int_eq(S.push.p[1].where, SIM_PUSH_IN_DS);
    ck_assert_uint_eq(S.push.p[1].step, 4u);
    ck_assert_double_eq_tol(S.push.p[1].at, 0.25, h / Td + 1e-9);
    ck_assert_int_eq(S.push.p[2].where, SIM_PUSH_IN_SS);
    ck_assert_uint_eq(S.push.p[2].step, 2u);
    /* walked: the force first acts in the tick of that substep */
    ctrl_config_t cc;
    ctrl_default_config(&cc);
    ck_assert_int_eq(ctrl_init(&C, &cc, robot_table(), &scn), 0);
    first_force_t ff = {-1.0, 0.0};
    ck_assert_int_eq(sim_inproc_run(&IP, &S, &C, 30.0, first_force_step, &ff), 0);
    double tick_of_start = floor(S.push.p[2].start_t_s / sc.period_s + 1e-9) * sc.period_s;
    ck_assert_double_eq_tol(ff.first_force_t_s, tick_of_start, 1e-9);
    ck_assert_int_eq(C.fault, CTRL_FAULT_NONE);
    /* and the results say so */
    char buf[8192];
    FILE *f = fmemopen(buf, sizeof buf, "w");
    ck_assert_ptr_nonnull(f);
    ck_assert_int_eq(sim_write_results(&S, f, "inproc", 1.0), 0);
    fclose(f);
    buf[sizeof buf - 1] = 0;
    ck_assert_ptr_nonnull(strstr(buf, "\"when\": \"step 4 ss at 0.500\", \"frame\": \"body\", \"started\": 1"));
    ck_assert_ptr_nonnull(strstr(buf, "\"impulse_Ns\": 1.000000, \"phase\": \"ss\", \"step\": 4, \"phase_at\": 0.50"));
}
END_TEST

START_TEST(test_push_phase_missing)
{
    /* straight: 10 steps and the closing one (11); step 12 never swings: an error, nothing kept */
    scenario_t scn;
    sim_config_t sc;
    ck_assert_int_eq(scenario_by_name("straight", &scn), 0);
    wf_defaults(&WF);
    sim_push_t *a = add_push(&WF, 10.0, 0.1, 0.0);
    a->when = SIM_PUSH_AT_PHASE;
    a->step = 12;
    a->phase = SIM_PHASE_SS;
    sim_default_config(&sc);
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), -ERANGE);
    memset(&S, 0, sizeof S); /* nothing to free */
    a->step = 11;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
    sim_free(&S);
    memset(&S, 0, sizeof S);
    a->step = 0; /* outside the contract */
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), -EINVAL);
    memset(&S, 0, sizeof S);
    a->step = 4;
    a->duration_s = NAN;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), -EINVAL);
    memset(&S, 0, sizeof S);
}
END_TEST

/* ---- frame --------------------------------------------------------------------------------- */
/* Step the simulator without a controller (the harness holds the pelvis at its start pose). */
static void idle_ticks(unsigned n)
{
    sim_frame_t out[SIM_MAX_OUT];
    unsigned no;
    for (unsigned i = 0; i < n; ++i) ck_assert_int_eq(sim_step(&S, out, &no), 0);
}

START_TEST(test_push_frame)
{
    const double yaws[2] = {0.7, -2.3};
    for (unsigned y = 0; y < 2; ++y) {
        scenario_t scn;
        sim_config_t sc;
        ck_assert_int_eq(scenario_by_name("stand", &scn), 0);
        scn.start_yaw_rad = yaws[y];
        wf_defaults(&WF);
        sim_push_t *a = add_push(&WF, 50.0, 0.01, 90.0); /* to the left of the heading */
        a->t_s = 0.01;
        sim_push_t *b = add_push(&WF, 50.0, 0.01, 90.0); /* world +y */
        b->t_s = 0.02;
        b->world_frame = 1;
        sim_push_t *c = add_push(&WF, 50.0, 0.01, 0.0); /* forward and 30 deg up */
        c->t_s = 0.03;
        c->up_rad = 30.0 * DEG;
        sim_default_config(&sc);
        sc.wf = &WF;
        ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
        idle_ticks(50);
        for (unsigned i = 0; i < 3; ++i) ck_assert_int_eq(S.push.p[i].state, SIM_PUSH_DONE);
        double h = yaws[y];
        ck_assert_double_eq_tol(S.push.p[0].heading_rad, h, 1e-9);
        ck_assert_double_eq_tol(S.push.p[0].force_N[0], -50.0 * sin(h), 1e-9);
        ck_assert_double_eq_tol(S.push.p[0].force_N[1], 50.0 * cos(h), 1e-9);
        ck_assert_double_eq_tol(S.push.p[0].force_N[2], 0.0, 1e-12);
        ck_assert_double_eq_tol(S.push.p[1].force_N[0], 0.0, 1e-9);
        ck_assert_double_eq_tol(S.push.p[1].force_N[1], 50.0, 1e-9);
        ck_assert_double_eq_tol(S.push.p[2].force_N[0], 50.0 * cos(30.0 * DEG) * cos(h), 1e-9);
        ck_assert_double_eq_tol(S.push.p[2].force_N[1], 50.0 * cos(30.0 * DEG) * sin(h), 1e-9);
        ck_assert_double_eq_tol(S.push.p[2].force_N[2], 25.0, 1e-9);
        sim_free(&S);
        memset(&S, 0, sizeof S);
    }
}
END_TEST

/* ---- encoders ------------------------------------------------------------------------------ */
/* One tick with a (not applied: motor mode off) command to every drive; the decoded replies'
 * positions minus the true angles after the step into err[]. Returns the tick's frames. */
static unsigned reply_tick(double err[STRIDE_NUM_JOINTS], sim_frame_t out[SIM_MAX_OUT])
{
    const robot_t *r = robot_table();
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        servo_cmd_t c = {0.0, 0.0, 0.0, 0.0, 0.0};
        hal_can_frame_t f;
        ck_assert_int_eq(servo_encode_cmd(&r->joint[j].drive, &c, &f, NULL), 0);
        ck_assert_int_eq(sim_rx(&S, r->joint[j].drive.bus, &f), 0);
    }
    unsigned n = 0, seen = 0;
    ck_assert_int_eq(sim_step(&S, out, &n), 0);
    for (unsigned i = 0; i < n; ++i) {
        servo_reply_t rep;
        int j = servo_decode_reply(r, out[i].bus, &out[i].f, &rep, NULL);
        if (j < 0) continue;
        err[j] = rep.p_rad - S.q_rad[j];
        seen |= 1u << j;
    }
    ck_assert_uint_eq(seen, (1u << STRIDE_NUM_JOINTS) - 1u);
    return n;
}

static void sensor_sim(const char *scenario)
{
    scenario_t scn;
    sim_config_t sc;
    ck_assert_int_eq(scenario_by_name(scenario, &scn), 0);
    sim_default_config(&sc);
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), 0);
}

START_TEST(test_encoder_offset)
{
    const robot_t *r = robot_table();
    wf_defaults(&WF);
    WF.encoder[3].offset_rad = 0.01;
    WF.encoder[8].offset_rad = -0.037;
    sensor_sim("stand");
    sim_world_release(&S.world); /* the robot falls: the angles move */
    sim_frame_t out[SIM_MAX_OUT];
    double worst[STRIDE_NUM_JOINTS] = {0};
    for (unsigned k = 0; k < 300; ++k) {
        double e[STRIDE_NUM_JOINTS];
        reply_tick(e, out);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            double d = fabs(e[j] - WF.encoder[j].offset_rad);
            if (d > worst[j]) worst[j] = d;
        }
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        double half_q = 0.5 * servo_step(&r->joint[j].drive, SERVO_FIELD_P);
        ck_assert_double_le(worst[j], half_q + 1e-12);
    }
}
END_TEST

/* Encoder and IMU errors over n ticks of a falling robot: encoder error sd (all joints), the
 * IMU frames' bytes appended to bytes[] (up to cap), the orientation error's per-axis RMS and
 * the rate error's mean per axis. */
typedef struct {
    double enc_sd_rad;
    double att_rms_rad;
    double rate_mean_rad_s[3];
    unsigned n_imu;
    uint8_t bytes[60000];
    size_t n_bytes;
} noise_run_t;

static void noise_run(noise_run_t *o, unsigned n_ticks)
{
    const robot_t *r = robot_table();
    memset(o, 0, sizeof *o);
    sensor_sim("stand");
    sim_world_release(&S.world);
    double se = 0.0, sa = 0.0, sr[3] = {0, 0, 0};
    unsigned ne = 0, na = 0;
    for (unsigned k = 0; k < n_ticks; ++k) {
        double e[STRIDE_NUM_JOINTS];
        sim_frame_t out[SIM_MAX_OUT];
        unsigned n = reply_tick(e, out);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            se += e[j] * e[j];
            ne++;
        }
        sim_imu_sample_t tru;
        sim_imu_truth(&S.truth, &tru);
        for (unsigned i = 0; i < n; ++i) {
            const hal_can_frame_t *f = &out[i].f;
            if (f->id != r->imu.quat_id && f->id != r->imu.rate_id) continue;
            if (o->n_bytes + f->len <= sizeof o->bytes) {
                memcpy(&o->bytes[o->n_bytes], f->data, f->len);
                o->n_bytes += f->len;
            }
            if (f->id == r->imu.quat_id) {
                imu_quat_t q;
                ck_assert_int_eq(imu_decode_quat(r->imu.quat_id, f, &q), 0);
                /* the error rotation q_true^-1 q_meas, its vector part x 2 */
                double w0 = tru.quat[0], x0 = -tru.quat[1], y0 = -tru.quat[2], z0 = -tru.quat[3];
                double ex = w0 * q.x + x0 * q.w + y0 * q.z - z0 * q.y;
                double ey = w0 * q.y - x0 * q.z + y0 * q.w + z0 * q.x;
                double ez = w0 * q.z + x0 * q.y - y0 * q.x + z0 * q.w;
                double ew = w0 * q.w - x0 * q.x - y0 * q.y - z0 * q.z;
                double sg = ew < 0.0 ? -2.0 : 2.0;
                sa += sg * sg * (ex * ex + ey * ey + ez * ez);
                na++;
                o->n_imu++;
            } else {
                double w[3];
                ck_assert_int_eq(imu_decode_rate(r->imu.rate_id, f, w), 0);
                for (int a = 0; a < 3; ++a) sr[a] += w[a] - tru.rate_rad_s[a];
            }
        }
    }
    o->enc_sd_rad = sqrt(se / (double)ne);
    o->att_rms_rad = na ? sqrt(sa / (3.0 * (double)na)) : 0.0;
    for (int a = 0; a < 3; ++a) o->rate_mean_rad_s[a] = o->n_imu ? sr[a] / (double)o->n_imu : 0.0;
    sim_free(&S);
    memset(&S, 0, sizeof S);
}

static noise_run_t NA, NB, NC;

START_TEST(test_noise_seeded)
{
    wf_defaults(&WF);
    WF.seed = 7u;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) WF.encoder[j].noise_rad = 0.001;
    WF.imu.noise_rad = 0.01;
    WF.imu.rate_noise_rad_s = 0.01;
    WF.imu.bias_rad_s = 0.02;
    noise_run(&NA, 2000);
    noise_run(&NB, 2000);
    WF.seed = 8u;
    noise_run(&NC, 2000);
    printf("noise: encoder sd %.6f rad (0.001 asked, + quantisation), orientation %.5f rad per axis (0.01), "
           "rate mean %+.4f %+.4f %+.4f rad/s (bias +-0.02); %u IMU frames\n", NA.enc_sd_rad, NA.att_rms_rad,
           NA.rate_mean_rad_s[0], NA.rate_mean_rad_s[1], NA.rate_mean_rad_s[2], NA.n_imu);
    /* same seed: the same frames; another: others */
    ck_assert_uint_eq(NA.n_bytes, NB.n_bytes);
    ck_assert_int_eq(memcmp(NA.bytes, NB.bytes, NA.n_bytes), 0);
    ck_assert_double_eq(NA.enc_sd_rad, NB.enc_sd_rad);
    ck_assert_uint_eq(NA.n_bytes, NC.n_bytes);
    ck_assert_int_ne(memcmp(NA.bytes, NC.bytes, NA.n_bytes), 0);
    ck_assert(NA.enc_sd_rad < NC.enc_sd_rad || NA.enc_sd_rad > NC.enc_sd_rad);
    /* at the sd asked: 24000 encoder readings (sd of the estimate 0.5%), quantisation
     * (step / sqrt 12 ~ 1e-4) adds 0.5% in quadrature; 500 orientation frames x 3 axes */
    ck_assert_double_eq_tol(NA.enc_sd_rad, 0.001, 0.00005);
    ck_assert_double_eq_tol(NA.att_rms_rad, 0.01, 0.0008);
    /* the bias: 0.02 rad/s on every axis, either sign; the noise's mean over 500 frames is
     * 0.01 / sqrt(500) = 0.0004 (and the 0.001 rad/s quantum rounds) */
    for (int a = 0; a < 3; ++a) ck_assert_double_eq_tol(fabs(NA.rate_mean_rad_s[a]), 0.02, 0.0015);
}
END_TEST

START_TEST(test_imu_latency_period)
{
    const robot_t *r = robot_table();
    enum { L = 3, P = 7, N = 400 };
    wf_defaults(&WF);
    WF.imu.latency_ticks = L;
    WF.imu.period_ticks = P;
    sensor_sim("stand");
    sim_world_release(&S.world);
    static sim_imu_sample_t hist[N + 1];
    sim_imu_truth(&S.truth, &hist[0]);
    unsigned frames = 0;
    double worst = 0.0, moved = 0.0;
    for (unsigned k = 1; k <= N; ++k) {
        double e[STRIDE_NUM_JOINTS];
        sim_frame_t out[SIM_MAX_OUT];
        unsigned n = reply_tick(e, out);
        sim_imu_truth(&S.truth, &hist[k]);
        int quat_seen = 0;
        for (unsigned i = 0; i < n; ++i) {
            if (out[i].f.id != r->imu.quat_id) continue;
            imu_quat_t q;
            ck_assert_int_eq(imu_decode_quat(r->imu.quat_id, &out[i].f, &q), 0);
            const sim_imu_sample_t *want = &hist[k >= L ? k - L : 0];
            double d = fabs(q.w - want->quat[0]) + fabs(q.x - want->quat[1]) + fabs(q.y - want->quat[2]) +
                       fabs(q.z - want->quat[3]);
            if (d > worst) worst = d;
            const sim_imu_sample_t *now = &hist[k];
            double dn = fabs(q.w - now->quat[0]) + fabs(q.x - now->quat[1]) + fabs(q.y - now->quat[2]) +
                        fabs(q.z - now->quat[3]);
            if (dn > moved) moved = dn;
            quat_seen = 1;
        }
        ck_assert_int_eq(quat_seen, (k - 1u) % P == 0u);
        frames += (unsigned)quat_seen;
    }
    printf("imu: %u frames in %u ticks (period %u), worst |q - q(k - %u)|_1 %.2e, against q(k) %.2e\n", frames,
           (unsigned)N, (unsigned)P, (unsigned)L, worst, moved);
    ck_assert_uint_eq(frames, (N - 1u) / P + 1u);
    ck_assert_double_le(worst, 4.0 * 0.5 / IMU_QUAT_SCALE + 1e-9); /* the int16 rounding */
    ck_assert_double_gt(moved, 1e-3);                               /* the robot was moving */
}
END_TEST

START_TEST(test_sensor_bad_values)
{
    wf_defaults(&WF);
    WF.imu.period_ticks = 51;
    scenario_t scn;
    sim_config_t sc;
    ck_assert_int_eq(scenario_by_name("stand", &scn), 0);
    sim_default_config(&sc);
    sc.wf = &WF;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), -EINVAL);
    memset(&S, 0, sizeof S);
    wf_defaults(&WF);
    WF.encoder[5].noise_rad = NAN;
    ck_assert_int_eq(sim_init(&S, &sc, robot_table(), &scn), -EINVAL);
    memset(&S, 0, sizeof S);
}
END_TEST

static Suite *sim_push_suite(void)
{
    Suite *s = suite_create("sim_push");
    TCase *tc = tcase_create("pushes");
    tcase_add_checked_fixture(tc, NULL, teardown);
    tcase_set_timeout(tc, 120);
    tcase_add_test(tc, test_push_momentum);
    tcase_add_test(tc, test_push_phase);
    tcase_add_test(tc, test_push_phase_missing);
    tcase_add_test(tc, test_push_frame);
    suite_add_tcase(s, tc);
    TCase *ts = tcase_create("sensors");
    tcase_add_checked_fixture(ts, NULL, teardown);
    tcase_set_timeout(ts, 120);
    tcase_add_test(ts, test_encoder_offset);
    tcase_add_test(ts, test_noise_seeded);
    tcase_add_test(ts, test_imu_latency_period);
    tcase_add_test(ts, test_sensor_bad_values);
    suite_add_tcase(s, ts);
    return s;
}

STRIDE_CHECK_MAIN(sim_push_suite)
