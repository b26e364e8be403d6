/* stride — robotgen: the robot table from a URDF and a drive map.
 *
 *   robotgen --robot ROBOT.urdf --drives DRIVES.txt -o robot_table.c
 *
 * Reads both files, checks them (robotgen_build.c; firmware/DESIGN.md section 2) and writes the
 * const C table robot.h declares. A refusal prints one line naming the file, the joint or link
 * and the reason, writes nothing and exits with status 2; a failed write exits 1 (nothing left
 * behind either: the table is written to OUT.tmp and renamed). The Makefile runs it for
 * make ROBOT=... DRIVES=... (defaults: the paper's robot in firmware/robots/paper).
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include <libxml/parser.h>

#include "robotgen.h"

static void usage(FILE *f)
{
    fputs("usage: robotgen --robot ROBOT.urdf --drives DRIVES.txt -o OUT.c\n"
          "  writes the robot table (robot.h) from the URDF and the drive map; exit status 0 when\n"
          "  written, 2 when an input is refused (the reason on stderr; nothing written), 1 when\n"
          "  writing failed\n", f);
}

/* Large: kept out of the stack. */
static rg_urdf_t urdf;
static rg_drives_t drives;
static rg_table_t table;

int main(int argc, char **argv)
{
    const char *robot = NULL, *drv = NULL, *out = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        }
        if (i + 1 >= argc) {
            fprintf(stderr, "robotgen: %s: %s\n", a,
                    (strcmp(a, "--robot") && strcmp(a, "--drives") && strcmp(a, "-o"))
                        ? "unknown option" : "wants a value");
            usage(stderr);
            return 2;
        }
        if (strcmp(a, "--robot") == 0) robot = argv[++i];
        else if (strcmp(a, "--drives") == 0) drv = argv[++i];
        else if (strcmp(a, "-o") == 0) out = argv[++i];
        else {
            fprintf(stderr, "robotgen: %s: unknown option\n", a);
            usage(stderr);
            return 2;
        }
    }
    if (!robot || !drv || !out) {
        fputs("robotgen: --robot, --drives and -o are all needed\n", stderr);
        usage(stderr);
        return 2;
    }
    LIBXML_TEST_VERSION
    int err = rg_urdf_read(robot, &urdf);
    xmlCleanupParser();
    if (!err) err = rg_drives_read(drv, &drives);
    if (!err) err = rg_build(&urdf, robot, &drives, drv, &table);
    if (err) return 2;

    char tmp[4096];
    if ((size_t)snprintf(tmp, sizeof tmp, "%s.tmp", out) >= sizeof tmp) {
        fprintf(stderr, "robotgen: %s: path too long\n", out);
        return 2;
    }
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fprintf(stderr, "robotgen: %s: cannot write: %s\n", tmp, strerror(errno));
        return 1;
    }
    err = rg_emit(&table.robot, robot, drv, f);
    if (fclose(f) != 0) err = -EIO;
    if (!err && rename(tmp, out) != 0) err = -errno;
    if (err) {
        fprintf(stderr, "robotgen: %s: cannot write: %s\n", out, strerror(-err));
        remove(tmp);
        return 1;
    }
    return 0;
}
