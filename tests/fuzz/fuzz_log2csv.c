/* stride — fuzz target: log2csv's reader (sil/log2csv/lcmlog.h), fed the raw bytes of an LCM
 * log: lcmlog_convert counting only (--list), then for the first channel alone (--channel) with
 * its rows written to /dev/null (the CSV formatting runs too), and each event through
 * lcmlog_frame and lcmlog_decode.
 *
 * Checked beyond "no crash" (ASan catches a read past the buffer):
 *   - the conversion returns 0, -EINVAL or -ENOSPC (no files are opened), with a NUL-terminated
 *     message exactly when it refuses; the one channel's run counts every event once (its rows,
 *     other channels', other types') and, when the whole log was accepted, agrees with it;
 *   - the events framed are the ones this target reads from the bytes by hand (sync word,
 *     big-endian numbers and lengths): same times, channels and payloads, and on success they
 *     tile the input exactly; a refused frame leaves the event untouched and names a skip of
 *     1 .. the bytes left;
 *   - every event is counted once: messages written + of other types == events framed (while
 *     nothing was refused), channels at most LCMLOG_MAX_CHANNELS, each named as in the log;
 *   - a message that decodes re-encodes (lcmlog_encode) to the same bytes.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fuzz_check.h"
#include "lcmlog.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static lcmlog_conv_t c1, c2;
static uint8_t again[65536];
static FILE *devnull;

static uint64_t get_be(const uint8_t *p, unsigned n)
{
    uint64_t v = 0;
    for (unsigned i = 0; i < n; i++) {
        v = v << 8 | p[i];
    }
    return v;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (devnull == NULL) {
        devnull = fopen("/dev/null", "w");
        FUZZ_CHECK(devnull != NULL);
    }
    char msg1[256], msg2[256];
    memset(msg1, 0x7f, sizeof msg1);
    c1.out_dir = NULL; /* the options; lcmlog_convert resets the rest */
    c1.to = NULL;
    c1.only = NULL;
    c1.list = 1;
    const int rc = lcmlog_convert(&c1, data, size, msg1, sizeof msg1);
    FUZZ_CHECK(rc == 0 || rc == -EINVAL || rc == -ENOSPC);
    FUZZ_CHECK(memchr(msg1, '\0', sizeof msg1) != NULL);
    FUZZ_CHECK((rc == 0) == (msg1[0] == '\0'));
    FUZZ_CHECK(c1.n_chans <= LCMLOG_MAX_CHANNELS && c1.n_other == 0u);
    uint64_t rows = 0;
    for (unsigned i = 0; i < c1.n_chans; i++) {
        FUZZ_CHECK(c1.chan[i].out == NULL && c1.chan[i].name[0] != '\0');
        rows += c1.chan[i].count;
    }
    FUZZ_CHECK(rc != 0 || rows + c1.n_foreign == c1.n_events);
    FUZZ_CHECK(rows + c1.n_foreign <= c1.n_events && c1.n_events <= c1.n_foreign + rows + 1u);

    /* the first channel alone, its rows written */
    if (c1.n_chans > 0u) {
        static char only[LCMLOG_CHANNEL_MAX + 1u];
        memcpy(only, c1.chan[0].name, sizeof only);
        c2.out_dir = NULL;
        c2.to = devnull;
        c2.only = only;
        c2.list = 0;
        const int rc2 = lcmlog_convert(&c2, data, size, msg2, sizeof msg2);
        FUZZ_CHECK(c2.n_chans <= 1u && (rc != 0 || (c2.n_events == c1.n_events && c2.n_foreign == c1.n_foreign)));
        FUZZ_CHECK(c2.n_chans == 0u || (strcmp(c2.chan[0].name, only) == 0 && c2.chan[0].out == devnull));
        const uint64_t rows2 = c2.n_chans ? c2.chan[0].count : 0u;
        FUZZ_CHECK(rc != 0 || rows2 == c1.chan[0].count);
        FUZZ_CHECK(rows2 >= c1.chan[0].count); /* it stops no earlier than the whole log */
        /* the one channel's damage is the whole log's; the others' is not seen */
        FUZZ_CHECK(rc2 != 0 || rows2 + c2.n_other + c2.n_foreign == c2.n_events);
        FUZZ_CHECK(rc != 0 || rc2 == 0);
        FUZZ_CHECK(lcmlog_conv_close(&c2, msg2, sizeof msg2) == 0);
    }

    /* the frames, against a reading by hand */
    size_t off = 0;
    uint64_t n = 0;
    for (;;) {
        lcmlog_event_t ev, ev0;
        memset(&ev0, 0x5a, sizeof ev0);
        ev = ev0;
        size_t next = 0xdead, skip = 0;
        const int fr = lcmlog_frame(data, size, off, &ev, &next, &skip);
        if (fr == -ENODATA) {
            FUZZ_CHECK(off == size);
            break;
        }
        if (fr != 0) {
            FUZZ_CHECK(fr == -EINVAL && memcmp(&ev, &ev0, sizeof ev) == 0 && next == 0xdead);
            FUZZ_CHECK(skip >= 1u && skip <= size - off);
            FUZZ_CHECK(rc != 0); /* a refused frame stops the conversion */
            break;
        }
        const uint8_t *p = data + off;
        FUZZ_CHECK(size - off >= 28u && get_be(p, 4) == 0xEDA1DA01u);
        const uint64_t clen = get_be(p + 20, 4), dlen = get_be(p + 24, 4);
        FUZZ_CHECK(clen >= 1u && clen <= LCMLOG_CHANNEL_MAX && 28u + clen + dlen <= size - off);
        FUZZ_CHECK((uint64_t)ev.utime == get_be(p + 12, 8) && (uint64_t)ev.event_num == get_be(p + 4, 8));
        FUZZ_CHECK(ev.channel == (const char *)p + 28 && ev.channel_len == clen);
        FUZZ_CHECK(ev.data == p + 28 + clen && ev.data_len == dlen && next == off + 28u + clen + dlen);
        FUZZ_CHECK(memchr(ev.channel, '\0', ev.channel_len) == NULL);
        const lcmlog_type_t *t = NULL;
        lcmlog_msg_t m;
        const int dr = lcmlog_decode(ev.data, ev.data_len, &t, &m);
        FUZZ_CHECK(dr == 0 || dr == -ENOENT || dr == -EINVAL);
        if (dr == 0) {
            const int k = lcmlog_encode(t, &m, again, sizeof again);
            FUZZ_CHECK(k == (int)ev.data_len && memcmp(again, ev.data, ev.data_len) == 0);
            lcmlog_release(t, &m);
        }
        n++;
        off = next;
    }
    FUZZ_CHECK(rc != 0 || n == c1.n_events);
    FUZZ_CHECK(n >= c1.n_events);
    return 0;
}
