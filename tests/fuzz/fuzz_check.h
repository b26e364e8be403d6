/* stride — the fuzz targets' property check: a failed property aborts, so libFuzzer keeps the
 * input as a crash (tests/fuzz/README.md). Unlike assert it is never compiled out. */
#ifndef STRIDE_FUZZ_CHECK_H
#define STRIDE_FUZZ_CHECK_H

#include <stdio.h>
#include <stdlib.h>

#define FUZZ_CHECK(cond)                                                                     \
    do {                                                                                     \
        if (!(cond)) {                                                                       \
            fprintf(stderr, "%s:%d: property failed: %s\n", __FILE__, __LINE__, #cond);      \
            abort();                                                                         \
        }                                                                                    \
    } while (0)

#endif /* STRIDE_FUZZ_CHECK_H */
