/* stride — checked number parsers (parse.h). */
#include "parse.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>

int parse_double(const char *s, double lo, double hi, double *out)
{
    char *end;
    double v;
    if (s == NULL || *s == '\0') return -EINVAL;
    errno = 0;
    v = strtod(s, &end);
    if (errno != 0 || end == s || *end != '\0' || !isfinite(v)) return -EINVAL;
    if (v < lo || v > hi) return -ERANGE;
    *out = v;
    return 0;
}

int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    long v;
    if (s == NULL || *s == '\0') return -EINVAL;
    errno = 0;
    v = strtol(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0') return -EINVAL;
    if (v < lo || v > hi) return -ERANGE;
    *out = v;
    return 0;
}

int parse_uint(const char *s, unsigned lo, unsigned hi, unsigned *out)
{
    char *end;
    unsigned long v;
    if (s == NULL || *s == '\0' || s[0] == '-') return -EINVAL;
    errno = 0;
    v = strtoul(s, &end, 10);
    if (errno != 0 || end == s || *end != '\0') return -EINVAL;
    if (v < lo || v > hi) return -ERANGE;
    *out = (unsigned)v;
    return 0;
}
