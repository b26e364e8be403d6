/* stride — a step file or a built-in scenario (scenario_file.h). */
#include "scenario_file.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

static int load_steps(const char *path, scenario_t *out, char *why, size_t cap)
{
    static char text[SCENARIO_FILE_MAX_BYTES];
    uint32_t err_line = 0;
    size_t n;
    int err, read_err;
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(why, cap, "cannot open step file %s: %s", path, strerror(errno));
        return -ENOENT;
    }
    n = fread(text, 1, sizeof text, f);
    read_err = ferror(f);
    fclose(f);
    if (read_err || n == sizeof text) {
        snprintf(why, cap, "step file %s: %s", path, read_err ? "read error" : "too long (64 KiB at most)");
        return read_err ? -EIO : -EFBIG;
    }
    err = scenario_parse_steps(text, (uint32_t)n, out, &err_line);
    if (err) {
        snprintf(why, cap, "step file %s line %u: %s", path, (unsigned)err_line,
                 err == -ERANGE ? "value beyond the gait limits" : err == -ENOSPC ? "too many steps" : "bad line");
        return err;
    }
    return 0;
}

int scenario_file_load(const char *steps_file, const char *name, scenario_t *out, char *why, size_t cap)
{
    const char *const *n;
    char none[1];
    size_t len;
    if (why == NULL || cap == 0u) {
        why = none;
        cap = sizeof none;
    }
    if (steps_file) return load_steps(steps_file, out, why, cap);
    if (scenario_by_name(name, out) == 0) return 0;
    snprintf(why, cap, "unknown scenario %s (known:", name ? name : "(none)");
    for (n = scenario_names(); *n; n++) {
        len = strlen(why);
        if (len + 1u < cap) snprintf(why + len, cap - len, " %s", *n);
    }
    len = strlen(why);
    if (len + 1u < cap) snprintf(why + len, cap - len, ")");
    return -ENOENT;
}
