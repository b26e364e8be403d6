/* Check suite for signed commands (firmware/linux/tlm_auth.c) and their check in walkctl's
 * command thread (tlm.c): the key file loader, the MAC against golden values, the refusals
 * (unsigned, another key, a modified byte, a replay) each with its own reason and counter, and
 * who may take commands at all (the policy walkctl's options use). No network: LCM's memq://.
 *
 * Golden values were computed apart from the code under test, with Python's hmac module:
 *   key = bytes(range(32))
 *   key id = HMAC-SHA256(key, b"stride command key id")[:8], big-endian: a81fa0e0b639f46c
 *   the MAC of golden_cmd() below (its 475-byte LCM encoding with mac zero) =
 *   0510f7cb24a547905732ac1e65fe6e492b760053baaedbc126bb86fcf1fb8e48 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "../unit/check_main.h"
#include "tlm.h"
#include "tlm_auth.h"

static const char key_hex[] = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
static const char other_hex[] = "ff0102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";
static const char golden_mac[] = "0510f7cb24a547905732ac1e65fe6e492b760053baaedbc126bb86fcf1fb8e48";
#define GOLDEN_KEY_ID ((int64_t)0xa81fa0e0b639f46cull)

static tlm_key_t key_of(const char *hex)
{
    tlm_key_t k;
    ck_assert_int_eq(tlm_key_parse(hex, strlen(hex), &k), 0);
    return k;
}

static stride_command golden_cmd(void)
{
    stride_command c;
    memset(&c, 0, sizeof c);
    c.utime = 1700000000000000LL;
    c.seq = 42;
    c.kind = 1;
    c.n_steps = 2;
    c.step_length_m[0] = 0.2;
    c.step_length_m[1] = 0.1;
    c.step_turn_rad[1] = 0.05;
    return c;
}

/* ---- keys ---------------------------------------------------------------------------------- */

START_TEST(key_parse_and_id)
{
    tlm_key_t k = key_of(key_hex);
    for (unsigned i = 0; i < TLM_KEY_BYTES; i++)
        ck_assert_uint_eq(k.key[i], i);
    ck_assert_int_eq(k.key_id, GOLDEN_KEY_ID);
    /* upper case and a trailing newline are the same key */
    char up[80];
    for (size_t i = 0; i < sizeof key_hex; i++)
        up[i] = (char)(key_hex[i] >= 'a' && key_hex[i] <= 'f' ? key_hex[i] - 32 : key_hex[i]);
    strcat(up, "\n");
    tlm_key_t k2 = key_of(up);
    ck_assert_int_eq(memcmp(&k, &k2, sizeof k), 0);
    ck_assert_int_ne(key_of(other_hex).key_id, k.key_id);

    /* refusals leave *out untouched */
    static const char *const bad[] = {
        "",
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1",   /* 63 */
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f0", /* 65 */
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\n\n",
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f\r\n",
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f ",
        "0g0102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f",
        " 00102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f",
        "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e-f",
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        tlm_key_t o;
        memset(&o, 0xA5, sizeof o);
        tlm_key_t o0 = o;
        ck_assert_msg(tlm_key_parse(bad[i], strlen(bad[i]), &o) == -EINVAL, "bad key %zu", i);
        ck_assert_int_eq(memcmp(&o, &o0, sizeof o), 0);
    }
    tlm_key_wipe(&k);
    for (unsigned i = 0; i < TLM_KEY_BYTES; i++)
        ck_assert_uint_eq(k.key[i], 0);
}
END_TEST

static char dir[64];

static const char *write_file(const char *name, const char *text, mode_t mode)
{
    static char path[128];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ck_assert_int_ge(fd, 0);
    ck_assert_int_eq(write(fd, text, strlen(text)), (ssize_t)strlen(text));
    close(fd);
    ck_assert_int_eq(chmod(path, mode), 0);
    return path;
}

/* Load path; expect err, a reason containing want (NULL: empty), *out untouched on error. */
static void load_expect(const char *path, int err, const char *want)
{
    tlm_key_t o;
    memset(&o, 0x5A, sizeof o);
    tlm_key_t o0 = o;
    char why[128];
    memset(why, 'x', sizeof why);
    int got = tlm_key_load(path, &o, why, sizeof why);
    ck_assert_msg(got == err, "%s: %d (%s), want %d", path, got, why, err);
    if (err != 0) {
        ck_assert_int_eq(memcmp(&o, &o0, sizeof o), 0);
        ck_assert_msg(strstr(why, want) != NULL, "%s: reason '%s' lacks '%s'", path, why, want);
    } else {
        ck_assert_int_eq(o.key_id, GOLDEN_KEY_ID);
        ck_assert_str_eq(why, "");
    }
}

START_TEST(key_file_loader)
{
    snprintf(dir, sizeof dir, "/tmp/stride-auth-XXXXXX");
    ck_assert_ptr_nonnull(mkdtemp(dir));
    char line[80];
    snprintf(line, sizeof line, "%s\n", key_hex);
    load_expect(write_file("good", line, 0600), 0, NULL);
    load_expect(write_file("good_ro", key_hex, 0400), 0, NULL);
    load_expect(write_file("group_read", line, 0640), -EACCES, "chmod 600");
    load_expect(write_file("other_read", line, 0604), -EACCES, "mode 0604");
    load_expect(write_file("group_write", line, 0620), -EACCES, "group or others");
    load_expect(write_file("short", "00010203\n", 0600), -EINVAL, "8 characters, want 64");
    load_expect(write_file("empty", "", 0600), -EINVAL, "0 characters");
    snprintf(line, sizeof line, "%s00\n", key_hex);
    load_expect(write_file("long", line, 0600), -EINVAL, "longer than 64");
    snprintf(line, sizeof line, "%s\n", key_hex);
    line[10] = 'z';
    load_expect(write_file("not_hex", line, 0600), -EINVAL, "not a hex digit at character 11");
    snprintf(line, sizeof line, "%s\n\n", key_hex);
    load_expect(write_file("two_lines", line, 0600), -EINVAL, "longer than 64");
    char path[128];
    snprintf(path, sizeof path, "%s/missing", dir);
    load_expect(path, -ENOENT, "cannot open");
    snprintf(path, sizeof path, "%s/sub", dir);
    ck_assert_int_eq(mkdir(path, 0700), 0);
    load_expect(path, -EINVAL, "not a regular file");
    /* no reason buffer is fine too */
    tlm_key_t o;
    ck_assert_int_eq(tlm_key_load(path, &o, NULL, 0), -EINVAL);
    char rm[160];
    snprintf(rm, sizeof rm, "rm -rf '%s'", dir);
    ck_assert_int_eq(system(rm), 0);
}
END_TEST

/* ---- the MAC ------------------------------------------------------------------------------- */

START_TEST(sign_matches_golden_and_verifies)
{
    tlm_key_t k = key_of(key_hex);
    stride_command c = golden_cmd();
    ck_assert_int_eq(tlm_cmd_sign(&k, &c), 0);
    ck_assert_int_eq(c.key_id, GOLDEN_KEY_ID);
    ck_assert_int_eq(c.mac_len, 32);
    char hex[65];
    for (unsigned i = 0; i < TLM_MAC_BYTES; i++)
        snprintf(hex + 2 * i, 3, "%02x", (unsigned)(uint8_t)c.mac[i]);
    ck_assert_str_eq(hex, golden_mac);
    ck_assert_int_eq(tlm_cmd_verify(&k, &c), CMD_R_OK);
    /* the fields other than the MAC are as they were */
    stride_command g = golden_cmd();
    ck_assert_int_eq(c.seq, g.seq);
    ck_assert_int_eq(memcmp(c.step_length_m, g.step_length_m, sizeof g.step_length_m), 0);

    stride_command u = golden_cmd();
    ck_assert_int_eq(tlm_cmd_verify(&k, &u), CMD_R_UNSIGNED);
    stride_command o = golden_cmd();
    tlm_key_t ko = key_of(other_hex);
    ck_assert_int_eq(tlm_cmd_sign(&ko, &o), 0);
    ck_assert_int_eq(tlm_cmd_verify(&k, &o), CMD_R_KEY);
    ck_assert_int_eq(tlm_cmd_verify(&ko, &o), CMD_R_OK);
    /* another key under our key id: only the MAC can tell */
    o.key_id = k.key_id;
    ck_assert_int_eq(tlm_cmd_verify(&k, &o), CMD_R_MAC);
    stride_command l = c;
    l.mac_len = 31;
    ck_assert_int_eq(tlm_cmd_verify(&k, &l), CMD_R_MAC);
    l.mac_len = 0;
    ck_assert_int_eq(tlm_cmd_verify(&k, &l), CMD_R_UNSIGNED);
    stride_command s = c;
    s.seq = 43; /* a modified sequence number fails the MAC */
    ck_assert_int_eq(tlm_cmd_verify(&k, &s), CMD_R_MAC);
    ck_assert_int_eq(tlm_auth_errno(CMD_R_UNSIGNED), -EACCES);
    ck_assert_int_eq(tlm_auth_errno(CMD_R_KEY), -ENOKEY);
    ck_assert_int_eq(tlm_auth_errno(CMD_R_MAC), -EBADMSG);
    ck_assert_int_eq(tlm_auth_errno(CMD_R_REPLAY), 0);
}
END_TEST

/* Every bit of every byte of a signed message after its fingerprint, flipped on its own: the
 * message still decodes (fixed-size type) and is refused: key id bytes as another key, the
 * rest (mac_len, the MAC, every field) as a bad MAC. */
START_TEST(every_flipped_bit_is_refused)
{
    tlm_key_t k = key_of(key_hex);
    stride_command c = golden_cmd();
    ck_assert_int_eq(tlm_cmd_sign(&k, &c), 0);
    uint8_t enc[512];
    int n = stride_command_encode(enc, 0, (int)sizeof enc, &c);
    ck_assert_int_eq(n, 475);
    const int key_id_at = 434, mac_len_at = 442;
    unsigned n_key = 0, n_mac = 0, n_unsigned = 0;
    for (int i = 8; i < n; i++) {
        for (int b = 0; b < 8; b++) {
            uint8_t m[512];
            memcpy(m, enc, (size_t)n);
            m[i] ^= (uint8_t)(1u << b);
            stride_command d;
            ck_assert_int_eq(stride_command_decode(m, 0, n, &d), n);
            cmd_reason_t r = tlm_cmd_verify(&k, &d);
            if (i >= key_id_at && i < key_id_at + 8) {
                ck_assert_msg(r == CMD_R_KEY, "byte %d bit %d: %d", i, b, (int)r);
                n_key++;
            } else if (i == mac_len_at && b == 5) { /* 32 -> 0: reads as unsigned */
                ck_assert_int_eq(r, CMD_R_UNSIGNED);
                n_unsigned++;
            } else {
                ck_assert_msg(r == CMD_R_MAC, "byte %d bit %d: %d", i, b, (int)r);
                n_mac++;
            }
        }
    }
    ck_assert_uint_eq(n_key, 64);
    ck_assert_uint_eq(n_unsigned, 1);
    ck_assert_uint_eq(n_mac, (unsigned)(n - 8 - 8) * 8u - 1u);
    ck_assert_int_eq(tlm_cmd_verify(&k, &c), CMD_R_OK);
}
END_TEST

/* ---- who may send ------------------------------------------------------------------------- */

START_TEST(url_local_and_policy)
{
    ck_assert_int_eq(tlm_url_local(NULL), 1);
    ck_assert_int_eq(tlm_url_local(TLM_DEFAULT_URL), 1);
    ck_assert_int_eq(tlm_url_local("memq://"), 1);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667"), 1);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"), 1);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?recv_buf_size=1&ttl=00"), 1);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=1"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=01"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=255"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl="), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=0x"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=0&ttl=1"), 0);
    ck_assert_int_eq(tlm_url_local("udpm://239.255.76.67:7667?ttl=-0"), 0);
    ck_assert_int_eq(tlm_url_local("tcpq://127.0.0.1:7700"), 0);
    ck_assert_int_eq(tlm_url_local("file:///tmp/x.lcmlog"), 0);
    ck_assert_int_eq(tlm_url_local(""), 0);

    /* walkctl's start rules (firmware/walkctl/opts.c calls this) */
    ck_assert_int_eq(tlm_cmd_policy(NULL, 1, 0), 0);
    ck_assert_int_eq(tlm_cmd_policy("udpm://239.255.76.67:7667?ttl=1", 1, 0), 0);
    ck_assert_int_eq(tlm_cmd_policy(NULL, 0, 0), -ENOKEY);
    ck_assert_int_eq(tlm_cmd_policy("memq://", 0, 0), -ENOKEY);
    ck_assert_int_eq(tlm_cmd_policy(NULL, 0, 1), 0);
    ck_assert_int_eq(tlm_cmd_policy("udpm://239.255.76.67:7667?ttl=0", 0, 1), 0);
    ck_assert_int_eq(tlm_cmd_policy("udpm://239.255.76.67:7667?ttl=1", 0, 1), -EPERM);
    ck_assert_int_eq(tlm_cmd_policy("tcpq://127.0.0.1:7700", 0, 1), -EPERM);

    /* and tlm_open refuses unsigned commands on a URL that leaves the machine */
    static tlm_t t;
    tlm_config_t cfg;
    tlm_default_config(&cfg, 1000.0);
    cfg.url = "udpm://239.255.76.67:7667?ttl=1";
    cfg.commands = 1;
    gait_params_t g;
    memset(&g, 0, sizeof g);
    g.t_single_s = 0.4;
    g.t_double_s = 0.1;
    g.max_length_m = 0.3;
    g.max_lateral_m = 0.1;
    g.max_turn_rad = 0.4;
    ck_assert_int_eq(cmd_limits_from_gait(&g, 20.0, 5.0, &cfg.cmd_limits), 0);
    ck_assert_int_eq(tlm_open(&t, &cfg), -EPERM);
    ck_assert_int_eq(t.open, 0);
}
END_TEST

/* ---- end to end through the command thread ------------------------------------------------ */

static tlm_t tlm;
static pthread_mutex_t mu = PTHREAD_MUTEX_INITIALIZER;
static int n_status;
static stride_command_status statuses[16];
static char status_text[16][64];

static void on_status(const lcm_recv_buf_t *rb, const char *ch, const stride_command_status *m, void *u)
{
    (void)rb; (void)ch; (void)u;
    pthread_mutex_lock(&mu);
    if (n_status < 16) {
        statuses[n_status] = *m;
        snprintf(status_text[n_status], 64, "%s", m->reason_text);
        statuses[n_status].reason_text = status_text[n_status];
    }
    n_status++;
    pthread_mutex_unlock(&mu);
}

static int wait_status(int want)
{
    for (int k = 0; k < 500; k++) {
        pthread_mutex_lock(&mu);
        int n = n_status;
        pthread_mutex_unlock(&mu);
        if (n >= want)
            return n;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    return -1;
}

static stride_command steps(int64_t seq, double len)
{
    stride_command c;
    memset(&c, 0, sizeof c);
    c.seq = seq;
    c.kind = 1;
    c.n_steps = 1;
    c.step_length_m[0] = len;
    return c;
}

static void send_raw(lcm_t *lcm, const stride_command *c, int flip_at)
{
    uint8_t buf[512];
    int n = stride_command_encode(buf, 0, (int)sizeof buf, c);
    ck_assert_int_gt(n, 0);
    if (flip_at >= 0)
        buf[flip_at] ^= 0x01u;
    ck_assert_int_eq(lcm_publish(lcm, TLM_CMD_CHANNEL, buf, (unsigned)n), 0);
}

static void open_tlm(int auth)
{
    tlm_config_t cfg;
    tlm_default_config(&cfg, 1000.0);
    cfg.url = "memq://";
    cfg.commands = 1;
    if (auth) {
        cfg.auth = 1;
        cfg.key = key_of(key_hex);
    }
    gait_params_t g;
    memset(&g, 0, sizeof g);
    g.t_single_s = 0.4;
    g.t_double_s = 0.1;
    g.max_length_m = 0.3;
    g.max_lateral_m = 0.1;
    g.max_turn_rad = 0.4;
    ck_assert_int_eq(cmd_limits_from_gait(&g, 20.0, 5.0, &cfg.cmd_limits), 0);
    ck_assert_int_eq(tlm_open(&tlm, &cfg), 0);
    pthread_mutex_lock(&mu);
    n_status = 0;
    pthread_mutex_unlock(&mu);
}

START_TEST(refusals_each_with_its_reason)
{
    open_tlm(1);
    lcm_t *lcm = tlm_lcm(&tlm);
    stride_command_status_subscription_t *sub =
        stride_command_status_subscribe(lcm, "STRIDE_CMD_STATUS", on_status, NULL);
    ck_assert_ptr_nonnull(sub);
    ck_assert_int_eq(tlm_start(&tlm), 0);
    tlm_set_time(&tlm, 2.0);
    tlm_key_t k = key_of(key_hex), ko = key_of(other_hex);

    stride_command good = steps(1, 0.2);
    ck_assert_int_eq(tlm_cmd_sign(&k, &good), 0);
    send_raw(lcm, &good, -1);                  /* 0: accepted */
    ck_assert_int_eq(wait_status(1), 1);
    stride_command u = steps(2, 0.1);
    send_raw(lcm, &u, -1);                     /* 1: no MAC */
    ck_assert_int_eq(wait_status(2), 2);
    stride_command o = steps(3, 0.1);
    ck_assert_int_eq(tlm_cmd_sign(&ko, &o), 0);
    send_raw(lcm, &o, -1);                     /* 2: another key */
    ck_assert_int_eq(wait_status(3), 3);
    stride_command m = steps(4, 0.1);
    ck_assert_int_eq(tlm_cmd_sign(&k, &m), 0);
    send_raw(lcm, &m, 23);                     /* 3: seq 4 -> 5 on the way */
    ck_assert_int_eq(wait_status(4), 4);
    send_raw(lcm, &m, 40);                     /* 4: a step length byte modified */
    ck_assert_int_eq(wait_status(5), 5);
    send_raw(lcm, &good, -1);                  /* 5: the first command again */
    ck_assert_int_eq(wait_status(6), 6);
    stride_command next = steps(6, 0.1);
    ck_assert_int_eq(tlm_cmd_sign(&k, &next), 0);
    send_raw(lcm, &next, -1);                  /* 6: accepted */
    ck_assert_int_eq(wait_status(7), 7);
    send_raw(lcm, &m, -1);                     /* 7: unmodified but older than 6: stale */
    ck_assert_int_eq(wait_status(8), 8);

    pthread_mutex_lock(&mu);
    static const int want_code[8] = {CMD_R_OK, CMD_R_UNSIGNED, CMD_R_KEY, CMD_R_MAC, CMD_R_MAC,
                                     CMD_R_REPLAY, CMD_R_OK, CMD_R_STALE};
    static const int want_err[8] = {0, -EACCES, -ENOKEY, -EBADMSG, -EBADMSG, -EALREADY, 0, -ESTALE};
    for (int i = 0; i < 8; i++) {
        ck_assert_msg(statuses[i].reason_code == want_code[i], "answer %d: reason %d, want %d", i,
                      statuses[i].reason_code, want_code[i]);
        ck_assert_int_eq(statuses[i].reason, want_err[i]);
        ck_assert_int_eq(statuses[i].accepted, want_code[i] == CMD_R_OK);
        ck_assert_str_eq(statuses[i].reason_text, cmd_reason_str((cmd_reason_t)want_code[i]));
    }
    ck_assert_int_eq(statuses[3].seq, 5); /* the answer names the seq it read */
    ck_assert_int_eq(statuses[1].last_seq, 1);
    ck_assert_int_eq(statuses[5].last_seq, 1); /* nothing refused moved the accepted state */
    const stride_command_status *last = &statuses[7];
    ck_assert_int_eq(last->n_accepted, 2);
    ck_assert_int_eq(last->n_rejected, 6);
    ck_assert_int_eq(last->n_by_reason[CMD_R_UNSIGNED], 1);
    ck_assert_int_eq(last->n_by_reason[CMD_R_KEY], 1);
    ck_assert_int_eq(last->n_by_reason[CMD_R_MAC], 2);
    ck_assert_int_eq(last->n_by_reason[CMD_R_REPLAY], 1);
    ck_assert_int_eq(last->n_by_reason[CMD_R_STALE], 1);
    ck_assert_int_eq(last->last_seq, 6);
    pthread_mutex_unlock(&mu);

    /* exactly the two accepted commands reach the loop */
    cmd_t got;
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 1);
    ck_assert_int_eq(got.seq, 1);
    ck_assert_double_eq_tol(got.steps[0].length_m, 0.2, 1e-15);
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 1);
    ck_assert_int_eq(got.seq, 6);
    ck_assert_int_eq(tlm_cmd_poll(&tlm, &got), 0);
    tlm_stats_t s;
    tlm_get_stats(&tlm, &s);
    ck_assert_uint_eq(s.cmd_received, 8);
    ck_assert_uint_eq(s.cmd_accepted, 2);
    ck_assert_uint_eq(s.cmd_rejected, 6);
    ck_assert_uint_eq(s.cmd_unsigned, 1);
    ck_assert_uint_eq(s.cmd_other_key, 1);
    ck_assert_uint_eq(s.cmd_bad_mac, 2);
    stride_command_status_unsubscribe(lcm, sub);
    tlm_close(&tlm);
    for (unsigned i = 0; i < TLM_KEY_BYTES; i++)
        ck_assert_uint_eq(tlm.cfg.key.key[i], 0); /* wiped at close */
}
END_TEST

/* Without a key (walkctl --insecure-commands, local URLs only) nothing is checked: unsigned and
 * signed commands alike reach the validator. */
START_TEST(insecure_takes_unsigned)
{
    open_tlm(0);
    lcm_t *lcm = tlm_lcm(&tlm);
    stride_command_status_subscription_t *sub =
        stride_command_status_subscribe(lcm, "STRIDE_CMD_STATUS", on_status, NULL);
    ck_assert_int_eq(tlm_start(&tlm), 0);
    tlm_set_time(&tlm, 2.0);
    stride_command u = steps(1, 0.1);
    send_raw(lcm, &u, -1);
    tlm_key_t ko = key_of(other_hex);
    stride_command o = steps(2, 0.1);
    ck_assert_int_eq(tlm_cmd_sign(&ko, &o), 0);
    send_raw(lcm, &o, -1);
    ck_assert_int_eq(wait_status(2), 2);
    pthread_mutex_lock(&mu);
    ck_assert_int_eq(statuses[0].reason_code, CMD_R_OK);
    ck_assert_int_eq(statuses[1].reason_code, CMD_R_OK);
    pthread_mutex_unlock(&mu);
    stride_command_status_unsubscribe(lcm, sub);
    tlm_close(&tlm);
}
END_TEST

static Suite *auth_suite(void)
{
    Suite *s = suite_create("tlm_auth");
    TCase *tc = tcase_create("keys");
    tcase_add_test(tc, key_parse_and_id);
    tcase_add_test(tc, key_file_loader);
    suite_add_tcase(s, tc);
    tc = tcase_create("mac");
    tcase_add_test(tc, sign_matches_golden_and_verifies);
    tcase_add_test(tc, every_flipped_bit_is_refused);
    tcase_add_test(tc, url_local_and_policy);
    suite_add_tcase(s, tc);
    tc = tcase_create("command thread");
    tcase_set_timeout(tc, 30);
    tcase_add_test(tc, refusals_each_with_its_reason);
    tcase_add_test(tc, insecure_takes_unsigned);
    suite_add_tcase(s, tc);
    return s;
}

STRIDE_CHECK_MAIN(auth_suite)
