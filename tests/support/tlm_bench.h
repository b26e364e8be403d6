/* stride — does publishing change the loop's timing? A periodic loop run with and without the
 * telemetry publisher, its wake-up latency and compute time compared.
 *
 * tlm_bench_run() runs `segments` segments of seconds / segments each on the calling thread
 * (set its priority and CPU first), alternating: without telemetry (tick(ctx, k, NULL)), then
 * with it (tlm opened on cfg->url and its publisher thread started before the segment, closed
 * after; tick(ctx, k, tlm) puts its records), and so on. Each tick waits with
 * clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) for its start, measures the wake-up latency
 * and the compute time of tick(), and counts overruns. Alternating segments spread a drifting
 * machine load over both sides. Not RT-safe itself (it opens LCM between segments).
 */
#ifndef STRIDE_TLM_BENCH_H
#define STRIDE_TLM_BENCH_H

#include <stdint.h>
#include <stdio.h>

#include "rt.h"
#include "tlm.h"

/* One tick of the loop under test; tlm is NULL in the segments without telemetry. */
typedef void (*tlm_bench_tick_fn)(void *ctx, uint64_t k, tlm_t *tlm);

typedef struct {
    double rate_hz;     /* loop rate, > 0 */
    double seconds;     /* total, both sides, > 0 */
    unsigned segments;  /* even, >= 2 (default 4 when 0) */
    const char *url;    /* LCM URL for the telemetry side (NULL: TLM_DEFAULT_URL) */
    int loop_cpu;       /* the loop's CPU (-1: not pinned), tlm_config_t.loop_cpu */
} tlm_bench_config_t;

typedef struct {
    rt_hist_t latency, compute;
    uint64_t ticks, overruns;
    tlm_stats_t tlm; /* summed over the telemetry segments (zero on the other side) */
} tlm_bench_side_t;

/* Returns 0, -EINVAL for a bad configuration, or tlm_open()'s error (nothing measured then).
 * tlm is the context to use for the telemetry side (large: the caller's static). */
int tlm_bench_run(const tlm_bench_config_t *cfg, tlm_t *tlm, tlm_bench_tick_fn tick, void *ctx,
                  tlm_bench_side_t *without, tlm_bench_side_t *with);

/* Print both sides (p50, p99, p99.9, max of latency and compute, overruns, records published
 * and dropped) and the with/without ratios of p50 and p99 latency and compute. */
void tlm_bench_report(FILE *out, const tlm_bench_side_t *without, const tlm_bench_side_t *with);

#endif /* STRIDE_TLM_BENCH_H */
