/* stride — real-time process set-up, deadline sleep, histograms, stop signals (Linux). */
#define _GNU_SOURCE
#include "rt.h"

#include <errno.h>
#include <sched.h>
#include <signal.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

int rt_setup(const rt_config_t *cfg, rt_status_t *st)
{
    if (cfg == NULL || st == NULL) return -EINVAL;
    if (cfg->prio < 0 || cfg->prio > 99 || cfg->cpu < -1) return -EINVAL;
    memset(st, 0, sizeof *st);

    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) st->mlock_err = errno;
    rt_prefault_stack(cfg->prefault_stack_bytes);

    if (cfg->cpu >= 0) {
        cpu_set_t set;
        CPU_ZERO(&set);
        CPU_SET((size_t)cfg->cpu, &set);
        if (sched_setaffinity(0, sizeof set, &set) != 0) st->affinity_err = errno;
    }
    if (cfg->prio > 0) {
        struct sched_param sp;
        memset(&sp, 0, sizeof sp);
        sp.sched_priority = cfg->prio;
        if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) st->fifo_err = errno;
    }
    return 0;
}

void rt_report(FILE *out, const rt_config_t *cfg, const rt_status_t *st)
{
    if (st->mlock_err)
        fprintf(out, "rt: mlockall refused (%s): running with pageable memory\n",
                strerror(st->mlock_err));
    if (st->affinity_err)
        fprintf(out, "rt: CPU affinity to cpu %d refused (%s): running unpinned\n", cfg->cpu,
                strerror(st->affinity_err));
    if (st->fifo_err)
        fprintf(out, "rt: SCHED_FIFO priority %d refused (%s): running without real-time priority\n",
                cfg->prio, strerror(st->fifo_err));
}

/* Read after the recursive call, so that the call is not a tail call (a tail call would reuse
 * one frame and touch only its 16 KiB). */
static volatile unsigned char rt_sink;

void rt_prefault_stack(size_t bytes)
{
    enum { CHUNK = 16384 };
    volatile unsigned char buf[CHUNK];
    size_t i;
    buf[0] = 1u;
    for (i = 4096u; i < sizeof buf; i += 4096u) buf[i] = (unsigned char)i;
    if (bytes > CHUNK) rt_prefault_stack(bytes - CHUNK);
    rt_sink = buf[0];
}

int64_t rt_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + (int64_t)ts.tv_nsec;
}

int rt_sleep_until_ns(int64_t t_ns)
{
    struct timespec ts;
    int r;
    if (t_ns < 0) t_ns = 0;
    ts.tv_sec = (time_t)(t_ns / 1000000000);
    ts.tv_nsec = (long)(t_ns % 1000000000);
    r = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
    if (r == EINTR) return -EINTR;
    return r == 0 ? 0 : -r;
}

/* ---- signals --------------------------------------------------------------------------------- */

static volatile sig_atomic_t rt_stop_sig;

static void rt_on_stop(int sig)
{
    rt_stop_sig = sig;
}

int rt_install_stop_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = rt_on_stop;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = 0; /* no SA_RESTART: a blocking wait returns EINTR and the loop sees the flag */
    if (sigaction(SIGINT, &sa, NULL) != 0) return -errno;
    if (sigaction(SIGTERM, &sa, NULL) != 0) return -errno;
    return 0;
}

int rt_stop_signal(void)
{
    return (int)rt_stop_sig;
}

/* ---- histograms ------------------------------------------------------------------------------ */

void rt_hist_init(rt_hist_t *h)
{
    memset(h, 0, sizeof *h);
    h->min_ns = INT64_MAX;
    h->max_ns = INT64_MIN;
}

static int64_t rt_bin_lower_ns(unsigned i)
{
    if (i < RT_HIST_FINE_BINS) return (int64_t)i * RT_HIST_FINE_NS;
    return (int64_t)RT_HIST_FINE_BINS * RT_HIST_FINE_NS +
           (int64_t)(i - RT_HIST_FINE_BINS) * RT_HIST_COARSE_NS;
}

void rt_hist_add(rt_hist_t *h, int64_t ns)
{
    const int64_t fine_top = (int64_t)RT_HIST_FINE_BINS * RT_HIST_FINE_NS;
    const int64_t top = fine_top + (int64_t)RT_HIST_COARSE_BINS * RT_HIST_COARSE_NS;
    h->n++;
    h->sum_ns += (double)ns;
    if (ns < h->min_ns) h->min_ns = ns;
    if (ns > h->max_ns) h->max_ns = ns;
    if (ns < 0) ns = 0;
    if (ns < fine_top) h->bin[ns / RT_HIST_FINE_NS]++;
    else if (ns < top) h->bin[RT_HIST_FINE_BINS + (unsigned)((ns - fine_top) / RT_HIST_COARSE_NS)]++;
    else h->overflow++;
}

int64_t rt_hist_quantile_ns(const rt_hist_t *h, double p)
{
    uint64_t want, acc = 0;
    unsigned i;
    if (h->n == 0) return 0;
    if (!(p > 0.0)) return h->min_ns;
    if (p >= 1.0) return h->max_ns;
    want = (uint64_t)(p * (double)h->n);
    if (want < 1u) want = 1u;
    for (i = 0; i < RT_HIST_BINS; i++) {
        acc += h->bin[i];
        if (acc >= want) {
            int64_t upper = (i + 1u < RT_HIST_BINS) ? rt_bin_lower_ns(i + 1u)
                                                     : rt_bin_lower_ns(i) + RT_HIST_COARSE_NS;
            return upper < h->max_ns ? upper : h->max_ns;
        }
    }
    return h->max_ns;
}

double rt_hist_mean_ns(const rt_hist_t *h)
{
    return h->n ? h->sum_ns / (double)h->n : 0.0;
}

void rt_hist_print(FILE *out, const char *name, const rt_hist_t *h)
{
    if (h->n == 0) {
        fprintf(out, "%s: no samples\n", name);
        return;
    }
    fprintf(out, "%s: n %llu  min %.1f  p50 %.1f  p99 %.1f  p99.9 %.1f  max %.1f  mean %.2f us\n",
            name, (unsigned long long)h->n, (double)h->min_ns / 1e3,
            (double)rt_hist_quantile_ns(h, 0.5) / 1e3, (double)rt_hist_quantile_ns(h, 0.99) / 1e3,
            (double)rt_hist_quantile_ns(h, 0.999) / 1e3, (double)h->max_ns / 1e3,
            rt_hist_mean_ns(h) / 1e3);
}

void rt_hist_json(FILE *out, const rt_hist_t *h)
{
    unsigned i;
    int first = 1;
    fprintf(out,
            "{\"n\":%llu,\"min_ns\":%lld,\"p50_ns\":%lld,\"p99_ns\":%lld,\"p999_ns\":%lld,"
            "\"max_ns\":%lld,\"mean_ns\":%.1f,\"overflow\":%llu,\"bins\":[",
            (unsigned long long)h->n, (long long)(h->n ? h->min_ns : 0),
            (long long)rt_hist_quantile_ns(h, 0.5), (long long)rt_hist_quantile_ns(h, 0.99),
            (long long)rt_hist_quantile_ns(h, 0.999), (long long)(h->n ? h->max_ns : 0),
            rt_hist_mean_ns(h), (unsigned long long)h->overflow);
    for (i = 0; i < RT_HIST_BINS; i++) {
        if (h->bin[i] == 0) continue;
        fprintf(out, "%s[%lld,%llu]", first ? "" : ",", (long long)rt_bin_lower_ns(i),
                (unsigned long long)h->bin[i]);
        first = 0;
    }
    fprintf(out, "]}");
}
