/* stride simulator — CAN faults between the simulator and the controller (sim_canfault.h). */
#include "sim_canfault.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "servo.h"

#define SYNC_ID 0x080u

static int in_p(double p)
{
    return isfinite(p) && p >= 0.0 && p <= 1.0;
}

static uint64_t tick_at(double t_s, double period_s)
{
    double k = ceil(t_s / period_s - 1e-9);
    return k > 0.0 ? (uint64_t)k : 0u;
}

int sim_canfault_init(sim_canfault_t *cf, const sim_worldfile_t *wf, const robot_t *r, double period_s)
{
    if (!cf || !r || !isfinite(period_s) || !(period_s > 0.0)) return -EINVAL;
    if (wf) {
        for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
            const sim_can_err_t *e = &wf->can[b];
            if (!in_p(e->drop_p) || !in_p(e->reorder_p) || !in_p(e->corrupt_p) || !in_p(e->error_p) ||
                e->delay_ticks > 20u || !isfinite(e->busoff_t_s) || !isfinite(e->busoff_dur_s) ||
                e->busoff_dur_s < 0.0 || (e->busoff_dur_s > 0.0 && e->busoff_t_s < 0.0))
                return -EINVAL;
        }
    }
    memset(cf, 0, sizeof *cf);
    cf->r = r;
    if (!wf) return 0;
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        const sim_can_err_t *e = &wf->can[b];
        cf->e[b] = *e;
        cf->bus_on[b] = e->drop_p > 0.0 || e->reorder_p > 0.0 || e->corrupt_p > 0.0 || e->error_p > 0.0 ||
                        e->delay_ticks > 0u || e->busoff_dur_s > 0.0;
        if (e->busoff_dur_s > 0.0) {
            cf->busoff_from[b] = tick_at(e->busoff_t_s, period_s);
            cf->busoff_to[b] = tick_at(e->busoff_t_s + e->busoff_dur_s, period_s);
            if (cf->busoff_to[b] <= cf->busoff_from[b]) cf->busoff_to[b] = cf->busoff_from[b] + 1u;
        }
        cf->on |= cf->bus_on[b];
        sim_rng_seed(&cf->lane[SIM_CF_TO_CTRL][b].rng, wf->seed, 200u + b);
        sim_rng_seed(&cf->lane[SIM_CF_TO_SIM][b].rng, wf->seed, 220u + b);
    }
    return 0;
}

static int is_sync(const sim_frame_t *f)
{
    return f->bus == 0u && f->f.id == SYNC_ID && f->f.flags == 0u;
}

static int is_reply(const robot_t *r, unsigned bus, const hal_can_frame_t *f)
{
    if (f->len != SERVO_REPLY_LEN || f->flags != 0u) return 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; ++j)
        if (r->joint[j].drive.bus == bus && r->joint[j].drive.reply_id == f->id) return 1;
    return 0;
}

static void corrupt(sim_cf_lane_t *L, const robot_t *r, unsigned bus, hal_can_frame_t *f)
{
    uint64_t x = sim_rng_next(&L->rng);
    if ((x & 1u) != 0u) {
        if (is_reply(r, bus, f)) { /* another motor id: refused (-EBADMSG) */
            f->data[0] = (uint8_t)(f->data[0] ^ 0xFFu);
            return;
        }
        if (f->id == r->imu.quat_id && bus == r->imu.quat_bus && f->len == HAL_CAN_MAX_DLEN) {
            memset(f->data, 0, sizeof f->data); /* norm 0: refused (-ERANGE) */
            return;
        }
    }
    f->len = (uint8_t)(((unsigned)f->len + 1u + (unsigned)((x >> 1) % 8u)) % 9u); /* any other */
}

static int put(sim_frame_t *out, unsigned *k, unsigned max, const sim_frame_t *f, sim_cf_counts_t *c)
{
    if (*k >= max) {
        c->ring_full++;
        return -ENOSPC;
    }
    out[(*k)++] = *f;
    return 0;
}

static void put_err(sim_frame_t *out, unsigned *k, unsigned max, unsigned bus, uint32_t bits, sim_cf_counts_t *c)
{
    sim_frame_t e;
    memset(&e, 0, sizeof e);
    e.bus = (uint8_t)bus;
    e.f.id = bits;
    e.f.flags = HAL_CAN_FLAG_ERR;
    e.f.len = HAL_CAN_MAX_DLEN;
    if (put(out, k, max, &e, c) == 0) c->error_frames++;
}

unsigned sim_canfault_pass(sim_canfault_t *cf, sim_cf_dir_t dir, uint64_t tick, const sim_frame_t *in,
                           unsigned n, sim_frame_t *out, unsigned max)
{
    unsigned k = 0;
    if (!cf->on) {
        for (unsigned i = 0; i < n && k < max; ++i) out[k++] = in[i];
        return k;
    }
    for (unsigned b = 0; b < STRIDE_MAX_BUSES; ++b) {
        sim_cf_lane_t *L = &cf->lane[dir][b];
        const sim_can_err_t *e = &cf->e[b];
        if (!cf->bus_on[b]) {
            for (unsigned i = 0; i < n; ++i)
                if (in[i].bus == b && !is_sync(&in[i])) (void)put(out, &k, max, &in[i], &L->c);
            continue;
        }
        int off = e->busoff_dur_s > 0.0 && tick >= cf->busoff_from[b] && tick < cf->busoff_to[b];
        unsigned first = k;
        while (L->n > 0u && L->due[L->head] <= tick && (off || k < max)) {
            const sim_frame_t *g = &L->ring[L->head];
            if (off) L->c.busoff_lost++;
            else out[k++] = *g;
            L->head = (L->head + 1u) % SIM_CF_RING;
            L->n--;
        }
        for (unsigned i = 0; i < n; ++i) {
            if (in[i].bus != b || is_sync(&in[i])) continue;
            if (off) {
                L->c.busoff_lost++;
                continue;
            }
            if (sim_rng_chance(&L->rng, e->drop_p)) {
                L->c.dropped++;
                continue;
            }
            sim_frame_t g = in[i];
            if ((g.f.flags & HAL_CAN_FLAG_ERR) == 0u && sim_rng_chance(&L->rng, e->corrupt_p)) {
                corrupt(L, cf->r, b, &g.f);
                L->c.corrupted++;
            }
            if (e->delay_ticks > 0u) {
                if (L->n >= SIM_CF_RING) {
                    L->c.ring_full++;
                    continue;
                }
                unsigned slot = (L->head + L->n) % SIM_CF_RING;
                L->ring[slot] = g;
                L->due[slot] = tick + e->delay_ticks;
                L->n++;
                L->c.delayed++;
                continue;
            }
            (void)put(out, &k, max, &g, &L->c);
        }
        if (e->reorder_p > 0.0) {
            for (unsigned i = first; i + 1u < k; ++i) {
                if (!sim_rng_chance(&L->rng, e->reorder_p)) continue;
                sim_frame_t t = out[i];
                out[i] = out[i + 1u];
                out[i + 1u] = t;
                L->c.reordered++;
                i++;
            }
        }
        if (dir == SIM_CF_TO_CTRL) {
            if (e->busoff_dur_s > 0.0 && tick == cf->busoff_from[b])
                put_err(out, &k, max, b, HAL_CAN_ERR_BUSOFF, &L->c);
            if (e->busoff_dur_s > 0.0 && tick == cf->busoff_to[b])
                put_err(out, &k, max, b, HAL_CAN_ERR_RESTARTED, &L->c);
            if (off) L->c.busoff_ticks++;
            else if (sim_rng_chance(&L->rng, e->error_p))
                put_err(out, &k, max, b, HAL_CAN_ERR_WARNING, &L->c);
        }
    }
    for (unsigned i = 0; i < n; ++i) { /* buses beyond the table's, and the SYNC last */
        if (in[i].bus >= STRIDE_MAX_BUSES && k < max) out[k++] = in[i];
    }
    for (unsigned i = 0; i < n; ++i)
        if (is_sync(&in[i]) && k < max) out[k++] = in[i];
    return k;
}

void sim_canfault_counts(const sim_canfault_t *cf, unsigned b, sim_cf_counts_t *out)
{
    memset(out, 0, sizeof *out);
    if (b >= STRIDE_MAX_BUSES) return;
    for (unsigned d = 0; d < 2u; ++d) {
        const sim_cf_counts_t *c = &cf->lane[d][b].c;
        out->dropped += c->dropped;
        out->corrupted += c->corrupted;
        out->delayed += c->delayed;
        out->reordered += c->reordered;
        out->busoff_lost += c->busoff_lost;
        out->error_frames += c->error_frames;
        out->busoff_ticks += c->busoff_ticks;
        out->ring_full += c->ring_full;
    }
}
