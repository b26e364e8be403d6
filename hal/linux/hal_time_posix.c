/* stride HAL — CLOCK_MONOTONIC time backend (hal_time.h). */
#define _POSIX_C_SOURCE 200809L
#include "hal_time.h"

#include <errno.h>
#include <stddef.h>
#include <time.h>

int64_t hal_time_posix_now_ns(void)
{
    struct timespec ts;
    if (clock_gettime(CLOCK_MONOTONIC, &ts) != 0) {
        return 0; /* CLOCK_MONOTONIC is mandatory on Linux: cannot fail with a valid pointer */
    }
    return (int64_t)ts.tv_sec * HAL_TIME_NS_PER_S + (int64_t)ts.tv_nsec;
}

int hal_time_posix_sleep_until_ns(int64_t t_ns)
{
    if (t_ns < 0) {
        return -EINVAL;
    }
    struct timespec ts;
    ts.tv_sec = (time_t)(t_ns / HAL_TIME_NS_PER_S);
    ts.tv_nsec = (long)(t_ns % HAL_TIME_NS_PER_S);
    for (;;) {
        const int err = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
        if (err == 0) {
            return 0;
        }
        if (err != EINTR) {
            return -err;
        }
        /* interrupted by a signal: sleep on to the same absolute deadline */
    }
}

static int64_t posix_now(void *ctx)
{
    (void)ctx;
    return hal_time_posix_now_ns();
}

static int posix_sleep_until(void *ctx, int64_t t_ns)
{
    (void)ctx;
    return hal_time_posix_sleep_until_ns(t_ns);
}

const hal_time_ops_t hal_time_posix_ops = {
    .now_ns = posix_now,
    .sleep_until_ns = posix_sleep_until,
};
