/* stride HAL — SocketCAN backend (hal_socketcan.h). */
#define _GNU_SOURCE /* ppoll */
#include "hal_socketcan.h"

#include <errno.h>
#include <net/if.h>
#include <poll.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <time.h>
#include <unistd.h>

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>

#include "hal_time.h"

#ifndef SO_RXQ_OVFL
#define SO_RXQ_OVFL 40
#endif

/* The error classes we ask the kernel for. Bus errors (CAN_ERR_BUSERROR, PROT, ACK) can flood
 * a loop at line rate and are left out; the controller state changes are what matters. */
#define SOCKETCAN_ERR_MASK (CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED)

uint32_t hal_socketcan_map_error(uint32_t can_id, const uint8_t data[8])
{
    uint32_t bits = 0u;
    const uint32_t cls = can_id & CAN_ERR_MASK;
    if ((cls & CAN_ERR_BUSOFF) != 0u) {
        bits |= HAL_CAN_ERR_BUSOFF;
    }
    if ((cls & CAN_ERR_RESTARTED) != 0u) {
        bits |= HAL_CAN_ERR_RESTARTED;
    }
    if ((cls & CAN_ERR_TX_TIMEOUT) != 0u) {
        bits |= HAL_CAN_ERR_TX_TIMEOUT;
    }
    if ((cls & CAN_ERR_CRTL) != 0u) {
        const uint8_t c = data != NULL ? data[1] : 0u;
        if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0u) {
            bits |= HAL_CAN_ERR_PASSIVE;
        }
        if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0u) {
            bits |= HAL_CAN_ERR_WARNING;
        }
        if ((c & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0u || c == CAN_ERR_CRTL_UNSPEC) {
            bits |= HAL_CAN_ERR_CTRL;
        }
        if ((c & ~(unsigned)(CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING |
                             CAN_ERR_CRTL_TX_WARNING | CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW)) != 0u) {
            bits |= HAL_CAN_ERR_OTHER; /* e.g. back to error active */
        }
    }
    if ((cls & ~(uint32_t)(CAN_ERR_BUSOFF | CAN_ERR_RESTARTED | CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL)) != 0u ||
        bits == 0u) {
        bits |= HAL_CAN_ERR_OTHER;
    }
    return bits;
}

static int set_opt(int fd, int level, int name, const void *val, socklen_t len)
{
    return setsockopt(fd, level, name, val, len) == 0 ? 0 : -errno;
}

static int socketcan_open(void *vctx, const hal_can_config_t *cfg)
{
    hal_socketcan_t *ctx = vctx;
    if (ctx == NULL || hal_can_config_check(cfg) != 0 || cfg->ifname == NULL) {
        return -EINVAL;
    }
    const size_t nlen = strlen(cfg->ifname);
    if (nlen == 0u || nlen >= HAL_SOCKETCAN_IFNAME_MAX || nlen >= IFNAMSIZ) {
        return -EINVAL;
    }
    if (ctx->is_open) {
        return -EBUSY;
    }
    const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        return -errno;
    }
    int err = 0;
    struct ifreq ifr;
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, cfg->ifname, nlen);
    if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
        err = errno == ENODEV ? -ENODEV : -errno;
        goto fail;
    }
    /* Filters: exactly the listed 11-bit data frames (EFF and RTR flags in the mask). */
    if (cfg->n_rx_ids > 0u) {
        struct can_filter flt[HAL_CAN_MAX_FILTERS];
        for (size_t i = 0; i < cfg->n_rx_ids; i++) {
            flt[i].can_id = cfg->rx_ids[i];
            flt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
        }
        err = set_opt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, flt, (socklen_t)(cfg->n_rx_ids * sizeof flt[0]));
        if (err) {
            goto fail;
        }
    }
    const can_err_mask_t emask = SOCKETCAN_ERR_MASK;
    const int off = 0, on = 1;
    if ((err = set_opt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &emask, sizeof emask)) != 0 ||
        (err = set_opt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &off, sizeof off)) != 0 ||
        (err = set_opt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &on, sizeof on)) != 0 ||
        (err = set_opt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on)) != 0) {
        goto fail;
    }
    struct sockaddr_can addr;
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (const struct sockaddr *)&addr, sizeof addr) != 0) {
        err = -errno; /* -ENODEV for an interface that is not CAN */
        goto fail;
    }
    memset(ctx, 0, sizeof *ctx);
    ctx->fd = fd;
    ctx->ifindex = ifr.ifr_ifindex;
    memcpy(ctx->ifname, cfg->ifname, nlen + 1u);
    ctx->is_open = 1;
    return 0;
fail:
    (void)close(fd);
    return err;
}

static int socketcan_send(void *vctx, const hal_can_frame_t *f)
{
    hal_socketcan_t *ctx = vctx;
    if (ctx == NULL) {
        return -EINVAL;
    }
    const int err = hal_can_send_check(ctx->is_open, &ctx->stats, f);
    if (err != 0) {
        return err;
    }
    struct can_frame cf;
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id;
    if ((f->flags & HAL_CAN_FLAG_EXT) != 0u) {
        cf.can_id |= CAN_EFF_FLAG;
    }
    if ((f->flags & HAL_CAN_FLAG_RTR) != 0u) {
        cf.can_id |= CAN_RTR_FLAG;
    }
    cf.len = f->len;
    memcpy(cf.data, f->data, f->len);
    for (;;) {
        const ssize_t n = send(ctx->fd, &cf, sizeof cf, MSG_DONTWAIT);
        if (n == (ssize_t)sizeof cf) {
            ctx->stats.tx_frames++;
            return 0;
        }
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n < 0 && (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK)) {
            ctx->stats.tx_busy++;
            return -EAGAIN;
        }
        ctx->stats.tx_errors++;
        return -EIO;
    }
}

/* ppoll on fds until readable or the deadline (absolute, monotonic ns; < 0 for none).
 * Returns > 0 readable, 0 timeout, -errno. */
static int wait_fds(struct pollfd *pfd, nfds_t n, int64_t deadline_ns)
{
    struct timespec ts, *tsp = NULL;
    if (deadline_ns >= 0) {
        int64_t left = deadline_ns - hal_time_posix_now_ns();
        if (left < 0) {
            left = 0;
        }
        ts.tv_sec = (time_t)(left / HAL_TIME_NS_PER_S);
        ts.tv_nsec = (long)(left % HAL_TIME_NS_PER_S);
        tsp = &ts;
    }
    const int r = ppoll(pfd, n, tsp, NULL);
    return r < 0 ? -errno : r;
}

static int socketcan_recv(void *vctx, hal_can_frame_t *f, int64_t timeout_ns)
{
    hal_socketcan_t *ctx = vctx;
    if (ctx == NULL || f == NULL) {
        return -EINVAL;
    }
    if (!ctx->is_open) {
        return HAL_CAN_ENOTOPEN;
    }
    const int64_t deadline = timeout_ns > 0 ? hal_time_posix_now_ns() + timeout_ns : -1;
    for (;;) {
        struct can_frame cf;
        struct iovec iov = {&cf, sizeof cf};
        union {
            char buf[CMSG_SPACE(sizeof(uint32_t))];
            struct cmsghdr align;
        } ctrl;
        struct msghdr msg;
        memset(&msg, 0, sizeof msg);
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = ctrl.buf;
        msg.msg_controllen = sizeof ctrl.buf;
        const ssize_t n = recvmsg(ctx->fd, &msg, MSG_DONTWAIT);
        if (n < 0) {
            if (errno == EINTR) {
                continue;
            }
            if (errno != EAGAIN && errno != EWOULDBLOCK) {
                ctx->stats.rx_errors++;
                return -EIO;
            }
            if (timeout_ns == 0) {
                return 0;
            }
            struct pollfd pfd = {ctx->fd, POLLIN, 0};
            const int r = wait_fds(&pfd, 1, deadline);
            if (r < 0) {
                return r; /* -EINTR: a signal; the caller looks at its flags */
            }
            if (r == 0) {
                return 0;
            }
            continue;
        }
        for (struct cmsghdr *c = CMSG_FIRSTHDR(&msg); c != NULL; c = CMSG_NXTHDR(&msg, c)) {
            if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
                uint32_t drops;
                memcpy(&drops, CMSG_DATA(c), sizeof drops);
                ctx->stats.rx_dropped += (uint32_t)(drops - ctx->ovfl_seen);
                ctx->ovfl_seen = drops;
            }
        }
        if (n != (ssize_t)sizeof cf || (msg.msg_flags & MSG_TRUNC) != 0 || cf.len > CAN_MAX_DLEN) {
            ctx->stats.rx_errors++;
            continue; /* skip it; the deadline still bounds the wait */
        }
        memset(f, 0, sizeof *f);
        if ((cf.can_id & CAN_ERR_FLAG) != 0u) {
            f->flags = HAL_CAN_FLAG_ERR;
            f->id = hal_socketcan_map_error(cf.can_id, cf.data);
            f->len = (uint8_t)HAL_CAN_MAX_DLEN;
            memcpy(f->data, cf.data, HAL_CAN_MAX_DLEN);
            hal_can_stats_count_error(&ctx->stats, f->id);
            return 1;
        }
        if ((cf.can_id & CAN_EFF_FLAG) != 0u) {
            f->flags |= HAL_CAN_FLAG_EXT;
            f->id = cf.can_id & CAN_EFF_MASK;
        } else {
            f->id = cf.can_id & CAN_SFF_MASK;
        }
        if ((cf.can_id & CAN_RTR_FLAG) != 0u) {
            f->flags |= HAL_CAN_FLAG_RTR;
        }
        f->len = cf.len;
        memcpy(f->data, cf.data, cf.len);
        ctx->stats.rx_frames++;
        return 1;
    }
}

static int socketcan_stats(void *vctx, hal_can_stats_t *out)
{
    const hal_socketcan_t *ctx = vctx;
    if (ctx == NULL || out == NULL) {
        return -EINVAL;
    }
    *out = ctx->stats;
    return 0;
}

static void socketcan_close(void *vctx)
{
    hal_socketcan_t *ctx = vctx;
    if (ctx == NULL || !ctx->is_open) {
        return;
    }
    (void)close(ctx->fd);
    ctx->fd = -1;
    ctx->is_open = 0;
}

const hal_can_ops_t hal_socketcan_ops = {
    .open = socketcan_open,
    .send = socketcan_send,
    .recv = socketcan_recv,
    .stats = socketcan_stats,
    .close = socketcan_close,
};

int hal_socketcan_fd(const hal_socketcan_t *ctx)
{
    return ctx != NULL && ctx->is_open ? ctx->fd : -1;
}

int hal_socketcan_wait(hal_socketcan_t *const *buses, size_t n, int64_t timeout_ns, uint32_t *ready)
{
    if (buses == NULL || ready == NULL || n == 0u || n > HAL_SOCKETCAN_MAX_WAIT) {
        return -EINVAL;
    }
    struct pollfd pfd[HAL_SOCKETCAN_MAX_WAIT];
    for (size_t i = 0; i < n; i++) {
        if (buses[i] == NULL || !buses[i]->is_open) {
            return -EINVAL;
        }
        pfd[i].fd = buses[i]->fd;
        pfd[i].events = POLLIN;
        pfd[i].revents = 0;
    }
    *ready = 0u;
    const int64_t deadline = timeout_ns >= 0 ? hal_time_posix_now_ns() + timeout_ns : -1;
    const int r = wait_fds(pfd, (nfds_t)n, deadline);
    if (r <= 0) {
        return r;
    }
    int count = 0;
    for (size_t i = 0; i < n; i++) {
        if ((pfd[i].revents & (POLLIN | POLLERR)) != 0) {
            *ready |= 1u << i;
            count++;
        }
    }
    return count;
}
