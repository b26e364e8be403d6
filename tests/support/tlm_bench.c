/* stride — the loop with and without the telemetry publisher (tlm_bench.h). */
#define _GNU_SOURCE
#include "tlm_bench.h"

#include <errno.h>
#include <math.h>
#include <string.h>

static void run_segment(int64_t period_ns, uint64_t n, uint64_t *k, tlm_t *tlm,
                        tlm_bench_tick_fn tick, void *ctx, tlm_bench_side_t *side)
{
    int64_t t_next = rt_now_ns() + period_ns;
    for (uint64_t i = 0; i < n; i++) {
        while (rt_sleep_until_ns(t_next) == -EINTR) {
        }
        int64_t wake = rt_now_ns();
        tick(ctx, *k, tlm);
        int64_t end = rt_now_ns();
        rt_hist_add(&side->latency, wake - t_next);
        rt_hist_add(&side->compute, end - wake);
        if (end > t_next + period_ns)
            side->overruns++;
        side->ticks++;
        (*k)++;
        t_next += period_ns;
    }
}

int tlm_bench_run(const tlm_bench_config_t *cfg, tlm_t *tlm, tlm_bench_tick_fn tick, void *ctx,
                  tlm_bench_side_t *without, tlm_bench_side_t *with)
{
    if (cfg == NULL || tlm == NULL || tick == NULL || without == NULL || with == NULL ||
        !isfinite(cfg->rate_hz) || cfg->rate_hz <= 0.0 || !isfinite(cfg->seconds) ||
        cfg->seconds <= 0.0)
        return -EINVAL;
    unsigned segs = cfg->segments ? cfg->segments : 4u;
    if (segs < 2u || segs % 2u != 0u)
        return -EINVAL;
    memset(without, 0, sizeof *without);
    memset(with, 0, sizeof *with);
    rt_hist_init(&without->latency);
    rt_hist_init(&without->compute);
    rt_hist_init(&with->latency);
    rt_hist_init(&with->compute);
    const int64_t period_ns = (int64_t)llround(1e9 / cfg->rate_hz);
    const uint64_t n = (uint64_t)llround(cfg->seconds * cfg->rate_hz / segs) + 1u;
    uint64_t k = 0;
    for (unsigned s = 0; s < segs; s++) {
        if (s % 2u == 0u) {
            run_segment(period_ns, n, &k, NULL, tick, ctx, without);
            continue;
        }
        tlm_config_t tc;
        tlm_default_config(&tc, cfg->rate_hz);
        tc.url = cfg->url;
        tc.loop_cpu = cfg->loop_cpu;
        int err = tlm_open(tlm, &tc);
        if (err == 0)
            err = tlm_start(tlm);
        if (err) {
            tlm_close(tlm);
            return err;
        }
        run_segment(period_ns, n, &k, tlm, tick, ctx, with);
        tlm_close(tlm);
        tlm_stats_t st;
        tlm_get_stats(tlm, &st);
        with->tlm.put += st.put;
        with->tlm.dropped += st.dropped;
        with->tlm.encode_errors += st.encode_errors;
        with->tlm.published += st.published;
        with->tlm.publish_errors += st.publish_errors;
    }
    return 0;
}

static void side_line(FILE *out, const char *name, const tlm_bench_side_t *s)
{
    fprintf(out, "  %-18s %7llu ticks  latency p50 %7.1f  p99 %7.1f  p99.9 %7.1f  max %8.1f us"
                 "   compute p50 %6.1f  p99 %6.1f  max %7.1f us   overruns %llu\n",
            name, (unsigned long long)s->ticks, 1e-3 * (double)rt_hist_quantile_ns(&s->latency, 0.5),
            1e-3 * (double)rt_hist_quantile_ns(&s->latency, 0.99),
            1e-3 * (double)rt_hist_quantile_ns(&s->latency, 0.999), 1e-3 * (double)s->latency.max_ns,
            1e-3 * (double)rt_hist_quantile_ns(&s->compute, 0.5),
            1e-3 * (double)rt_hist_quantile_ns(&s->compute, 0.99), 1e-3 * (double)s->compute.max_ns,
            (unsigned long long)s->overruns);
}

static double ratio(int64_t a, int64_t b)
{
    return b > 0 ? (double)a / (double)b : 0.0;
}

void tlm_bench_report(FILE *out, const tlm_bench_side_t *without, const tlm_bench_side_t *with)
{
    side_line(out, "without telemetry", without);
    side_line(out, "with telemetry", with);
    fprintf(out, "  telemetry side: %llu records put, %llu published, %llu dropped (ring full), "
                 "%llu publish errors\n",
            (unsigned long long)with->tlm.put, (unsigned long long)with->tlm.published,
            (unsigned long long)with->tlm.dropped, (unsigned long long)with->tlm.publish_errors);
    fprintf(out, "  with / without: latency p50 %.2f, p99 %.2f; compute p50 %.2f, p99 %.2f\n",
            ratio(rt_hist_quantile_ns(&with->latency, 0.5), rt_hist_quantile_ns(&without->latency, 0.5)),
            ratio(rt_hist_quantile_ns(&with->latency, 0.99), rt_hist_quantile_ns(&without->latency, 0.99)),
            ratio(rt_hist_quantile_ns(&with->compute, 0.5), rt_hist_quantile_ns(&without->compute, 0.5)),
            ratio(rt_hist_quantile_ns(&with->compute, 0.99), rt_hist_quantile_ns(&without->compute, 0.99)));
}
