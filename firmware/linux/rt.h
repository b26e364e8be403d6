/* stride — the real-time process around the controller tick (Linux).
 *
 * Start-up (not RT-safe, call before the loop): lock memory, prefault the stack, pin to a CPU,
 * switch to SCHED_FIFO. Each step that lacks the privilege is reported in rt_status_t and the
 * process runs on without it: the caller says so once.
 *
 * In the loop (RT-safe: no allocation, no I/O, no blocking call except the sleep itself):
 * monotonic time in nanoseconds, an absolute-deadline sleep, fixed-size latency histograms and
 * a stop flag set by SIGINT / SIGTERM.
 */
#ifndef STRIDE_RT_H
#define STRIDE_RT_H

#include <stdint.h>
#include <stdio.h>
#include <stddef.h>

typedef struct {
    int prio;                   /* SCHED_FIFO priority 1..99; 0 leaves the scheduler alone */
    int cpu;                    /* CPU to pin the process to; -1 for no affinity */
    size_t prefault_stack_bytes; /* stack touched once so the loop never page-faults on it */
} rt_config_t;

/* What start-up managed. Each *_err is 0 on success (or when not asked for), else an errno. */
typedef struct {
    int mlock_err;
    int fifo_err;
    int affinity_err;
} rt_status_t;

/* Lock memory (mlockall MCL_CURRENT | MCL_FUTURE), prefault the stack, set the CPU affinity and
 * SCHED_FIFO as configured. Never fails as a whole: every refused step is recorded in *st.
 * Returns -EINVAL for a bad configuration (prio outside 0..99, cpu < -1), else 0. Not RT-safe. */
int rt_setup(const rt_config_t *cfg, rt_status_t *st);

/* Write the refused steps of *st as one line each ("rt: SCHED_FIFO refused (...): running
 * without real-time priority"). Prints nothing when everything succeeded. Not RT-safe. */
void rt_report(FILE *out, const rt_config_t *cfg, const rt_status_t *st);

/* Touch `bytes` of stack below the caller's frame. Not RT-safe (it is what makes the loop so). */
void rt_prefault_stack(size_t bytes);

/* CLOCK_MONOTONIC in nanoseconds. RT-safe. */
int64_t rt_now_ns(void);

/* Sleep until the absolute CLOCK_MONOTONIC time t_ns (clock_nanosleep, TIMER_ABSTIME).
 * Returns 0 when the deadline has passed, or -EINTR when a signal cut the sleep short (the caller
 * checks its stop flag and sleeps again). RT-safe. */
int rt_sleep_until_ns(int64_t t_ns);

/* ---- stop signals ------------------------------------------------------------------------- */

/* Install handlers for SIGINT and SIGTERM that only set a flag. Not RT-safe. 0 or -errno. */
int rt_install_stop_signals(void);

/* Non-zero once SIGINT or SIGTERM arrived; the signal number. RT-safe. */
int rt_stop_signal(void);

/* ---- latency histograms ------------------------------------------------------------------- */

/* Fixed bins: 100 ns wide from 0 to 100 us, then 10 us wide up to 10 ms, then one overflow bin.
 * Negative samples count in bin 0. */
#define RT_HIST_FINE_NS 100
#define RT_HIST_FINE_BINS 1000u
#define RT_HIST_COARSE_NS 10000
#define RT_HIST_COARSE_BINS 990u
#define RT_HIST_BINS (RT_HIST_FINE_BINS + RT_HIST_COARSE_BINS)

typedef struct {
    uint64_t bin[RT_HIST_BINS];
    uint64_t overflow;  /* samples at or above 10 ms */
    uint64_t n;
    int64_t min_ns, max_ns;
    double sum_ns;
} rt_hist_t;

void rt_hist_init(rt_hist_t *h);

/* Count one sample. RT-safe, O(1). */
void rt_hist_add(rt_hist_t *h, int64_t ns);

/* The p-quantile (0 <= p <= 1) as the upper edge of the bin that holds it, clamped to max_ns;
 * 0 for an empty histogram. Not meant for the loop (O(bins)). */
int64_t rt_hist_quantile_ns(const rt_hist_t *h, double p);

/* Mean in ns (0 when empty). */
double rt_hist_mean_ns(const rt_hist_t *h);

/* One line: "name: n N  min X  p50 X  p99 X  p99.9 X  max X us". Not RT-safe. */
void rt_hist_print(FILE *out, const char *name, const rt_hist_t *h);

/* A JSON object {"n":..,"min_ns":..,"p50_ns":..,"p99_ns":..,"p999_ns":..,"max_ns":..,
 * "mean_ns":..,"overflow":..,"bins":[[lower_edge_ns,count],...]} with the non-empty bins only. */
void rt_hist_json(FILE *out, const rt_hist_t *h);

#endif /* STRIDE_RT_H */
