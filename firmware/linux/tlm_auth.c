/* stride — authenticated commands (tlm_auth.h). */
#define _GNU_SOURCE
#include "tlm_auth.h"

#include <errno.h>
#include <stdarg.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sodium.h>

#include "tlm.h"

#if TLM_KEY_BYTES != crypto_auth_hmacsha256_KEYBYTES || TLM_MAC_BYTES != crypto_auth_hmacsha256_BYTES
#error "tlm_auth.h sizes are not libsodium's HMAC-SHA256"
#endif

/* What the key id is the MAC of (tlm_auth.h). */
static const char key_id_label[] = "stride command key id";

/* An encoded command with room to spare: about 290 bytes today. */
#define AUTH_BUF_BYTES 1024

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

int tlm_key_parse(const char *text, size_t len, tlm_key_t *out)
{
    if (text == NULL || out == NULL)
        return -EINVAL;
    if (!(len == TLM_KEY_HEX || (len == TLM_KEY_HEX + 1u && text[TLM_KEY_HEX] == '\n')))
        return -EINVAL;
    tlm_key_t k;
    for (size_t i = 0; i < TLM_KEY_BYTES; i++) {
        int hi = hexval(text[2u * i]), lo = hexval(text[2u * i + 1u]);
        if (hi < 0 || lo < 0) {
            sodium_memzero(&k, sizeof k);
            return -EINVAL;
        }
        k.key[i] = (uint8_t)(hi << 4 | lo);
    }
    if (sodium_init() < 0) {
        sodium_memzero(&k, sizeof k);
        return -EIO;
    }
    uint8_t id[crypto_auth_hmacsha256_BYTES];
    crypto_auth_hmacsha256(id, (const unsigned char *)key_id_label, sizeof key_id_label - 1u, k.key);
    uint64_t v = 0;
    for (int i = 0; i < 8; i++)
        v = v << 8 | id[i];
    if (v == 0u) /* 0 means unsigned on the wire */
        v = 1u;
    k.key_id = (int64_t)v;
    *out = k;
    sodium_memzero(&k, sizeof k);
    sodium_memzero(id, sizeof id);
    return 0;
}

static void say(char *why, size_t cap, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(char *why, size_t cap, const char *fmt, ...)
{
    if (why == NULL || cap == 0u)
        return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(why, cap, fmt, ap);
    va_end(ap);
}

int tlm_key_load(const char *path, tlm_key_t *out, char *why, size_t why_cap)
{
    if (why != NULL && why_cap > 0u)
        why[0] = '\0';
    if (path == NULL || out == NULL)
        return -EINVAL;
    int fd = open(path, O_RDONLY | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) {
        int err = errno;
        say(why, why_cap, "cannot open: %s", strerror(err));
        return -err;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
        int err = errno;
        close(fd);
        say(why, why_cap, "cannot stat: %s", strerror(err));
        return -err;
    }
    if (!S_ISREG(st.st_mode)) {
        close(fd);
        say(why, why_cap, "not a regular file");
        return -EINVAL;
    }
    if ((st.st_mode & (S_IRWXG | S_IRWXO)) != 0u) {
        close(fd);
        say(why, why_cap, "group or others may use it (mode %04lo): chmod 600 it",
            (unsigned long)(st.st_mode & 07777u));
        return -EACCES;
    }
    /* one byte more than the longest good file, to tell "too long" apart */
    char buf[TLM_KEY_HEX + 2u];
    size_t n = 0;
    for (;;) {
        ssize_t r = read(fd, buf + n, sizeof buf - n);
        if (r < 0 && errno == EINTR)
            continue;
        if (r < 0) {
            int err = errno;
            close(fd);
            sodium_memzero(buf, sizeof buf);
            say(why, why_cap, "cannot read: %s", strerror(err));
            return -err;
        }
        if (r == 0)
            break;
        n += (size_t)r;
        if (n == sizeof buf)
            break;
    }
    close(fd);
    tlm_key_t k;
    int err = tlm_key_parse(buf, n, &k);
    if (err == -EINVAL) {
        size_t digits = n;
        if (digits > 0u && buf[digits - 1u] == '\n')
            digits--;
        int bad = -1;
        for (size_t i = 0; i < digits && bad < 0; i++)
            if (hexval(buf[i]) < 0)
                bad = (int)i;
        if (n == sizeof buf)
            say(why, why_cap, "longer than %u hex digits and a newline", TLM_KEY_HEX);
        else if (bad >= 0)
            say(why, why_cap, "not a hex digit at character %d (want %u hex digits on one line)",
                bad + 1, TLM_KEY_HEX);
        else
            say(why, why_cap, "%zu characters, want %u hex digits (%u bytes) on one line", digits,
                TLM_KEY_HEX, TLM_KEY_BYTES);
    } else if (err != 0) {
        say(why, why_cap, "libsodium failed to start");
    }
    sodium_memzero(buf, sizeof buf);
    if (err == 0) {
        *out = k;
        sodium_memzero(&k, sizeof k);
    }
    return err;
}

void tlm_key_wipe(tlm_key_t *k)
{
    if (k != NULL)
        sodium_memzero(k, sizeof *k);
}

/* HMAC-SHA256 of m as encoded with mac[] all zero. Returns 0 or -EMSGSIZE. */
static int mac_of(const tlm_key_t *k, const stride_command *m, uint8_t mac[TLM_MAC_BYTES])
{
    stride_command c = *m;
    memset(c.mac, 0, sizeof c.mac);
    uint8_t buf[AUTH_BUF_BYTES];
    int n = stride_command_encode(buf, 0, (int)sizeof buf, &c);
    if (n <= 0)
        return -EMSGSIZE;
    crypto_auth_hmacsha256(mac, buf, (unsigned long long)n, k->key);
    return 0;
}

int tlm_cmd_sign(const tlm_key_t *k, stride_command *m)
{
    if (k == NULL || m == NULL)
        return -EINVAL;
    stride_command c = *m;
    c.key_id = k->key_id;
    c.mac_len = (int8_t)TLM_MAC_BYTES;
    uint8_t mac[TLM_MAC_BYTES];
    if (mac_of(k, &c, mac) != 0)
        return -EMSGSIZE;
    memcpy(c.mac, mac, sizeof c.mac);
    *m = c;
    return 0;
}

cmd_reason_t tlm_cmd_verify(const tlm_key_t *k, const stride_command *m)
{
    if (m->mac_len == 0)
        return CMD_R_UNSIGNED;
    if (m->key_id != k->key_id)
        return CMD_R_KEY;
    if (m->mac_len != (int8_t)TLM_MAC_BYTES)
        return CMD_R_MAC;
    stride_command c = *m;
    memset(c.mac, 0, sizeof c.mac);
    uint8_t buf[AUTH_BUF_BYTES];
    int n = stride_command_encode(buf, 0, (int)sizeof buf, &c);
    if (n <= 0)
        return CMD_R_MAC;
    if (crypto_auth_hmacsha256_verify((const unsigned char *)m->mac, buf, (unsigned long long)n,
                                      k->key) != 0)
        return CMD_R_MAC;
    return CMD_R_OK;
}

int tlm_auth_errno(cmd_reason_t r)
{
    switch (r) {
    case CMD_R_UNSIGNED: return -EACCES;
    case CMD_R_KEY: return -ENOKEY;
    case CMD_R_MAC: return -EBADMSG;
    case CMD_R_OK:
    case CMD_R_MALFORMED:
    case CMD_R_KIND:
    case CMD_R_COUNT:
    case CMD_R_NONFINITE:
    case CMD_R_RANGE:
    case CMD_R_TIME:
    case CMD_R_REPLAY:
    case CMD_R_STALE:
    case CMD_R_RATE:
    case CMD_R_TERRAIN:
    case CMD_R_REACH:
    case CMD_R_NUM: break;
    }
    return 0;
}

int tlm_url_local(const char *url)
{
    if (url == NULL)
        url = TLM_DEFAULT_URL;
    if (strncmp(url, "memq://", 7) == 0)
        return 1;
    if (strncmp(url, "udpm://", 7) != 0)
        return 0;
    const char *q = strchr(url, '?');
    if (q == NULL)
        return 1; /* LCM's udpm default ttl is 0 */
    int local = 1;
    const char *p = q + 1;
    while (*p != '\0') {
        size_t len = strcspn(p, "&");
        if (len > 4u && strncmp(p, "ttl=", 4) == 0) {
            /* only a plain "0" (or "00"...) keeps packets on the machine */
            int zero = 1;
            for (size_t i = 4; i < len; i++)
                zero &= p[i] == '0';
            local = local && zero;
        } else if (len >= 3u && strncmp(p, "ttl", 3) == 0) {
            local = 0; /* "ttl" or "ttl=": not something we can read as 0 */
        }
        p += len;
        if (*p == '&')
            p++;
    }
    return local;
}

int tlm_cmd_policy(const char *url, int have_key, int insecure)
{
    if (have_key)
        return 0;
    if (!insecure)
        return -ENOKEY;
    return tlm_url_local(url) ? 0 : -EPERM;
}
