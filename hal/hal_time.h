/* stride HAL — the time contract.
 *
 * A clock is a const table of operations plus a backend context, like a CAN bus (hal_can.h).
 * The portable core never reads a clock: time comes in as an argument; walkctl and walksim read
 * it through this table. The POSIX backend (hal_time_posix.c) reads CLOCK_MONOTONIC and sleeps
 * with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME), which is what a periodic real-time
 * loop needs: absolute deadlines do not drift with the loop's own compute time.
 *
 * Times are int64_t nanoseconds on the monotonic clock (about 292 years of range).
 */
#ifndef STRIDE_HAL_TIME_H
#define STRIDE_HAL_TIME_H

#include <stdint.h>

typedef struct hal_time_ops {
    /* Now, ns. RT-safe (a vDSO read on Linux, no syscall in the common case). Never fails. */
    int64_t (*now_ns)(void *ctx);
    /* Sleep until the clock reads t_ns or later; returns at once when t_ns has passed. A signal
     * does not end the sleep early (the sleep is resumed to the same deadline). RT-safe.
     * Returns 0, or -EINVAL for t_ns < 0 (or another -errno from the clock). */
    int (*sleep_until_ns)(void *ctx, int64_t t_ns);
} hal_time_ops_t;

/* A clock handle: the backend's ops and its context. */
typedef struct {
    const hal_time_ops_t *ops;
    void *ctx;
} hal_time_t;

#define HAL_TIME_NS_PER_S 1000000000LL

/* The POSIX backend: CLOCK_MONOTONIC. Its context is unused (pass NULL). */
extern const hal_time_ops_t hal_time_posix_ops;

/* The same two operations as plain functions. */
int64_t hal_time_posix_now_ns(void);
int hal_time_posix_sleep_until_ns(int64_t t_ns);

#endif /* STRIDE_HAL_TIME_H */
