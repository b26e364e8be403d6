/* tests/integ/test_util.c — the programs' shared helpers (firmware/util): the checked number
 * parsers (parse.h) on good, bad and edge strings, and scenario_file_load (scenario_file.h) on
 * a good step file, a missing one, a bad line, one too long and unknown scenario names. */
#define _GNU_SOURCE
#include <check.h>
#include <errno.h>
#include <float.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "../unit/check_main.h"
#include "parse.h"
#include "scenario_file.h"

START_TEST(doubles_whole_finite_in_range)
{
    double v = -1.0;
    ck_assert_int_eq(parse_double("2.5", 0.0, 10.0, &v), 0);
    ck_assert_double_eq_tol(v, 2.5, 1e-15);
    ck_assert_int_eq(parse_double("-1e-3", -1.0, 1.0, &v), 0);
    ck_assert_double_eq_tol(v, -0.001, 1e-18);
    ck_assert_int_eq(parse_double("10", 0.0, 10.0, &v), 0); /* the bounds are in range */
    ck_assert_double_eq_tol(v, 10.0, 1e-15);
    v = 7.0;
    /* refused, and *out left alone */
    ck_assert_int_eq(parse_double("10.000001", 0.0, 10.0, &v), -ERANGE);
    ck_assert_int_eq(parse_double("-0.5", 0.0, 10.0, &v), -ERANGE);
    ck_assert_int_eq(parse_double("", 0.0, 10.0, &v), -EINVAL);
    ck_assert_int_eq(parse_double(NULL, 0.0, 10.0, &v), -EINVAL);
    ck_assert_int_eq(parse_double("fast", 0.0, 10.0, &v), -EINVAL);
    ck_assert_int_eq(parse_double("2.5x", 0.0, 10.0, &v), -EINVAL);
    ck_assert_int_eq(parse_double("2.5 ", 0.0, 10.0, &v), -EINVAL);
    ck_assert_int_eq(parse_double("nan", -DBL_MAX, DBL_MAX, &v), -EINVAL);
    ck_assert_int_eq(parse_double("inf", -DBL_MAX, DBL_MAX, &v), -EINVAL);
    ck_assert_int_eq(parse_double("-infinity", -DBL_MAX, DBL_MAX, &v), -EINVAL);
    ck_assert_int_eq(parse_double("1e400", -DBL_MAX, DBL_MAX, &v), -EINVAL);  /* overflow */
    ck_assert_int_eq(parse_double("1e-400", -DBL_MAX, DBL_MAX, &v), -EINVAL); /* underflow */
    ck_assert_double_eq_tol(v, 7.0, 1e-15);
}
END_TEST

START_TEST(integers_whole_in_range)
{
    long l = -7;
    unsigned u = 7u;
    ck_assert_int_eq(parse_long("99", 0, 99, &l), 0);
    ck_assert_int_eq(l, 99);
    ck_assert_int_eq(parse_long("-3", -5, 5, &l), 0);
    ck_assert_int_eq(l, -3);
    l = 11;
    ck_assert_int_eq(parse_long("100", 0, 99, &l), -ERANGE);
    ck_assert_int_eq(parse_long("1.5", 0, 99, &l), -EINVAL);
    ck_assert_int_eq(parse_long("0x10", 0, 99, &l), -EINVAL); /* decimal only */
    ck_assert_int_eq(parse_long("99999999999999999999999", 0, 99, &l), -EINVAL);
    ck_assert_int_eq(parse_long("", 0, 99, &l), -EINVAL);
    ck_assert_int_eq(l, 11);
    ck_assert_int_eq(parse_uint("100", 1, 100, &u), 0);
    ck_assert_uint_eq(u, 100u);
    u = 7u;
    ck_assert_int_eq(parse_uint("-1", 0, 100, &u), -EINVAL); /* not wrapped to ULONG_MAX */
    ck_assert_int_eq(parse_uint("-0", 0, 100, &u), -EINVAL);
    ck_assert_int_eq(parse_uint("0", 1, 100, &u), -ERANGE);
    ck_assert_int_eq(parse_uint("12ab", 1, 100, &u), -EINVAL);
    ck_assert_int_eq(parse_uint(NULL, 1, 100, &u), -EINVAL);
    ck_assert_uint_eq(u, 7u);
}
END_TEST

/* Write text to a fresh temporary file; its name into path[64]. */
static void temp_file(char *path, const char *text, size_t len)
{
    FILE *f;
    int fd;
    strcpy(path, "/tmp/stride-test-util.XXXXXX");
    fd = mkstemp(path);
    ck_assert_int_ge(fd, 0);
    f = fdopen(fd, "w");
    ck_assert_ptr_nonnull(f);
    ck_assert_uint_eq(fwrite(text, 1, len, f), len);
    ck_assert_int_eq(fclose(f), 0);
}

START_TEST(step_files_and_names)
{
    static char big[SCENARIO_FILE_MAX_BYTES + 16u];
    static scenario_t s;
    char path[64], why[256];
    const char *good = "# two steps\n0.1 0 0\n0.1 0 0\n";
    const char *bad = "0.1 0 0\n0.1 0 zz\n";

    temp_file(path, good, strlen(good));
    ck_assert_int_eq(scenario_file_load(path, NULL, &s, why, sizeof why), 0);
    ck_assert_uint_eq(s.n_steps, 2u);
    ck_assert_double_eq_tol(s.steps[1].length_m, 0.1, 1e-12);
    unlink(path);
    /* the same path once the file is gone */
    ck_assert_int_eq(scenario_file_load(path, NULL, &s, why, sizeof why), -ENOENT);
    ck_assert_msg(strstr(why, "cannot open step file") && strstr(why, path) &&
                  strstr(why, strerror(ENOENT)), "%s", why);

    temp_file(path, bad, strlen(bad));
    ck_assert_int_eq(scenario_file_load(path, NULL, &s, why, sizeof why), -EINVAL);
    ck_assert_msg(strstr(why, path) && strstr(why, "line 2: bad line"), "%s", why);
    unlink(path);

    memset(big, '#', sizeof big);
    temp_file(path, big, SCENARIO_FILE_MAX_BYTES);
    ck_assert_int_eq(scenario_file_load(path, NULL, &s, why, sizeof why), -EFBIG);
    ck_assert_msg(strstr(why, "too long (64 KiB at most)") != NULL, "%s", why);
    unlink(path);
    big[SCENARIO_FILE_MAX_BYTES - 2u] = '\n';
    temp_file(path, big, SCENARIO_FILE_MAX_BYTES - 1u); /* one byte less: a comment, no steps */
    ck_assert_int_eq(scenario_file_load(path, NULL, &s, why, sizeof why), 0);
    ck_assert_uint_eq(s.n_steps, 0u);
    unlink(path);

    /* a name when there is no file */
    ck_assert_int_eq(scenario_file_load(NULL, "circle", &s, why, sizeof why), 0);
    ck_assert_str_eq(s.name, "circle");
    ck_assert_int_eq(scenario_file_load(NULL, "moonwalk", &s, why, sizeof why), -ENOENT);
    ck_assert_str_eq(why, "unknown scenario moonwalk (known: stand straight circle stop-and-go stairs slope)");
    ck_assert_int_eq(scenario_file_load(NULL, NULL, &s, why, sizeof why), -ENOENT);
    /* a short buffer is cut, still terminated; none at all is allowed */
    ck_assert_int_eq(scenario_file_load(NULL, "moonwalk", &s, why, 12), -ENOENT);
    ck_assert_str_eq(why, "unknown sce");
    ck_assert_int_eq(scenario_file_load(NULL, "moonwalk", &s, NULL, 0), -ENOENT);
}
END_TEST

static Suite *util_suite(void)
{
    Suite *s = suite_create("util");
    TCase *tc = tcase_create("util");
    tcase_add_test(tc, doubles_whole_finite_in_range);
    tcase_add_test(tc, integers_whole_in_range);
    tcase_add_test(tc, step_files_and_names);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(util_suite)
