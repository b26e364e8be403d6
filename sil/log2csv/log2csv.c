/* log2csv — turn an LCM event log of stride's types into CSV.
 *
 *   build/log2csv LOG [--out DIR] [--channel NAME] [--list]
 *
 * Every event is decoded by its type fingerprint (the first 8 bytes of the message) with the
 * generated decoder of the lcmtypes/ definitions. One CSV file per channel, DIR/CHANNEL.csv (DIR default:
 * the current directory), or with --channel only that channel (to stdout when --out is not
 * given). Each file has a header row: log_utime (the log's receive time, us since the epoch),
 * then the message's fields in declaration order, arrays flattened as name_i (and name_i_j).
 * Doubles are written with 17 significant digits (they read back exactly).
 * --list prints "channel type count" per channel instead.
 *
 * The log is untrusted: a file that does not start with an LCM event, an event cut short,
 * bytes between events that are not an event, a message that does not decode as its type, or a
 * channel whose type changes: each gives a clear error on stderr and exit status 1 (the rows
 * read before it are kept). Messages of types that are not ours are counted and skipped.
 * Exit status 2: bad command line. The reading, decoding and CSV are lcmlog.h's; this file is the
 * command line around them.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lcmlog.h"

typedef struct {
    const char *log_path, *out_dir, *only;
    int list;
} args_t;

/* The log, mapped read-only. */
typedef struct {
    const uint8_t *buf;
    size_t len;
} log_map_t;

static lcmlog_conv_t conv;

static void usage(FILE *f)
{
    fprintf(f, "usage: log2csv LOG [--out DIR] [--channel NAME] [--list]\n"
               "  one CSV per channel (DIR/CHANNEL.csv) with a header row; --channel: only that\n"
               "  channel (stdout unless --out); --list: channel, type and count per channel\n");
}

/* Returns 0, 1 after --help, 2 after a bad command line (said on stderr). */
static int parse_args(int argc, char **argv, args_t *a)
{
    memset(a, 0, sizeof *a);
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            usage(stdout);
            return 1;
        } else if (!strcmp(argv[i], "--out") && i + 1 < argc) {
            a->out_dir = argv[++i];
        } else if (!strcmp(argv[i], "--channel") && i + 1 < argc) {
            a->only = argv[++i];
        } else if (!strcmp(argv[i], "--list")) {
            a->list = 1;
        } else if (argv[i][0] == '-' || a->log_path != NULL) {
            fprintf(stderr, "log2csv: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else {
            a->log_path = argv[i];
        }
    }
    if (a->log_path == NULL) {
        fprintf(stderr, "log2csv: no log file given\n");
        usage(stderr);
        return 2;
    }
    return 0;
}

/* Map the whole log (an empty file maps to nothing). Returns 0 or -errno, said on stderr. */
static int map_log(const char *path, log_map_t *m)
{
    struct stat st;
    int fd = open(path, O_RDONLY);
    if (fd < 0 || fstat(fd, &st) != 0) {
        fprintf(stderr, "log2csv: %s: %s\n", path, strerror(errno));
        if (fd >= 0)
            close(fd);
        return -ENOENT;
    }
    m->len = (size_t)st.st_size;
    m->buf = NULL;
    if (m->len > 0) {
        void *p = mmap(NULL, m->len, PROT_READ, MAP_PRIVATE, fd, 0);
        if (p == MAP_FAILED) {
            fprintf(stderr, "log2csv: %s: %s\n", path, strerror(errno));
            close(fd);
            return -EIO;
        }
        m->buf = p;
    }
    close(fd);
    return 0;
}

/* The output directory, made if missing. */
static int make_out_dir(const char *dir)
{
    if (dir != NULL && mkdir(dir, 0777) != 0 && errno != EEXIST) {
        fprintf(stderr, "log2csv: %s: %s\n", dir, strerror(errno));
        return -EIO;
    }
    return 0;
}

/* After the conversion: --list's lines, the files closed, the summary on stderr. Returns the
 * exit status given the conversion's. */
static int finish(const args_t *a, int status)
{
    char msg[512];
    if (a->list)
        for (unsigned i = 0; i < conv.n_chans; i++)
            printf("%s %s %" PRIu64 "\n", conv.chan[i].name, lcmlog_type_name(conv.chan[i].type),
                   conv.chan[i].count);
    if (lcmlog_conv_close(&conv, msg, sizeof msg) != 0) {
        fprintf(stderr, "log2csv: %s\n", msg);
        status = 1;
    }
    if (a->only != NULL && conv.n_chans == 0 && status == 0) {
        fprintf(stderr, "log2csv: %s: no messages on channel %s\n", a->log_path, a->only);
        status = 1;
    }
    fprintf(stderr, "log2csv: %" PRIu64 " events, %u channels", conv.n_events, conv.n_chans);
    if (conv.n_foreign)
        fprintf(stderr, ", %" PRIu64 " messages of other types skipped", conv.n_foreign);
    fputc('\n', stderr);
    if (fflush(stdout) != 0)
        status = 1;
    return status;
}

int main(int argc, char **argv)
{
    args_t a;
    log_map_t m;
    char msg[512];
    int rc = parse_args(argc, argv, &a);
    if (rc)
        return rc == 1 ? 0 : 2;
    if (map_log(a.log_path, &m) != 0)
        return 1;
    if (lcmlog_check_start(m.buf, m.len, msg, sizeof msg) != 0) {
        fprintf(stderr, "log2csv: %s: %s\n", a.log_path, msg);
        return 1;
    }
    if (make_out_dir(a.out_dir) != 0)
        return 1;
    conv.out_dir = a.out_dir;
    conv.to = a.out_dir == NULL && a.only != NULL ? stdout : NULL;
    conv.only = a.only;
    conv.list = a.list;
    int status = 0;
    if (lcmlog_convert(&conv, m.buf, m.len, msg, sizeof msg) != 0) {
        fprintf(stderr, "log2csv: %s: %s\n", a.log_path, msg);
        status = 1;
    }
    status = finish(&a, status);
    if (m.len > 0)
        munmap((void *)(uintptr_t)m.buf, m.len);
    return status;
}
