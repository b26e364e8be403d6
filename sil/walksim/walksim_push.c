/* walksim --push: the command schedule's parser (walksim_push.h). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "walksim_push.h"

/* One line (NUL-terminated, comment not yet cut): 1 a command in *p, 0 blank, -EINVAL bad. */
static int parse_line(char *buf, walksim_push_t *p)
{
    char kind[16], extra[2];
    char *h = strchr(buf, '#');
    if (h) *h = '\0';
    if (sscanf(buf, " %15s", kind) != 1) return 0;
    memset(p, 0, sizeof *p);
    int n = sscanf(buf, " %lf %15s %lf %lf %lf %1s", &p->t_s, kind, &p->cmd.length_m, &p->cmd.lateral_m,
                   &p->cmd.turn_rad, extra);
    if (n == 2 && !strcmp(kind, "stop")) {
        p->stop = 1;
        memset(&p->cmd, 0, sizeof p->cmd);
    } else if (!(n == 5 && !strcmp(kind, "step"))) {
        return -EINVAL;
    }
    if (!isfinite(p->t_s) || p->t_s < 0.0 || !isfinite(p->cmd.length_m) || !isfinite(p->cmd.lateral_m) ||
        !isfinite(p->cmd.turn_rad))
        return -EINVAL;
    return 1;
}

int walksim_push_parse(const char *text, size_t len, walksim_push_t *out, unsigned cap,
                       unsigned *n_out, unsigned *line)
{
    static walksim_push_t tmp[WALKSIM_MAX_PUSH];
    walksim_push_t *dst = tmp;
    char buf[WALKSIM_PUSH_LINE_MAX + 1u];
    unsigned n = 0, ln = 0;
    size_t i = 0;
    if (cap > WALKSIM_MAX_PUSH) cap = WALKSIM_MAX_PUSH;
    if (memchr(text, '\0', len) != NULL) {
        const char *z = memchr(text, '\0', len);
        for (const char *c = text; c < z; c++) ln += *c == '\n';
        *line = ln + 1u;
        return -EINVAL;
    }
    while (i < len) {
        const char *nl = memchr(text + i, '\n', len - i);
        size_t end = nl ? (size_t)(nl - text) : len;
        walksim_push_t p;
        ln++;
        if (end - i > WALKSIM_PUSH_LINE_MAX) {
            *line = ln;
            return -EINVAL;
        }
        memcpy(buf, text + i, end - i);
        buf[end - i] = '\0';
        i = nl ? end + 1u : len;
        int r = parse_line(buf, &p);
        if (r == 0) continue;
        if (r < 0 || (n && (p.t_s < dst[n - 1u].t_s || dst[n - 1u].stop))) {
            *line = ln;
            return -EINVAL;
        }
        if (n == cap) {
            *line = ln;
            return -ENOSPC;
        }
        dst[n++] = p;
    }
    memcpy(out, dst, n * sizeof out[0]);
    *n_out = n;
    return 0;
}

int walksim_push_load(const char *path, walksim_push_t *out, unsigned cap, unsigned *n_out, char *msg,
                      size_t msg_cap)
{
    static char text[WALKSIM_PUSH_FILE_MAX];
    unsigned line = 0;
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(msg, msg_cap, "cannot open %s: %s", path, strerror(errno));
        return -ENOENT;
    }
    size_t len = fread(text, 1, sizeof text, f);
    int rerr = ferror(f);
    fclose(f);
    if (rerr || len == sizeof text) {
        snprintf(msg, msg_cap, "%s: %s", path, rerr ? "read error" : "too long (64 KiB at most)");
        return rerr ? -EIO : -EFBIG;
    }
    int err = walksim_push_parse(text, len, out, cap, n_out, &line);
    if (err == -ENOSPC)
        snprintf(msg, msg_cap, "%s line %u: more than %u commands", path, line, cap);
    else if (err)
        snprintf(msg, msg_cap, "%s line %u: want 'T step LENGTH_M LATERAL_M TURN_RAD' or 'T stop', "
                 "T >= 0 not decreasing, nothing after the stop, at most %u bytes a line", path, line,
                 WALKSIM_PUSH_LINE_MAX);
    return err;
}
