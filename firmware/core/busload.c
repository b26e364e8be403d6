/* stride — worst-case CAN bus load (see busload.h). */
#include "busload.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "hal_can.h"

int busload_layout_init(busload_layout_t *l, uint32_t n_buses)
{
    if (l == NULL || n_buses < 1u || n_buses > STRIDE_MAX_BUSES) {
        return -EINVAL;
    }
    memset(l, 0, sizeof *l);
    l->n_buses = n_buses;
    return 0;
}

int busload_add_stream(busload_layout_t *l, uint32_t bus, uint8_t data_bytes, int per_joint,
                       uint16_t period_ticks)
{
    if (l == NULL || bus >= l->n_buses || l->n_buses > STRIDE_MAX_BUSES ||
        data_bytes > HAL_CAN_MAX_DLEN || period_ticks == 0u) {
        return -EINVAL;
    }
    busload_bus_t *b = &l->bus[bus];
    if (b->n_streams >= BUSLOAD_MAX_STREAMS) {
        return -ENOSPC;
    }
    busload_stream_t *s = &b->stream[b->n_streams++];
    s->data_bytes = data_bytes;
    s->per_joint = per_joint ? 1u : 0u;
    s->period_ticks = period_ticks;
    return 0;
}

int busload_layout_from_robot(const robot_t *robot, busload_layout_t *out)
{
    if (robot == NULL || out == NULL) {
        return -EINVAL;
    }
    const robot_imu_t *imu = &robot->imu;
    if (imu->period_ticks == 0u || imu->period_ticks > 0xFFFFu ||
        imu->quat_bus >= STRIDE_MAX_BUSES || imu->rate_bus >= STRIDE_MAX_BUSES) {
        return -EINVAL;
    }
    uint32_t n_buses = (uint32_t)(imu->quat_bus > imu->rate_bus ? imu->quat_bus : imu->rate_bus) + 1u;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        const uint32_t b = robot->joint[j].drive.bus;
        if (b >= STRIDE_MAX_BUSES) {
            return -EINVAL;
        }
        if (b + 1u > n_buses) {
            n_buses = b + 1u;
        }
    }
    busload_layout_t l;
    int err = busload_layout_init(&l, n_buses);
    if (err) {
        return err;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        l.bus[robot->joint[j].drive.bus].n_joints++;
    }
    for (uint32_t b = 0; b < n_buses; b++) {
        if (l.bus[b].n_joints > 0u) {
            err = busload_add_stream(&l, b, (uint8_t)BUSLOAD_CMD_BYTES, 1, 1u);
            if (!err) {
                err = busload_add_stream(&l, b, (uint8_t)BUSLOAD_REPLY_BYTES, 1, 1u);
            }
            if (err) {
                return err;
            }
        }
    }
    const uint16_t period = (uint16_t)imu->period_ticks;
    err = busload_add_stream(&l, imu->quat_bus, 8u, 0, period);
    if (!err) {
        err = busload_add_stream(&l, imu->rate_bus, 6u, 0, period);
    }
    if (err) {
        return err;
    }
    *out = l;
    return 0;
}

int busload_compute(const busload_layout_t *l, double rate_hz, uint32_t bitrate_bps,
                    busload_result_t *res)
{
    if (l == NULL || res == NULL || !isfinite(rate_hz) || !(rate_hz > 0.0) || bitrate_bps == 0u ||
        l->n_buses < 1u || l->n_buses > STRIDE_MAX_BUSES) {
        return -EINVAL;
    }
    for (uint32_t b = 0; b < l->n_buses; b++) {
        const busload_bus_t *bus = &l->bus[b];
        if (bus->n_streams > BUSLOAD_MAX_STREAMS) {
            return -EINVAL;
        }
        for (uint32_t s = 0; s < bus->n_streams; s++) {
            if (bus->stream[s].period_ticks == 0u || bus->stream[s].data_bytes > HAL_CAN_MAX_DLEN) {
                return -EINVAL;
            }
        }
    }
    busload_result_t r;
    memset(&r, 0, sizeof r);
    r.rate_hz = rate_hz;
    r.bitrate_bps = bitrate_bps;
    r.n_buses = l->n_buses;
    const double budget = BUSLOAD_LIMIT * (double)bitrate_bps; /* bits per second allowed */
    int all_ok = 1;
    for (uint32_t b = 0; b < l->n_buses; b++) {
        const busload_bus_t *bus = &l->bus[b];
        double fixed = 0.0, per_joint = 0.0;
        for (uint32_t s = 0; s < bus->n_streams; s++) {
            const busload_stream_t *st = &bus->stream[s];
            const double bits = (double)HAL_CAN_FRAME_BITS_WORST(st->data_bytes) / (double)st->period_ticks;
            if (st->per_joint) {
                per_joint += bits;
            } else {
                fixed += bits;
            }
        }
        busload_bus_result_t *o = &r.bus[b];
        o->n_joints = bus->n_joints;
        o->joint_bits_per_tick = per_joint;
        o->bits_per_tick = fixed + per_joint * (double)bus->n_joints;
        o->load = o->bits_per_tick * rate_hz / (double)bitrate_bps;
        o->ok = o->load <= BUSLOAD_LIMIT + BUSLOAD_EPS;
        /* What fits: joints at this rate, and this layout's rate. */
        const double room = budget / rate_hz - fixed; /* bits per tick left for joints */
        if (per_joint > 0.0 && room > 0.0) {
            const double n = floor(room / per_joint + BUSLOAD_EPS);
            o->max_joints = n > 4294967295.0 ? 4294967295u : (uint32_t)n;
        } else {
            o->max_joints = 0u;
        }
        o->max_rate_hz = o->bits_per_tick > 0.0 ? budget / o->bits_per_tick : HUGE_VAL;
        if (!o->ok) {
            all_ok = 0;
        }
        if (b == 0u || o->load > r.max_load) {
            r.max_load = o->load;
            r.worst_bus = (int)b;
        }
    }
    *res = r;
    return all_ok ? 0 : -ERANGE;
}

/* ---- a tiny formatter (the core has no stdio) --------------------------------------------- */

typedef struct {
    char *buf;
    size_t cap;
    size_t len; /* characters wanted so far (may exceed cap - 1) */
} sbuf_t;

static void put_c(sbuf_t *s, char c)
{
    if (s->len + 1u < s->cap) {
        s->buf[s->len] = c;
        s->buf[s->len + 1u] = '\0';
    }
    s->len++;
}

static void put_s(sbuf_t *s, const char *str)
{
    while (*str != '\0') {
        put_c(s, *str++);
    }
}

static void put_u(sbuf_t *s, uint64_t v)
{
    char tmp[24];
    unsigned n = 0;
    do {
        tmp[n++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    while (n > 0u) {
        put_c(s, tmp[--n]);
    }
}

/* v >= 0 with `dec` decimals, rounded to nearest. */
static void put_fixed(sbuf_t *s, double v, unsigned dec)
{
    uint64_t scale = 1u;
    for (unsigned i = 0; i < dec; i++) {
        scale *= 10u;
    }
    if (!(v >= 0.0) || v > 1e15) {
        put_s(s, v > 1e15 ? "inf" : "?");
        return;
    }
    const uint64_t q = (uint64_t)floor(v * (double)scale + 0.5);
    put_u(s, q / scale);
    if (dec > 0u) {
        put_c(s, '.');
        uint64_t frac = q % scale;
        for (uint64_t d = scale / 10u; d > 0u; d /= 10u) {
            put_c(s, (char)('0' + (int)(frac / d)));
            frac %= d;
        }
    }
}

/* A rate: whole Hz when it is one, else one decimal. */
static void put_rate(sbuf_t *s, double hz)
{
    const double r = floor(hz + 0.5);
    put_fixed(s, hz, fabs(hz - r) < 1e-9 ? 0u : 1u);
    put_s(s, " Hz");
}

static void put_bitrate(sbuf_t *s, uint32_t bps)
{
    if (bps % 1000000u == 0u) {
        put_u(s, bps / 1000000u);
        put_s(s, " Mbit/s");
    } else if (bps % 1000u == 0u) {
        put_u(s, bps / 1000u);
        put_s(s, " kbit/s");
    } else {
        put_u(s, bps);
        put_s(s, " bit/s");
    }
}

static void put_joints(sbuf_t *s, uint64_t n)
{
    put_u(s, n);
    put_s(s, n == 1u ? " joint" : " joints");
}

int busload_message(const busload_result_t *res, uint32_t bus, char *buf, size_t cap)
{
    if (res == NULL || buf == NULL || bus >= res->n_buses || res->n_buses > STRIDE_MAX_BUSES) {
        return -EINVAL;
    }
    sbuf_t s = {buf, cap, 0u};
    if (cap > 0u) {
        buf[0] = '\0';
    }
    const busload_bus_result_t *o = &res->bus[bus];
    put_s(&s, "bus ");
    put_u(&s, bus);
    put_s(&s, ": ");
    put_joints(&s, o->n_joints);
    put_s(&s, " at ");
    put_rate(&s, res->rate_hz);
    put_s(&s, " = ");
    put_fixed(&s, 100.0 * o->load, 1u);
    put_s(&s, "% of ");
    put_bitrate(&s, res->bitrate_bps);
    if (o->ok) {
        put_s(&s, " (limit ");
        put_fixed(&s, 100.0 * BUSLOAD_LIMIT, 0u);
        put_s(&s, "%)");
    } else {
        put_s(&s, "; ");
        if (o->max_joints > 0u) {
            put_s(&s, "at most ");
            put_joints(&s, o->max_joints);
            put_s(&s, o->max_joints == 1u ? " fits at " : " fit at ");
        } else {
            put_s(&s, "no joint fits at ");
        }
        put_rate(&s, res->rate_hz);
        put_s(&s, ", or ");
        put_joints(&s, o->n_joints);
        put_s(&s, " at ");
        /* the highest whole rate that fits, rounded down */
        put_u(&s, (uint64_t)floor(o->max_rate_hz + BUSLOAD_EPS));
        put_s(&s, " Hz");
    }
    return (int)(s.len < cap ? s.len : (cap > 0u ? cap - 1u : 0u));
}
