/* The world file's parser: every directive into the struct, every range and malformed line
 * refused with its line number and the struct left as it was, names, counts, files. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../unit/check_main.h"
#include "sim_world.h"
#include "sim_worldfile.h"

#define RAD_90 1.5707963267948966   /* 90 deg */
#define RAD_45 0.78539816339744831  /* 45 deg */
#define RAD_30 0.52359877559829887  /* 30 deg */
#define RAD_10 0.17453292519943295  /* 10 deg */
#define RAD_M5 (-0.087266462599716478) /* -5 deg */

static sim_worldfile_t W;
static char E[512];

static int parse(const char *text)
{
    return sim_worldfile_parse(&W, robot_table(), "t.wf", text, E, sizeof E);
}

START_TEST(test_empty_is_default)
{
    sim_worldfile_t d;
    sim_worldfile_default(&d);
    ck_assert_uint_eq(d.seed, 1u);
    ck_assert_uint_eq(d.n_push, 0u);
    ck_assert_uint_eq(d.n_box, 0u);
    ck_assert_double_eq(d.link[0].mass_scale, 1.0);
    ck_assert_double_eq(d.link[SIM_WF_NUM_LINKS - 1u].length_scale, 1.0);
    ck_assert(d.ground.mu < 0.0 && d.ground.erp < 0.0 && d.ground.cfm < 0.0 && d.ground.bounce < 0.0);
    ck_assert(d.drive[5].silent_t_s < 0.0);
    ck_assert_double_eq(d.slope.angle_rad, 0.0);
    memset(&W, 0x5a, sizeof W);
    ck_assert_int_eq(parse(""), 0);
    ck_assert_str_eq(W.name, "t.wf");
    memcpy(d.name, W.name, sizeof d.name);
    ck_assert_int_eq(memcmp(&W, &d, sizeof d), 0);
    /* comments, blank lines, spaces and tabs, CRLF line ends: still nothing */
    ck_assert_int_eq(parse("# a comment\n\n   \t\n# seed 7\r\n\r\n  # indented comment\n"), 0);
    ck_assert_int_eq(memcmp(&W, &d, sizeof d), 0);
    ck_assert_str_eq(E, "");
}
END_TEST

START_TEST(test_every_directive)
{
    const char *text =
        "seed 12345678901234 # the run's draws\n"
        "push t=2.5 force=80 duration=0.2 dir=90 frame=world up=10\n"
        "push body=l_knee step=3 phase=ds at=0.25 impulse=20 duration=0.1 dir=-5\n"
        "push step=1 phase=ss impulse=10\n"
        "link torso mass=1.3 com=0.01,-0.02,0.03 inertia=0.8\n"
        "link l_hip_pitch length=1.05 mass=0.9\n"
        "link r_knee length=0.95\n"
        "ground mu=0.4 erp=0.3 cfm=1e-5 bounce=0.2\n"
        "encoder noise=0.001\n"
        "encoder joint=r_ankle_roll offset=-0.02\n"
        "imu noise=0.01 rate_noise=0.05 bias=-0.02 drift=0.001 latency=3 period=2\n"
        "drive joint=l_knee bandwidth=200 delay=2 viscous=0.5 coulomb=1.5 backlash=0.01 ripple=0.1 "
        "silent=8 late=3\n"
        "can bus=2 drop=0.01 delay=1 reorder=0.02 corrupt=0.001 error=0.005 busoff=5,0.2\n"
        "slope angle=-5 dir=45 x=1.5\n"
        "box x=1 y=-0.5 lx=0.4 ly=2 h=0.05 yaw=30\n"
        "box x=3 y=0 lx=1 ly=1 h=0.1\n";
    ck_assert_msg(parse(text) == 0, "%s", E);
    ck_assert_uint_eq(W.seed, 12345678901234ull);
    ck_assert_uint_eq(W.n_push, 3u);
    const sim_push_t *p = &W.push[0];
    ck_assert_uint_eq(p->body, 0u);
    ck_assert_int_eq(p->when, SIM_PUSH_AT_TIME);
    ck_assert_double_eq_tol(p->t_s, 2.5, 1e-12);
    ck_assert_double_eq_tol(p->force_N, 80.0, 1e-12);
    ck_assert_double_eq_tol(p->duration_s, 0.2, 1e-12);
    ck_assert_double_eq_tol(p->dir_rad, RAD_90, 1e-12);
    ck_assert_double_eq_tol(p->up_rad, RAD_10, 1e-12);
    ck_assert_int_eq(p->world_frame, 1);
    p = &W.push[1];
    ck_assert_uint_eq(p->body, 1u + 3u); /* l_knee is joint 3 */
    ck_assert_int_eq(p->when, SIM_PUSH_AT_PHASE);
    ck_assert_uint_eq(p->step, 3u);
    ck_assert_int_eq(p->phase, SIM_PHASE_DS);
    ck_assert_double_eq_tol(p->at, 0.25, 1e-12);
    ck_assert_double_eq_tol(p->force_N, 200.0, 1e-9); /* 20 N s over 0.1 s */
    ck_assert_double_eq_tol(p->dir_rad, RAD_M5, 1e-12);
    ck_assert_int_eq(p->world_frame, 0);
    p = &W.push[2]; /* the defaults: torso, mid single support, 0.1 s, forward, level */
    ck_assert_uint_eq(p->body, 0u);
    ck_assert_int_eq(p->phase, SIM_PHASE_SS);
    ck_assert_double_eq_tol(p->at, 0.5, 1e-12);
    ck_assert_double_eq_tol(p->duration_s, 0.1, 1e-12);
    ck_assert_double_eq_tol(p->force_N, 100.0, 1e-9);
    ck_assert_double_eq(p->dir_rad, 0.0);
    ck_assert_double_eq(p->up_rad, 0.0);

    ck_assert_double_eq_tol(W.link[0].mass_scale, 1.3, 1e-12);
    ck_assert_double_eq_tol(W.link[0].inertia_scale, 0.8, 1e-12);
    ck_assert_double_eq_tol(W.link[0].com_offset_m[0], 0.01, 1e-12);
    ck_assert_double_eq_tol(W.link[0].com_offset_m[1], -0.02, 1e-12);
    ck_assert_double_eq_tol(W.link[0].com_offset_m[2], 0.03, 1e-12);
    ck_assert_double_eq(W.link[0].length_scale, 1.0);
    ck_assert_double_eq_tol(W.link[1 + 2].length_scale, 1.05, 1e-12); /* l_hip_pitch: the thigh */
    ck_assert_double_eq_tol(W.link[1 + 2].mass_scale, 0.9, 1e-12);
    ck_assert_double_eq_tol(W.link[1 + 9].length_scale, 0.95, 1e-12); /* r_knee: the shank */
    ck_assert_double_eq(W.link[1 + 8].mass_scale, 1.0);                /* r_hip_pitch untouched */

    ck_assert_double_eq_tol(W.ground.mu, 0.4, 1e-12);
    ck_assert_double_eq_tol(W.ground.erp, 0.3, 1e-12);
    ck_assert_double_eq_tol(W.ground.cfm, 1e-5, 1e-18);
    ck_assert_double_eq_tol(W.ground.bounce, 0.2, 1e-12);

    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        ck_assert_double_eq_tol(W.encoder[j].noise_rad, 0.001, 1e-15);
    ck_assert_double_eq_tol(W.encoder[11].offset_rad, -0.02, 1e-15);
    ck_assert_double_eq(W.encoder[10].offset_rad, 0.0);

    ck_assert_double_eq_tol(W.imu.noise_rad, 0.01, 1e-15);
    ck_assert_double_eq_tol(W.imu.rate_noise_rad_s, 0.05, 1e-15);
    ck_assert_double_eq_tol(W.imu.bias_rad_s, -0.02, 1e-15);
    ck_assert_double_eq_tol(W.imu.drift_rad_s_sqrt_s, 0.001, 1e-15);
    ck_assert_uint_eq(W.imu.latency_ticks, 3u);
    ck_assert_uint_eq(W.imu.period_ticks, 2u);

    const sim_drive_err_t *d = &W.drive[3];
    ck_assert_double_eq_tol(d->bandwidth_hz, 200.0, 1e-12);
    ck_assert_uint_eq(d->delay_ticks, 2u);
    ck_assert_double_eq_tol(d->viscous_Nms, 0.5, 1e-12);
    ck_assert_double_eq_tol(d->coulomb_Nm, 1.5, 1e-12);
    ck_assert_double_eq_tol(d->backlash_rad, 0.01, 1e-15);
    ck_assert_double_eq_tol(d->ripple, 0.1, 1e-15);
    ck_assert_double_eq_tol(d->silent_t_s, 8.0, 1e-12);
    ck_assert_uint_eq(d->late_ticks, 3u);
    ck_assert_double_eq(W.drive[2].bandwidth_hz, 0.0); /* the others stay ideal */
    ck_assert(W.drive[9].silent_t_s < 0.0);

    const sim_can_err_t *c = &W.can[2];
    ck_assert_double_eq_tol(c->drop_p, 0.01, 1e-15);
    ck_assert_uint_eq(c->delay_ticks, 1u);
    ck_assert_double_eq_tol(c->reorder_p, 0.02, 1e-15);
    ck_assert_double_eq_tol(c->corrupt_p, 0.001, 1e-15);
    ck_assert_double_eq_tol(c->error_p, 0.005, 1e-15);
    ck_assert_double_eq_tol(c->busoff_t_s, 5.0, 1e-12);
    ck_assert_double_eq_tol(c->busoff_dur_s, 0.2, 1e-12);
    ck_assert_double_eq(W.can[1].drop_p, 0.0);

    ck_assert_double_eq_tol(W.slope.angle_rad, RAD_M5, 1e-12);
    ck_assert_double_eq_tol(W.slope.dir_rad, RAD_45, 1e-12);
    ck_assert_double_eq_tol(W.slope.x_m, 1.5, 1e-12);

    ck_assert_uint_eq(W.n_box, 2u);
    ck_assert_double_eq_tol(W.box[0].x_m, 1.0, 1e-12);
    ck_assert_double_eq_tol(W.box[0].y_m, -0.5, 1e-12);
    ck_assert_double_eq_tol(W.box[0].lx_m, 0.4, 1e-12);
    ck_assert_double_eq_tol(W.box[0].ly_m, 2.0, 1e-12);
    ck_assert_double_eq_tol(W.box[0].h_m, 0.05, 1e-12);
    ck_assert_double_eq_tol(W.box[0].yaw_rad, RAD_30, 1e-12);
    ck_assert_double_eq(W.box[1].yaw_rad, 0.0);
}
END_TEST

/* One bad line (line 3 of a file whose first two lines are good): refused, the message names
 * t.wf:3 and says `want`, the struct is what it was. */
static void refused(const char *line, const char *want)
{
    char text[2048];
    sim_worldfile_t before;
    snprintf(text, sizeof text, "ground mu=0.9\n# fine so far\n%s\nbox x=0 y=0 lx=1 ly=1 h=0.1\n", line);
    memset(&W, 0x5a, sizeof W);
    before = W;
    E[0] = 'x';
    int err = parse(text);
    ck_assert_msg(err == -EINVAL, "'%s' accepted (%d)", line, err);
    ck_assert_msg(!strncmp(E, "t.wf:3: ", 8), "'%s': message '%s' does not start t.wf:3:", line, E);
    ck_assert_msg(strstr(E, want) != NULL, "'%s': message '%s' does not say '%s'", line, E, want);
    ck_assert_msg(!strchr(E, '\n'), "'%s': message on more than one line", line);
    ck_assert_msg(memcmp(&W, &before, sizeof W) == 0, "'%s': the struct was changed", line);
}

START_TEST(test_ranges)
{
    static const char *const cases[][2] = {
        {"seed -1", "whole number"}, {"seed 18446744073709551616", "whole number"},
        {"seed 1.5", "whole number"},
        {"push t=1 force=2001", "force=2001"}, {"push t=1 force=-1", "force=-1"},
        {"push t=1 impulse=201", "impulse=201"}, {"push t=1 impulse=50 duration=0.01", "2000 N"},
        {"push t=1 force=10 duration=0", "duration=0"}, {"push t=1 force=10 duration=11", "duration=11"},
        {"push t=-0.5 force=10", "t=-0.5"}, {"push t=86401 force=10", "t=86401"},
        {"push step=0 phase=ss force=10", "step=0"}, {"push step=10001 phase=ss force=10", "step=10001"},
        {"push step=2 phase=ss at=1.5 force=10", "at=1.5"}, {"push step=2 phase=ss at=-0.1 force=10", "at=-0.1"},
        {"push t=1 force=10 dir=361", "dir=361"}, {"push t=1 force=10 up=91", "up=91"},
        {"push t=1 force=10 up=-91", "up=-91"},
        {"link torso mass=0.19", "mass=0.19"}, {"link torso mass=5.1", "mass=5.1"},
        {"link legs inertia=0.1", "inertia=0.1"}, {"link torso inertia=6", "inertia=6"},
        {"link torso com=0.11,0,0", "com=0.11,0,0"}, {"link torso com=0,0,-0.2", "com=0,0,-0.2"},
        {"link l_knee length=0.89", "length=0.89"}, {"link l_knee length=1.11", "length=1.11"},
        {"ground mu=0.04", "mu=0.04"}, {"ground mu=3.1", "mu=3.1"}, {"ground erp=0.005", "erp=0.005"},
        {"ground erp=0.95", "erp=0.95"}, {"ground cfm=1e-10", "cfm=1e-10"}, {"ground cfm=0.02", "cfm=0.02"},
        {"ground bounce=1.1", "bounce=1.1"}, {"ground bounce=-0.1", "bounce=-0.1"},
        {"encoder noise=0.051", "noise=0.051"}, {"encoder offset=0.11", "offset=0.11"},
        {"encoder offset=-0.11", "offset=-0.11"}, {"encoder noise=-0.001", "noise=-0.001"},
        {"imu noise=0.11", "noise=0.11"}, {"imu rate_noise=1.1", "rate_noise=1.1"},
        {"imu bias=0.51", "bias=0.51"}, {"imu bias=-0.51", "bias=-0.51"}, {"imu drift=0.2", "drift=0.2"},
        {"imu latency=51", "latency=51"}, {"imu period=0", "period=0"}, {"imu period=51", "period=51"},
        {"drive bandwidth=0.5", "bandwidth=0.5"}, {"drive bandwidth=5001", "bandwidth=5001"},
        {"drive delay=21", "delay=21"}, {"drive viscous=10.5", "viscous=10.5"},
        {"drive coulomb=21", "coulomb=21"}, {"drive backlash=0.06", "backlash=0.06"},
        {"drive ripple=0.6", "ripple=0.6"}, {"drive silent=-1", "silent=-1"}, {"drive late=21", "late=21"},
        {"drive joint=l_knee delay=-1", "delay=-1"},
        {"can bus=4 drop=0.1", "bus=4"}, {"can drop=1.1", "drop=1.1"}, {"can delay=21", "delay=21"},
        {"can reorder=-0.1", "reorder=-0.1"}, {"can corrupt=2", "corrupt=2"}, {"can error=1.5", "error=1.5"},
        {"can busoff=1,0", "busoff=1,0"}, {"can busoff=-1,1", "busoff=-1,1"},
        {"slope angle=31", "angle=31"}, {"slope angle=-31", "angle=-31"}, {"slope angle=5 x=101", "x=101"},
        {"slope angle=5 dir=-361", "dir=-361"},
        {"box x=0 y=0 lx=0 ly=1 h=0.1", "lx=0"}, {"box x=0 y=0 lx=1 ly=21 h=0.1", "ly=21"},
        {"box x=0 y=0 lx=1 ly=1 h=2.1", "h=2.1"}, {"box x=101 y=0 lx=1 ly=1 h=0.1", "x=101"},
        {"box x=0 y=0 lx=1 ly=1 h=0.1 yaw=400", "yaw=400"},
        {"stairs x=0 n=0 rise=0.1 tread=0.25", "n=0"}, {"stairs x=0 n=17 rise=0.1 tread=0.25", "n=17"},
        {"stairs x=0 n=3 rise=0.004 tread=0.25", "rise=0.004"}, {"stairs x=0 n=3 rise=0.6 tread=0.25", "rise=0.6"},
        {"stairs x=0 n=3 rise=0.1 tread=0.04", "tread=0.04"}, {"stairs x=0 n=3 rise=0.1 tread=0.25 down=4", "down=4"},
        {"stairs x=0 n=3 rise=0.1 tread=0.25 width=0.05", "width=0.05"},
        {"stairs x=0 n=3 rise=0.1 tread=0.25 top=21", "top=21"},
        {"stairs x=0 n=3 rise=0.1 tread=0.25 top=0.2", "at least the tread"}, {"stairs x=101 n=3 rise=0.1 tread=0.25", "x=101"},
        {"ramp x=0 angle=0.4 up=1", "angle=0.4"}, {"ramp x=0 angle=31 up=1", "angle=31"},
        {"ramp x=0 angle=10 up=0.01", "up=0.01"}, {"ramp x=0 angle=10 up=1 down=1.5", "down=1.5"},
        {"ramp x=0 angle=10 up=1 top=-1", "top=-1"}, {"ramp x=0 angle=10 up=1 width=30", "width=30"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) refused(cases[i][0], cases[i][1]);
}
END_TEST

START_TEST(test_malformed)
{
    static const char *const cases[][2] = {
        {"frobnicate x=1", "unknown directive 'frobnicate'"},
        {"Seed 3", "unknown directive 'Seed'"},
        {"box x=0 y=0 lx=1 ly=1 h=0.1 colour=red", "unknown field 'colour'"},
        {"push t=1 force=10 strength=3", "unknown field 'strength'"},
        {"ground mu=0.5 mu=0.6", "given twice"},
        {"seed", "seed N"}, {"seed 1 2", "seed N"}, {"seed=3", "unknown directive 'seed=3'"},
        {"push t=1", "impulse"}, {"push force=10", "t=S and step=N"},
        {"push t=1 step=2 phase=ss force=10", "t=S and step=N"},
        {"push step=2 force=10", "phase="}, {"push t=1 phase=ss force=10", "go with step="},
        {"push t=1 at=0.5 force=10", "go with step="},
        {"push step=2 phase=xx force=10", "phase=xx"}, {"push t=1 force=10 frame=pelvis", "frame=pelvis"},
        {"push t=1 force=10 impulse=1", "impulse=NS and force=N"},
        {"push t=1 force=abc", "force=abc"}, {"push t=1 force=1.5x", "force=1.5x"},
        {"push t=1 force=nan", "force=nan"}, {"push t=1 force=inf", "force=inf"},
        {"push t=1 force=1e400", "force=1e400"}, {"push t=1 force=", "want key=value"},
        {"push t=1 force", "want key=value"}, {"push t=1 =10", "want key=value"},
        {"push step=2.5 phase=ss force=10", "step=2.5"}, {"push step=+2 phase=ss force=10", "step=+2"},
        {"push body=legs t=1 force=10", "not a link"}, {"push body=l_elbow t=1 force=10", "not a link"},
        {"link", "link NAME"}, {"link torso", "nothing to set"}, {"link l_elbow mass=1", "not a link"},
        {"link l_hip_yaw length=1.05", "thigh and shank"}, {"link torso length=1.05", "thigh and shank"},
        {"link torso com=0.01,0", "3 numbers"}, {"link torso com=0,0,0,0", "3 numbers"},
        {"link torso com=0,,0", "3 numbers"}, {"link torso com=0,0,0,", "3 numbers"},
        {"ground", "nothing to set"}, {"imu", "nothing to set"}, {"drive joint=all", "nothing to set"},
        {"encoder joint=l_knee", "nothing to set"}, {"can bus=1", "nothing to set"},
        {"encoder joint=l_elbow noise=0.01", "not a joint"}, {"drive joint=knee delay=1", "not a joint"},
        {"can bus=one drop=0.1", "bus=one"}, {"can busoff=1", "2 numbers"},
        {"imu latency=2.5", "latency=2.5"},
        {"slope dir=10", "angle= is needed"}, {"stairs x=0 n=3 tread=0.25", "rise= is needed"},
        {"stairs x=0 n=3 rise=0.1 tread=0.25 colour=red", "unknown field 'colour'"},
        {"ramp x=0 up=1", "angle= is needed"}, {"ramp x=0 angle=5 up=1 n=3", "unknown field 'n'"}, {"box x=0 lx=1 ly=1 h=0.1", "y= is needed"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; ++i) refused(cases[i][0], cases[i][1]);
    /* a line too long: 600 characters of a comment */
    char lng[700];
    memset(lng, ' ', sizeof lng);
    lng[0] = '#';
    lng[600] = '\0';
    refused(lng, "longer than 512");
    /* the second seed and the second slope are refused on their own line */
    memset(&W, 0, sizeof W);
    ck_assert_int_eq(parse("seed 1\nseed 2\n"), -EINVAL);
    ck_assert_msg(!strncmp(E, "t.wf:2: ", 8) && strstr(E, "twice"), "%s", E);
    ck_assert_int_eq(parse("slope angle=1\n\nslope angle=2\n"), -EINVAL);
    ck_assert_msg(!strncmp(E, "t.wf:3: ", 8) && strstr(E, "twice"), "%s", E);
    /* a message cut short to a small buffer stays terminated */
    char small[12];
    memset(small, 'x', sizeof small);
    ck_assert_int_eq(sim_worldfile_parse(&W, robot_table(), "t.wf", "bogus\n", small, sizeof small), -EINVAL);
    ck_assert_uint_eq(strlen(small), sizeof small - 1u);
    ck_assert_int_eq(sim_worldfile_parse(&W, robot_table(), "t.wf", "bogus\n", NULL, 0), -EINVAL);
    ck_assert_int_eq(sim_worldfile_parse(NULL, robot_table(), "t.wf", "", E, sizeof E), -EINVAL);
    ck_assert_int_eq(sim_worldfile_parse(&W, NULL, "t.wf", "", E, sizeof E), -EINVAL);
    ck_assert_int_eq(sim_worldfile_parse(&W, robot_table(), "t.wf", NULL, E, sizeof E), -EINVAL);
}
END_TEST

START_TEST(test_counts)
{
    static char text[SIM_WF_MAX_PUSHES * 40u + 200u];
    size_t at = 0;
    for (unsigned i = 0; i < SIM_WF_MAX_PUSHES; ++i)
        at += (size_t)snprintf(text + at, sizeof text - at, "push t=%u force=10\n", i);
    ck_assert_msg(parse(text) == 0, "%s", E);
    ck_assert_uint_eq(W.n_push, SIM_WF_MAX_PUSHES);
    ck_assert_double_eq_tol(W.push[SIM_WF_MAX_PUSHES - 1u].t_s, (double)(SIM_WF_MAX_PUSHES - 1u), 1e-12);
    snprintf(text + at, sizeof text - at, "push t=99 force=10\n");
    sim_worldfile_t before = W;
    ck_assert_int_eq(parse(text), -EINVAL);
    char want[32];
    snprintf(want, sizeof want, "t.wf:%u: ", SIM_WF_MAX_PUSHES + 1u);
    ck_assert_msg(!strncmp(E, want, strlen(want)) && strstr(E, "more than 64 pushes"), "%s", E);
    ck_assert_int_eq(memcmp(&W, &before, sizeof W), 0);

    at = 0;
    for (unsigned i = 0; i <= SIM_WF_MAX_BOXES; ++i)
        at += (size_t)snprintf(text + at, sizeof text - at, "box x=%u y=0 lx=0.5 ly=0.5 h=0.1\n", i);
    ck_assert_int_eq(parse(text), -EINVAL);
    snprintf(want, sizeof want, "t.wf:%u: ", SIM_WF_MAX_BOXES + 1u);
    ck_assert_msg(!strncmp(E, want, strlen(want)) && strstr(E, "more than 32 boxes"), "%s", E);

    /* a staircase of 16 up and 16 down is 31 boxes (the last step down is the ground); two
     * boxes before it are one too many */
    ck_assert_msg(parse("box x=9 y=0 lx=1 ly=1 h=0.1\nstairs x=0 n=16 rise=0.1 tread=0.25 top=1 down=16\n") == 0,
                  "%s", E);
    ck_assert_uint_eq(W.n_box, 32u);
    ck_assert_int_eq(parse("box x=9 y=0 lx=1 ly=1 h=0.1\nbox x=9 y=2 lx=1 ly=1 h=0.1\n"
                           "stairs x=0 n=16 rise=0.1 tread=0.25 top=1 down=16\n"), -EINVAL);
    ck_assert_msg(!strncmp(E, "t.wf:3: ", 8) && strstr(E, "more than 32 boxes"), "%s", E);
    at = 0;
    for (unsigned i = 0; i <= SIM_WF_MAX_RAMPS; ++i)
        at += (size_t)snprintf(text + at, sizeof text - at, "ramp x=%u angle=5 up=1\n", 3 * i);
    ck_assert_int_eq(parse(text), -EINVAL);
    snprintf(want, sizeof want, "t.wf:%u: ", SIM_WF_MAX_RAMPS + 1u);
    ck_assert_msg(!strncmp(E, want, strlen(want)) && strstr(E, "more than 4 ramps"), "%s", E);

    /* one world's terrain added to another's, within the counts */
    sim_worldfile_t a, b;
    ck_assert_msg(parse("stairs x=0 n=16 rise=0.1 tread=0.25 top=1 down=15\n") == 0, "%s", E); /* 31 */
    a = W;
    ck_assert_msg(parse("box x=9 y=0 lx=1 ly=1 h=0.1\nramp x=20 angle=5 up=1\n") == 0, "%s", E);
    b = W;
    ck_assert_int_eq(sim_worldfile_add_terrain(&a, &b), 0);
    ck_assert_uint_eq(a.n_box, 32u);
    ck_assert_uint_eq(a.n_ramp, 1u);
    ck_assert_double_eq_tol(a.box[31].x_m, 9.0, 1e-12);
    sim_worldfile_t before2 = a;
    ck_assert_int_eq(sim_worldfile_add_terrain(&a, &b), -ENOSPC);
    ck_assert_int_eq(memcmp(&a, &before2, sizeof a), 0);
}
END_TEST

START_TEST(test_stairs_ramp)
{
    /* 3 up from x = 1 (0.25 m treads), the third a 0.5 m landing, 3 down: the third step down
     * is the ground, no box */
    ck_assert_msg(parse("stairs x=1 n=3 rise=0.1 tread=0.25 top=0.5 down=3 width=0.8\n") == 0, "%s", E);
    ck_assert_uint_eq(W.n_box, 5u);
    static const double want[5][3] = {{1.125, 0.25, 0.1}, {1.375, 0.25, 0.2}, {1.75, 0.5, 0.3},
                                      {2.125, 0.25, 0.2}, {2.375, 0.25, 0.1}};
    for (unsigned i = 0; i < 5; ++i) {
        ck_assert_double_eq_tol(W.box[i].x_m, want[i][0], 1e-12);
        ck_assert_double_eq_tol(W.box[i].y_m, 0.0, 1e-12);
        ck_assert_double_eq_tol(W.box[i].lx_m, want[i][1], 1e-12);
        ck_assert_double_eq_tol(W.box[i].ly_m, 0.8, 1e-12);
        ck_assert_double_eq_tol(W.box[i].h_m, want[i][2], 1e-12);
    }
    /* toward +y, its centre line 0.5 m to the right of the y axis: step 1's centre (0.5, 1.125) */
    ck_assert_msg(parse("stairs x=1 y=-0.5 dir=90 n=2 rise=0.15 tread=0.25\n") == 0, "%s", E);
    ck_assert_uint_eq(W.n_box, 2u);
    ck_assert_double_eq_tol(W.box[0].x_m, 0.5, 1e-12);
    ck_assert_double_eq_tol(W.box[0].y_m, 1.125, 1e-12);
    ck_assert_double_eq_tol(W.box[1].y_m, 1.375, 1e-12);
    ck_assert_double_eq_tol(W.box[1].h_m, 0.3, 1e-12);
    ck_assert_double_eq_tol(W.box[1].yaw_rad, RAD_90, 1e-12);
    ck_assert_double_eq_tol(W.box[1].ly_m, 1.0, 1e-12);   /* default width */
    ck_assert_msg(parse("ramp x=1 angle=10 up=1 top=0.5 down=0.8 y=0.2 dir=45 width=2\n") == 0, "%s", E);
    ck_assert_uint_eq(W.n_ramp, 1u);
    ck_assert_double_eq_tol(W.ramp[0].angle_rad, RAD_10, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].up_m, 1.0, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].top_m, 0.5, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].down_m, 0.8, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].y_m, 0.2, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].dir_rad, RAD_45, 1e-12);
    ck_assert_double_eq_tol(W.ramp[0].width_m, 2.0, 1e-12);
    ck_assert_msg(parse("ramp x=1 angle=10 up=1\n") == 0, "%s", E);
    ck_assert_double_eq_tol(W.ramp[0].down_m, 1.0, 1e-12);   /* down as up */
    ck_assert_double_eq_tol(W.ramp[0].top_m, 0.0, 1e-12);
    ck_assert_int_eq(sim_worldfile_has_terrain(&W), 1);
    ck_assert_msg(parse("ground mu=0.5\n") == 0, "%s", E);
    ck_assert_int_eq(sim_worldfile_has_terrain(&W), 0);
}
END_TEST

START_TEST(test_names)
{
    const robot_t *r = robot_table();
    char text[256];
    /* every joint's name for encoder, drive, link and push */
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        snprintf(text, sizeof text,
                 "encoder joint=%s offset=0.01\ndrive joint=%s delay=4\nlink %s mass=2\n"
                 "push body=%s t=1 force=5\n",
                 r->joint[j].name, r->joint[j].name, r->joint[j].name, r->joint[j].name);
        ck_assert_msg(parse(text) == 0, "%s", E);
        for (unsigned k = 0; k < STRIDE_NUM_JOINTS; ++k) {
            ck_assert_double_eq(W.encoder[k].offset_rad, k == j ? 0.01 : 0.0);
            ck_assert_uint_eq(W.drive[k].delay_ticks, k == j ? 4u : 0u);
        }
        for (unsigned b = 0; b < SIM_WF_NUM_LINKS; ++b)
            ck_assert_double_eq(W.link[b].mass_scale, b == 1u + j ? 2.0 : 1.0);
        ck_assert_uint_eq(W.push[0].body, 1u + j);
    }
    /* legs: every leg link, not the torso; length only on the thighs and shanks; a later line
     * overrides one link */
    ck_assert_msg(parse("link legs mass=1.2 length=1.04\nlink l_knee mass=1.5\nlink torso com=0,0,0.02\n") == 0,
                  "%s", E);
    ck_assert_double_eq(W.link[0].mass_scale, 1.0);
    ck_assert_double_eq_tol(W.link[0].com_offset_m[2], 0.02, 1e-15);
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
        unsigned k = j % STRIDE_JOINTS_PER_LEG;
        int seg = k == 2u || k == 3u; /* hip pitch moves the thigh, the knee the shank */
        ck_assert_double_eq_tol(W.link[1 + j].mass_scale, j == 3u ? 1.5 : 1.2, 1e-12);
        ck_assert_double_eq_tol(W.link[1 + j].length_scale, seg ? 1.04 : 1.0, 1e-12);
        ck_assert_double_eq(W.link[1 + j].com_offset_m[2], 0.0);
    }
    /* bus numbers and all */
    ck_assert_msg(parse("can drop=0.1\ncan bus=3 drop=0.5\n") == 0, "%s", E);
    ck_assert_double_eq_tol(W.can[0].drop_p, 0.1, 1e-15);
    ck_assert_double_eq_tol(W.can[2].drop_p, 0.1, 1e-15);
    ck_assert_double_eq_tol(W.can[3].drop_p, 0.5, 1e-15);
    ck_assert_msg(parse("drive joint=all coulomb=2\nencoder joint=all noise=0.002\n") == 0, "%s", E);
    ck_assert_double_eq_tol(W.drive[11].coulomb_Nm, 2.0, 1e-12);
    ck_assert_double_eq_tol(W.encoder[0].noise_rad, 0.002, 1e-15);
}
END_TEST

START_TEST(test_load)
{
    char path[] = "/tmp/stride-test-worldfile.XXXXXX";
    int fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    FILE *f = fdopen(fd, "w");
    ck_assert_ptr_nonnull(f);
    fputs("# a heavy torso\nseed 42\nlink torso mass=1.3\n", f);
    fclose(f);
    memset(&W, 0, sizeof W);
    ck_assert_msg(sim_worldfile_load(&W, robot_table(), path, E, sizeof E) == 0, "%s", E);
    ck_assert_uint_eq(W.seed, 42u);
    ck_assert_double_eq_tol(W.link[0].mass_scale, 1.3, 1e-12);
    ck_assert_str_eq(W.name, path);
    /* a bad line: the path and its line number */
    f = fopen(path, "w");
    fputs("seed 42\n\nlink torso mass=9\n", f);
    fclose(f);
    sim_worldfile_t before = W;
    ck_assert_int_eq(sim_worldfile_load(&W, robot_table(), path, E, sizeof E), -EINVAL);
    char want[64];
    snprintf(want, sizeof want, "%s:3: ", path);
    ck_assert_msg(!strncmp(E, want, strlen(want)), "%s", E);
    ck_assert_int_eq(memcmp(&W, &before, sizeof W), 0);
    /* a NUL byte: not a text file */
    f = fopen(path, "wb");
    fwrite("seed 1\n\0x\n", 1, 10, f);
    fclose(f);
    ck_assert_int_eq(sim_worldfile_load(&W, robot_table(), path, E, sizeof E), -EINVAL);
    ck_assert_msg(strstr(E, "NUL") != NULL, "%s", E);
    /* more than 64 KiB */
    f = fopen(path, "w");
    for (int i = 0; i < 7000; ++i) fputs("#########\n", f);
    fclose(f);
    ck_assert_int_eq(sim_worldfile_load(&W, robot_table(), path, E, sizeof E), -EINVAL);
    ck_assert_msg(strstr(E, "longer than 65536 bytes") != NULL, "%s", E);
    unlink(path);
    ck_assert_int_eq(sim_worldfile_load(&W, robot_table(), path, E, sizeof E), -ENOENT);
    ck_assert_msg(strstr(E, path) && strstr(E, "cannot open"), "%s", E);
    ck_assert_int_eq(memcmp(&W, &before, sizeof W), 0);
}
END_TEST

/* ---- the world built from a file ---------------------------------------------------------- */
static double anchor_dist(const sim_world_t *w, unsigned a, unsigned b)
{
    dVector3 pa, pb;
    dJointGetHingeAnchor(w->joint[a], pa);
    dJointGetHingeAnchor(w->joint[b], pb);
    return sqrt(((double)pa[0] - (double)pb[0]) * ((double)pa[0] - (double)pb[0]) +
                ((double)pa[1] - (double)pb[1]) * ((double)pa[1] - (double)pb[1]) +
                ((double)pa[2] - (double)pb[2]) * ((double)pa[2] - (double)pb[2]));
}

/* v (world) in the pelvis frame, from the midpoint of the hip joints */
static void pelvis_local(const sim_world_t *w, const dReal *v, double out[3])
{
    dVector3 l, r;
    dJointGetHingeAnchor(w->joint[0], l);
    dJointGetHingeAnchor(w->joint[6], r);
    const dReal *R = dBodyGetRotation(w->body[0]);
    double d[3];
    for (int i = 0; i < 3; ++i) d[i] = (double)v[i] - 0.5 * ((double)l[i] + (double)r[i]);
    for (int i = 0; i < 3; ++i) /* R^T d, ODE rows of 4 */
        out[i] = (double)R[i] * d[0] + (double)R[4 + i] * d[1] + (double)R[8 + i] * d[2];
}

START_TEST(test_world_model_error)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    ck_assert_msg(parse("link torso mass=1.3 com=0.02,0,0\nlink l_hip_pitch length=1.05\n"
                        "link r_knee length=0.95 mass=0.5\n") == 0, "%s", E);
    sim_world_default_params(r, &p);
    p.harness = 1;
    p.wf = &W;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    sim_world_truth(&w, &t);
    /* 56 kg + 30% of the 20 kg body - half of a 4 kg shank */
    ck_assert_double_eq_tol(t.mass_kg, 56.0 + 6.0 - 2.0, 1e-9);
    /* hip pitch to knee: the left thigh 5% long; knee to ankle: the right shank 5% short */
    ck_assert_double_eq_tol(anchor_dist(&w, 3, 2), 0.315, 1e-9);
    ck_assert_double_eq_tol(anchor_dist(&w, 4, 3), 0.300, 1e-9);
    ck_assert_double_eq_tol(anchor_dist(&w, 9, 8), 0.300, 1e-9);
    ck_assert_double_eq_tol(anchor_dist(&w, 10, 9), 0.285, 1e-9);
    ck_assert_double_eq_tol(w.box_m[1 + 2][2], 0.24 * 1.05, 1e-12);
    /* the body block's mass 2 cm forward of the table's COM (0, 0, 0.2535), its box not */
    double c[3];
    pelvis_local(&w, dBodyGetPosition(w.body[0]), c);
    ck_assert_double_eq_tol(c[0], 0.02, 1e-9);
    ck_assert_double_eq_tol(c[1], 0.0, 1e-9);
    ck_assert_double_eq_tol(c[2], 0.2535, 1e-9);
    pelvis_local(&w, dGeomGetPosition(w.geom[0]), c);
    ck_assert_double_eq_tol(c[0], 0.0, 1e-9);
    ck_assert_double_eq_tol(c[2], 0.2535, 1e-9);
    /* the left thigh's COM at mid-thigh of the longer thigh: 0.1575 m below the hip */
    dVector3 hip;
    dJointGetHingeAnchor(w.joint[2], hip);
    const dReal *tc = dBodyGetPosition(w.body[1 + 2]);
    double dd = sqrt(((double)tc[0] - (double)hip[0]) * ((double)tc[0] - (double)hip[0]) +
                     ((double)tc[1] - (double)hip[1]) * ((double)tc[1] - (double)hip[1]) +
                     ((double)tc[2] - (double)hip[2]) * ((double)tc[2] - (double)hip[2]));
    ck_assert_double_eq_tol(dd, 0.1575, 1e-9);
    /* the lower sole (the longer left leg's) on the ground */
    ck_assert_double_eq_tol(fmin(t.sole_m[0][2], t.sole_m[1][2]), 0.0, 1e-9);
    ck_assert(t.sole_m[1][2] > t.sole_m[0][2] + 0.02);
    sim_world_destroy(&w);
}
END_TEST

START_TEST(test_world_terrain)
{
    const robot_t *r = robot_table();
    const double t5 = 0.087488663525924; /* tan(5 deg) */
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    /* up 5 deg from x = -1 (the robot stands on it), a tall box turned 45 deg at x = 3 */
    ck_assert_msg(parse("slope angle=5 x=-1\nbox x=3 y=0 lx=1 ly=1 h=1 yaw=45\n") == 0, "%s", E);
    sim_world_default_params(r, &p);
    p.harness = 1;
    p.wf = &W;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    ck_assert_int_eq(w.plane_on, 1);
    ck_assert_uint_eq(w.n_terrain, 3u);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, -2.0, 0.0), 0.0, 1e-12);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 0.0, 5.0), t5, 1e-12);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 3.0, 0.6), 1.0, 1e-12);  /* (0.42, 0.42) in the box */
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 3.0, 0.75), 4.0 * t5, 1e-12); /* (0.53, 0.53): out */
    /* feet flat, under the hips at x = 0: the toes (x = 0.105) rest on the slope */
    sim_world_truth(&w, &t);
    ck_assert_double_eq_tol(t.sole_m[0][2], 1.105 * t5, 1e-9);
    ck_assert_double_eq_tol(t.sole_m[1][2], 1.105 * t5, 1e-9);
    sim_world_destroy(&w);

    /* down 5 deg from x = 0.5: the plane gives way to a flat box ending at the line */
    ck_assert_msg(parse("slope angle=-5 x=0.5\n") == 0, "%s", E);
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    ck_assert_int_eq(w.plane_on, 0);
    ck_assert_uint_eq(w.n_terrain, 2u);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 0.0, 0.0), 0.0, 1e-12);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 1.5, -3.0), -t5, 1e-12);
    sim_world_truth(&w, &t);
    ck_assert_double_eq_tol(t.sole_m[0][2], 0.0, 1e-9);
    /* the slope box's top face centre 50 m down the slope from the line: (0.5 + 50 cos a,
     * 50 sin a) for a = -5 deg; the flat box's centre 50 m back and 5 m down */
    double top[3];
    const dReal *gp = dGeomGetPosition(w.terrain[0]), *gr = dGeomGetRotation(w.terrain[0]);
    for (int i = 0; i < 3; ++i) top[i] = (double)gp[i] + 5.0 * (double)gr[i * 4 + 2];
    ck_assert_double_eq_tol(top[0], 0.5 + 49.809734904587276, 1e-9);
    ck_assert_double_eq_tol(top[1], 0.0, 1e-9);
    ck_assert_double_eq_tol(top[2], -4.357787137382908, 1e-9);
    gp = dGeomGetPosition(w.terrain[1]);
    ck_assert_double_eq_tol((double)gp[0], 0.5 - 50.0, 1e-9);
    ck_assert_double_eq_tol((double)gp[2], -5.0, 1e-9);
    sim_world_destroy(&w);
}
END_TEST

/* Step the world with the harness on and the joints held near q0 (stiff PD), so the feet
 * settle on what is under them. */
static void settle(sim_world_t *w, const double q0[STRIDE_NUM_JOINTS], unsigned n)
{
    for (unsigned k = 0; k < n; ++k) {
        double q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS], tau[STRIDE_NUM_JOINTS];
        sim_world_joints(w, q, qd);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) tau[j] = 2000.0 * (q0[j] - q[j]) - 20.0 * qd[j];
        sim_world_step(w, tau);
    }
}

START_TEST(test_world_stairs_ramp)
{
    const robot_t *r = robot_table();
    const double t10 = 0.17632698070846498; /* tan(10 deg) */
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    /* a step 0.05 m high under the whole robot (x -0.2 .. 0.3): both feet on it, inside */
    ck_assert_msg(parse("stairs x=-0.2 n=1 rise=0.05 tread=0.5\n") == 0, "%s", E);
    sim_world_default_params(r, &p);
    p.harness = 1;
    p.wf = &W;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    ck_assert_uint_eq(w.n_terrain, 2u);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 0.0, 0.0), 0.05, 1e-12);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 0.31, 0.0), 0.0, 1e-12);
    settle(&w, p.q0_rad, 200);
    sim_world_truth(&w, &t);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        const sim_foot_patch_t *fp = &t.patch[l];
        ck_assert_double_eq_tol(t.sole_m[l][2], 0.05, 1e-3);
        ck_assert_int_gt(fp->n_sole, 3);
        ck_assert_int_eq(fp->n_edge, 0);
        ck_assert_int_eq(fp->tread, 1);
        ck_assert_uint_eq(fp->terrain_mask, 2u);
        ck_assert_double_eq_tol(fp->overhang_m, 0.0, 1e-12);
        /* the patch is the sole: 0.21 x 0.10 m about its centre */
        ck_assert_double_eq_tol(fp->patch_m[0], -0.105, 2e-3);
        ck_assert_double_eq_tol(fp->patch_m[1], 0.105, 2e-3);
        ck_assert_double_eq_tol(fp->patch_m[2], -0.05, 2e-3);
        ck_assert_double_eq_tol(fp->patch_m[3], 0.05, 2e-3);
    }
    sim_world_destroy(&w);

    /* the step's edge at x = 0.05: the front 0.055 m of each sole reaches past it */
    ck_assert_msg(parse("stairs x=-0.2 n=1 rise=0.05 tread=0.25\n") == 0, "%s", E);
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    settle(&w, p.q0_rad, 200);
    sim_world_truth(&w, &t);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; ++l) {
        const sim_foot_patch_t *fp = &t.patch[l];
        ck_assert_int_eq(fp->tread, 1);
        ck_assert_double_eq_tol(fp->overhang_m, 0.055, 3e-3);
        ck_assert_double_eq_tol(fp->patch_m[1], 0.05, 3e-3); /* the contacts stop at the edge */
    }
    sim_world_destroy(&w);

    /* a ramp up 10 deg from x = 1 for 1 m, 0.5 m flat, down for 1 m */
    ck_assert_msg(parse("ramp x=1 angle=10 up=1 top=0.5\n") == 0, "%s", E);
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    ck_assert_uint_eq(w.n_terrain, 4u);
    static const double pts[][2] = {{0.9, 0.0}, {1.5, 0.5 * t10}, {2.0, t10}, {2.2, t10}, {2.5, t10},
                                    {2.8, 0.7 * t10}, {3.4, 0.1 * t10}, {3.6, 0.0}};
    for (size_t i = 0; i < sizeof pts / sizeof pts[0]; ++i)
        ck_assert_double_eq_tol(sim_world_ground_z(&w, pts[i][0], 0.3), pts[i][1], 1e-12);
    ck_assert_double_eq_tol(sim_world_ground_z(&w, 1.5, 0.6), 0.0, 1e-12); /* beside it (width 1) */
    /* ODE agrees: each point of the profile is on the surface of the geom under it */
    for (size_t i = 1; i < 7; ++i) {
        dReal best = (dReal)1e9;
        for (unsigned g = 1; g < w.n_terrain; ++g) {
            dReal d = dGeomBoxPointDepth(w.terrain[g], (dReal)pts[i][0], 0.3, (dReal)pts[i][1]);
            if (fabs((double)d) < fabs((double)best)) best = d;
        }
        ck_assert_double_eq_tol((double)best, 0.0, 1e-9);
    }
    sim_world_destroy(&w);
}
END_TEST

static Suite *worldfile_suite(void)
{
    Suite *s = suite_create("sim_worldfile");
    TCase *tc = tcase_create("parse");
    tcase_add_test(tc, test_empty_is_default);
    tcase_add_test(tc, test_every_directive);
    tcase_add_test(tc, test_ranges);
    tcase_add_test(tc, test_malformed);
    tcase_add_test(tc, test_counts);
    tcase_add_test(tc, test_names);
    tcase_add_test(tc, test_load);
    tcase_add_test(tc, test_stairs_ramp);
    suite_add_tcase(s, tc);
    tc = tcase_create("world");
    tcase_add_test(tc, test_world_model_error);
    tcase_add_test(tc, test_world_terrain);
    tcase_add_test(tc, test_world_stairs_ramp);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(worldfile_suite)
