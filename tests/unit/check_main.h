/* A main() for one Check suite per test program: runs it, prints Check's summary, and exits
 * non-zero on any failure. Use: STRIDE_CHECK_MAIN(lipm_suite) after defining
 * `static Suite *lipm_suite(void)`. */
#ifndef STRIDE_CHECK_MAIN_H
#define STRIDE_CHECK_MAIN_H

#include <check.h>
#include <stdlib.h>

#define STRIDE_CHECK_MAIN(make_suite)                                   \
    int main(void)                                                      \
    {                                                                   \
        SRunner *sr = srunner_create(make_suite());                     \
        srunner_run_all(sr, CK_NORMAL);                                 \
        int failed = srunner_ntests_failed(sr);                         \
        srunner_free(sr);                                               \
        return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;               \
    }

#endif /* STRIDE_CHECK_MAIN_H */
