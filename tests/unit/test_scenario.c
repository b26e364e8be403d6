/* Check suite: built-in scenarios and the step-file parser (firmware/core/scenario.h). */
#include <errno.h>
#include <math.h>
#include <string.h>

#include "check_main.h"
#include "scenario.h"

#define TP 3.14159265358979323846

static scenario_t sc;
static gait_t g;

START_TEST(names_load)
{
    const char *const *n = scenario_names();
    int count = 0;
    for (; *n; n++, count++) {
        ck_assert_int_eq(scenario_by_name(*n, &sc), 0);
        ck_assert_str_eq(sc.name, *n);
        ck_assert(sc.t_walk_s >= sc.t_enable_s + sc.t_stand_s);
        ck_assert(sc.gait.z_c_m > 0.0);
    }
    ck_assert_int_eq(count, 6);
    ck_assert_int_eq(scenario_by_name("nope", &sc), -ENOENT);
    ck_assert_int_eq(scenario_by_name(NULL, &sc), -ENOENT);
}
END_TEST

START_TEST(circle_is_the_papers)
{
    double x = 0.0, y = 0.0, th = 0.0;
    uint32_t i;
    ck_assert_int_eq(scenario_by_name("circle", &sc), 0);
    ck_assert_uint_eq(sc.n_steps, 20u);
    ck_assert_double_eq_tol(sc.gait.t_single_s, 0.4, 1e-15);
    ck_assert_double_eq_tol(sc.gait.t_double_s, 0.1, 1e-15);
    for (i = 0; i < sc.n_steps; i++) {
        ck_assert_double_eq_tol(sc.steps[i].turn_rad, TP / 10.0, 1e-15);
        th += sc.steps[i].turn_rad;
        x += cos(th) * sc.steps[i].length_m;
        y += sin(th) * sc.steps[i].length_m;
    }
    /* the nominal chain closes */
    ck_assert_double_eq_tol(x, 0.0, 1e-12);
    ck_assert_double_eq_tol(y, 0.0, 1e-12);
    ck_assert_double_eq_tol(th, 2.0 * TP, 1e-12);
    ck_assert_int_eq(scenario_by_name("stand", &sc), 0);
    ck_assert_uint_eq(sc.n_steps, 0u);
}
END_TEST

START_TEST(stop_and_go_queues_a_pause)
{
    ck_assert_int_eq(scenario_by_name("stop-and-go", &sc), 0);
    ck_assert_int_eq(gait_init(&g, &sc.gait, 0, 0, 0, 0.0), 0);
    ck_assert_int_eq(scenario_queue(&sc, &g), 0);
    ck_assert_uint_eq(gait_queued(&g), sc.n_steps);
    ck_assert_uint_eq(g.q_count, sc.n_steps + 1u); /* the steps and one pause */
    /* told to stop: no more steps */
    ck_assert_int_eq(gait_push(&g, &sc.steps[0]), -EPIPE);
}
END_TEST

static int parse(const char *text, uint32_t *line)
{
    return scenario_parse_steps(text, (uint32_t)strlen(text), &sc, line);
}

START_TEST(parse_good_file)
{
    const char *t = "# a walk\n"
                    "t_single_s 0.5\n"
                    "t_double_s 0.12   # comment\n"
                    "z_c_m 0.5\n"
                    "0.2 0 0\n"
                    "  0.15 -0.005 0.1 # turning\n"
                    "\n"
                    "pause 1.5\n"
                    "-1e-1 +0.0 -2.5E-1\r\n"
                    "0.3 0.0 0";
    uint32_t line = 99;
    ck_assert_int_eq(parse(t, &line), 0);
    ck_assert_uint_eq(line, 0u);
    ck_assert_uint_eq(sc.n_steps, 4u);
    ck_assert_double_eq_tol(sc.gait.t_single_s, 0.5, 1e-15);
    ck_assert_double_eq_tol(sc.gait.t_double_s, 0.12, 1e-15);
    ck_assert_double_eq_tol(sc.gait.z_c_m, 0.5, 1e-15);
    ck_assert_double_eq_tol(sc.steps[1].length_m, 0.15, 1e-15);
    ck_assert_double_eq_tol(sc.steps[1].lateral_m, -0.005, 1e-15);
    ck_assert_double_eq_tol(sc.steps[1].turn_rad, 0.1, 1e-15);
    ck_assert_double_eq_tol(sc.steps[2].length_m, -0.1, 1e-15);
    ck_assert_double_eq_tol(sc.steps[2].turn_rad, -0.25, 1e-15);
    ck_assert_double_eq_tol(sc.pause_after_s[1], 1.5, 1e-15);
    ck_assert(!(sc.pause_after_s[0] > 0.0));
    ck_assert_double_eq_tol(sc.steps[3].length_m, 0.3, 1e-15);
    ck_assert_int_eq(parse("", &line), 0);
    ck_assert_uint_eq(sc.n_steps, 0u);
}
END_TEST

START_TEST(parse_bad_files)
{
    static const struct {
        const char *text;
        int err;
        uint32_t line;
    } cases[] = {
        {"0.2 0 0\n0.2 0\n", -EINVAL, 2u},          /* two numbers */
        {"0.2 0 0 0 0 0 7\n", -EINVAL, 1u},         /* seven */
        {"0.2 0 0 7\n", -ERANGE, 1u},               /* a 7 m stair */
        {"0.25 0 0 0.1 0 0\n", -ERANGE, 1u},        /* a 0.1 m stair at the default z_c: reach */
        {"0.2 0 0 0 0.6\n", -ERANGE, 1u},           /* beyond max_slope_rad */
        {"0.02 0 0 0.05\n", -ERANGE, 1u},           /* climbing on the spot */
        {"0.2 0 0 0 nan\n", -EINVAL, 1u},
        {"0.2 abc 0\n", -EINVAL, 1u},
        {"nan 0 0\n", -EINVAL, 1u},
        {"0.1 inf 0\n", -EINVAL, 1u},
        {"1e999 0 0\n", -EINVAL, 1u},               /* overflows to infinity */
        {"0.1 0 0\n\n0.2.3 0 0\n", -EINVAL, 3u},
        {"0.1e 0 0\n", -EINVAL, 1u},
        {"speed 3\n", -EINVAL, 1u},                 /* unknown key */
        {"t_single_s\n", -EINVAL, 1u},
        {"t_single_s 0.4 0.5\n", -EINVAL, 1u},
        {"t_single_s 0\n", -ERANGE, 1u},
        {"t_double_s -0.1\n", -ERANGE, 1u},
        {"z_c_m -0.5\n", -ERANGE, 1u},
        {"0.31 0 0\n", -ERANGE, 1u},                /* beyond max_length_m */
        {"0.2 0.5 0\n", -ERANGE, 1u},
        {"0.2 0 -0.5\n", -ERANGE, 1u},
        {"pause 1\n", -ERANGE, 1u},                 /* a pause before any step */
        {"0.2 0 0\npause -1\n", -ERANGE, 2u},
    };
    unsigned i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        uint32_t line = 0;
        ck_assert_msg(parse(cases[i].text, &line) == cases[i].err, "case %u", i);
        ck_assert_msg(line == cases[i].line, "case %u: line %u", i, (unsigned)line);
    }
    {
        /* an embedded NUL, and too many steps */
        static char big[STRIDE_MAX_STEPS * 10u + 32u];
        const char nul[] = "0.1 0 0\n0.1\0 0 0\n";
        uint32_t line = 0, k;
        ck_assert_int_eq(scenario_parse_steps(nul, sizeof nul - 1u, &sc, &line), -EINVAL);
        ck_assert_uint_eq(line, 2u);
        big[0] = '\0';
        for (k = 0; k < STRIDE_MAX_STEPS + 1u; k++) strcat(big, "0.1 0 0\n");
        ck_assert_int_eq(parse(big, &line), -ENOSPC);
        ck_assert_uint_eq(line, STRIDE_MAX_STEPS + 1u);
    }
    {
        /* pauses between steps take room in the generator's queue: half the steps, each
         * followed by a pause, fill it; the step after them is refused, not left to
         * scenario_queue to fail on; a pause after the last step takes none */
        static char big[STRIDE_MAX_STEPS * 20u + 32u];
        uint32_t line = 0, k;
        big[0] = '\0';
        for (k = 0; k < STRIDE_MAX_STEPS / 2u; k++) strcat(big, "0.1 0 0\npause 1\n");
        ck_assert_int_eq(parse(big, &line), 0);
        strcat(big, "0.1 0 0\n");
        ck_assert_int_eq(parse(big, &line), -ENOSPC);
        ck_assert_uint_eq(line, STRIDE_MAX_STEPS + 1u);
        big[0] = '\0';
        for (k = 0; k < STRIDE_MAX_STEPS / 2u - 1u; k++) strcat(big, "0.1 0 0\npause 1\n");
        strcat(big, "0.1 0 0\n0.1 0 0\npause 1\n");
        ck_assert_int_eq(parse(big, &line), 0);
        gait_init(&g, &sc.gait, 0.0, 0.0, 0.0, 0.0);
        ck_assert_int_eq(scenario_queue(&sc, &g), 0);
    }
}
END_TEST

static Suite *scenario_suite(void)
{
    Suite *s = suite_create("scenario");
    TCase *tc = tcase_create("core");
    tcase_add_test(tc, names_load);
    tcase_add_test(tc, circle_is_the_papers);
    tcase_add_test(tc, stop_and_go_queues_a_pause);
    tcase_add_test(tc, parse_good_file);
    tcase_add_test(tc, parse_bad_files);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(scenario_suite)
