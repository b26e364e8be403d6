/* The ground contact's stiffness: the same spring-damper at any physics step.
 *
 * The contact is a spring of SIM_CONTACT_K_N_PER_M per corner (sim_world.h), its ERP and CFM
 * worked out from the step. Golden value from statics alone: the 56 kg robot standing still on
 * its 8 sole corners carries m g, so the corners sink m g / (8 k) on average, and the sole
 * centre of a flat foot sinks the mean of its corners: both sole centres together sink
 * 56 x 9.80665 / (8 x 1e6) = 68.6 um, whatever the step. A step whose ERP and CFM were worked
 * out for another step would make the ground softer or stiffer by the ratio of the steps. */
#include <math.h>
#include <string.h>

#include "../unit/check_main.h"
#include "robot.h"
#include "sim_world.h"

typedef struct {
    double sink_m;      /* mean depth of the two sole centres below z = 0, last 0.5 s */
    double fz_N;        /* mean vertical contact force, last 0.5 s */
    double pelvis_z_m;  /* pelvis height at the end */
    int contacts[2];    /* contact points per foot at the end */
} stand_t;

/* Stand 2 s under joint PD on the true state with physics steps of h seconds. */
static void stand(double h, stand_t *out)
{
    const robot_t *r = robot_table();
    sim_world_t w;
    sim_world_params_t p;
    sim_truth_t t;
    double q[STRIDE_NUM_JOINTS], qd[STRIDE_NUM_JOINTS], tau[STRIDE_NUM_JOINTS];
    sim_world_default_params(r, &p);
    p.substep_s = h;
    ck_assert_int_eq(sim_world_create(&w, r, &p), 0);
    unsigned steps = (unsigned)lround(2.0 / h), from = (unsigned)lround(1.5 / h), n = 0;
    double sink = 0.0, fz = 0.0;
    for (unsigned s = 0; s < steps; ++s) {
        sim_world_joints(&w, q, qd);
        for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j) {
            const robot_joint_t *jt = &r->joint[j];
            double tq = jt->kp_Nm_per_rad * (p.q0_rad[j] - q[j]) - jt->kd_Nms_per_rad * qd[j];
            tau[j] = fmax(-jt->tau_max_Nm, fmin(jt->tau_max_Nm, tq));
        }
        sim_world_step(&w, tau);
        if (s >= from) {
            sim_world_truth(&w, &t);
            sink += -0.5 * (t.sole_m[0][2] + t.sole_m[1][2]);
            fz += t.foot_force_N[0][2] + t.foot_force_N[1][2];
            n++;
        }
    }
    sim_world_truth(&w, &t);
    out->sink_m = sink / n;
    out->fz_N = fz / n;
    out->pelvis_z_m = t.pelvis_m[2];
    out->contacts[0] = t.foot_contact[0];
    out->contacts[1] = t.foot_contact[1];
    sim_world_destroy(&w);
}

static const double sink_golden_m = 56.0 * 9.80665 / (8.0 * 1.0e6);

START_TEST(test_sink_at_1ms)
{
    stand_t s;
    stand(0.001, &s);
    ck_assert_int_eq(s.contacts[0], 4);
    ck_assert_int_eq(s.contacts[1], 4);
    ck_assert_double_eq_tol(s.fz_N, 56.0 * 9.80665, 0.01 * 56.0 * 9.80665);
    ck_assert_msg(fabs(s.sink_m - sink_golden_m) < 0.01 * sink_golden_m,
                  "sink %.2f um, m g / (8 k) = %.2f um", 1e6 * s.sink_m, 1e6 * sink_golden_m);
}
END_TEST

START_TEST(test_sink_at_half_ms)
{
    stand_t s;
    stand(0.0005, &s);
    ck_assert_int_eq(s.contacts[0], 4);
    ck_assert_int_eq(s.contacts[1], 4);
    ck_assert_msg(fabs(s.sink_m - sink_golden_m) < 0.01 * sink_golden_m,
                  "sink %.2f um, m g / (8 k) = %.2f um", 1e6 * s.sink_m, 1e6 * sink_golden_m);
}
END_TEST

/* The standing robot is the same at both steps: the sinks agree to 1 %, the pelvis to 10 um. */
START_TEST(test_same_stand_at_both_steps)
{
    stand_t a, b;
    stand(0.001, &a);
    stand(0.0005, &b);
    ck_assert_msg(fabs(a.sink_m - b.sink_m) < 0.01 * sink_golden_m, "sink %.3f um vs %.3f um",
                  1e6 * a.sink_m, 1e6 * b.sink_m);
    ck_assert_double_eq_tol(a.pelvis_z_m, b.pelvis_z_m, 1e-5);
}
END_TEST

static Suite *sim_contact_suite(void)
{
    Suite *s = suite_create("sim_contact");
    TCase *tc = tcase_create("stiffness");
    tcase_set_timeout(tc, 60);
    tcase_add_test(tc, test_sink_at_1ms);
    tcase_add_test(tc, test_sink_at_half_ms);
    tcase_add_test(tc, test_same_stand_at_both_steps);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(sim_contact_suite)
