/* walkplan — run the pattern generator for a scenario or a step file and write the pattern as
 * CSV (see usage()). Prints a summary to stderr: steps, duration, closure error of a closed
 * path, and the worst ZMP margin of the ZMP implied by finite differences of the sampled COM.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gait.h"
#include "lipm.h"
#include "parse.h"
#include "scenario.h"

#define WP_PI 3.14159265358979323846
#define WP_MAX_FILE (1u << 20)
#define WP_MAX_DURATION_S 3600.0
#define WP_TAIL_S 0.5

static void usage(FILE *f)
{
    const char *const *n = scenario_names();
    fprintf(f,
            "usage: walkplan [--scenario NAME | --steps FILE] [options]\n"
            "Run the 3D-LIPM walking pattern generator and write the pattern as CSV.\n"
            "\n"
            "  --scenario NAME   a built-in scenario:");
    for (; *n; n++) fprintf(f, " %s", *n);
    fprintf(f,
            " (default circle)\n"
            "  --steps FILE      a step file: one step per line \"length_m lateral_m turn_rad\"\n"
            "                    and optionally \"dz_m [pitch_rad [roll_rad]]\" (a stair's rise over\n"
            "                    the support foot, the sole's tilt on a slope; gait.h),\n"
            "                    '#' comments, optional lines \"t_single_s V\", \"t_double_s V\",\n"
            "                    \"z_c_m V\" and \"pause V\" (rest V s after the step before it)\n"
            "  --rate HZ         sampling rate, 1..100000 (default 1000)\n"
            "  -o, --output FILE the CSV (default stdout)\n"
            "  --footholds FILE  also write the footholds as foot rectangles (a corner per line,\n"
            "                    a blank line after each; columns: x_m,y_m,leg,t_touchdown_s)\n"
            "  --axes FILE       also write, per single support, the axis of symmetry of its\n"
            "                    hyperbola through the support point (eqs. 33-38), 0.15 m each\n"
            "                    way (x_m,y_m per line, a blank line after each segment)\n"
            "  --side FILE       also write the footholds' soles in side view: heel and toe\n"
            "                    (x_m,z_m per line, along the sole's pitch; a blank line after\n"
            "                    each), the treads the feet stand on (firmware/walkplan/side.gp)\n"
            "  --z-c M           COM height of the LIPM plane z_c (m, > 0)\n"
            "  --t-single S      single support duration T_s (s, > 0)\n"
            "  --t-double S      double support duration T_dbl (s, > 0)\n"
            "  --a A, --b B      weights of the control law (42) (> 0)\n"
            "  --lift M          swing foot apex height (m, >= 0)\n"
            "  -q, --quiet       no summary on stderr\n"
            "  -h, --help        this text\n"
            "\n"
            "CSV columns (world frame, SI units, one row per sample, header first):\n"
            "  t_s, com_x/y/z_m, com_vx/vy_mps, com_ax/ay_mps2, zmp_x/y_m (the LIPM's),\n"
            "  zmp_fd_x/y_m (from finite differences of the sampled COM), support\n"
            "  (0 double, 1 left, 2 right), lf_x/y/z_m, lf_yaw_rad, rf_x/y/z_m, rf_yaw_rad,\n"
            "  swing_leg (-1 none, 0 left, 1 right), sw_x/y/z_m (empty in double support),\n"
            "  body_yaw_rad, sup_x/y_m (the current support foot: the last single support's in\n"
            "  double support), sup_yaw_rad (the yaw of the frame that support is aimed in: the\n"
            "  step landing at its end), rel_x/y_m, rel_vx/vy_mps (the COM relative to that foot\n"
            "  in that frame, as in the paper's Figure 5), step, phase, walking, com_vz_mps,\n"
            "  com_az_mps2 (the COM on its constraint plane), lf_pitch/roll_rad,\n"
            "  rf_pitch/roll_rad (the soles' tilt).\n"
            "Time starts at 0 when the generator starts; the run ends %.1f s after rest.\n"
            "Summary (stderr): steps, duration, closure error (closed paths: footholds back at\n"
            "the start, COM at rest vs its start), worst ZMP margin (m, positive inside).\n"
            "Exit status: 0, 1 for bad input (one-line message), 2 for a generator failure.\n",
            WP_TAIL_S);
}

static int die(const char *msg, const char *arg)
{
    fprintf(stderr, "walkplan: %s%s%s\n", msg, arg ? ": " : "", arg ? arg : "");
    return 1;
}

static const char *errstr(int err)
{
    switch (err) {
    case -EINVAL: return "invalid value (not a number, not finite, or out of its domain)";
    case -ERANGE: return "value beyond the configured limits";
    case -ENOSPC: return "too many steps for the step queue";
    case -EPIPE: return "the walk is stopping";
    case -ENOENT: return "unknown scenario";
    default: return "error";
    }
}

static double wrap(double a)
{
    while (a > WP_PI) a -= 2.0 * WP_PI;
    while (a < -WP_PI) a += 2.0 * WP_PI;
    return a;
}

/* The step file, read whole into a fixed buffer (no heap in stride's programs either). */
static char file_buf[WP_MAX_FILE + 1u];

static int read_file(const char *path, const char **buf, uint32_t *len)
{
    FILE *f = fopen(path, "rb");
    size_t n;
    if (!f) return -errno;
    n = fread(file_buf, 1, sizeof file_buf, f);
    fclose(f);
    if (n > WP_MAX_FILE) return -EFBIG;
    *buf = file_buf;
    *len = (uint32_t)n;
    return 0;
}

/* Does the nominal step chain come back to its start (position and heading)? */
static int closed_path(const scenario_t *s)
{
    double x = 0.0, y = 0.0, th = 0.0;
    uint32_t i;
    if (s->n_steps == 0u) return 0;
    for (i = 0; i < s->n_steps; i++) {
        th += s->steps[i].turn_rad;
        x += cos(th) * s->steps[i].length_m - sin(th) * s->steps[i].lateral_m;
        y += sin(th) * s->steps[i].length_m + cos(th) * s->steps[i].lateral_m;
    }
    return fabs(x) < 1e-9 && fabs(y) < 1e-9 && fabs(wrap(th)) < 1e-9;
}

static void write_rect(FILE *f, const gait_params_t *p, const gait_foothold_t *h)
{
    static const double sx[5] = {1, -1, -1, 1, 1}, sy[5] = {1, 1, -1, -1, 1};
    double c = cos(h->foot.yaw_rad), s = sin(h->foot.yaw_rad);
    unsigned i;
    for (i = 0; i < 5u; i++) {
        double dx = 0.5 * p->foot_length_m * sx[i], dy = 0.5 * p->foot_width_m * sy[i];
        fprintf(f, "%.9f,%.9f,%u,%.6f\n", h->foot.x_m + c * dx - s * dy,
                h->foot.y_m + s * dx + c * dy, (unsigned)h->leg, h->t_touchdown_s);
    }
    fprintf(f, "\n\n");
}

typedef struct {
    gait_sample_t s;
    double sup[3]; /* reference support foot x, y, yaw */
} row_t;

static void write_row(FILE *f, const row_t *r, const double zfd[2], int have_fd)
{
    const gait_sample_t *s = &r->s;
    double c = cos(r->sup[2]), sn = sin(r->sup[2]);
    double dx = s->com_m[0] - r->sup[0], dy = s->com_m[1] - r->sup[1];
    int sw = s->support == GAIT_LEFT ? 1 : (s->support == GAIT_RIGHT ? 0 : -1);
    fprintf(f, "%.6f,%.9f,%.9f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,", s->t_s, s->com_m[0],
            s->com_m[1], s->com_m[2], s->com_vel_mps[0], s->com_vel_mps[1], s->com_acc_mps2[0],
            s->com_acc_mps2[1], s->zmp_m[0], s->zmp_m[1]);
    if (have_fd)
        fprintf(f, "%.9f,%.9f,", zfd[0], zfd[1]);
    else
        fprintf(f, ",,");
    fprintf(f, "%d,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%d,", (int)s->support, s->foot[0].x_m,
            s->foot[0].y_m, s->foot[0].z_m, s->foot[0].yaw_rad, s->foot[1].x_m, s->foot[1].y_m,
            s->foot[1].z_m, s->foot[1].yaw_rad, sw);
    if (sw >= 0)
        fprintf(f, "%.9f,%.9f,%.9f,", s->foot[sw].x_m, s->foot[sw].y_m, s->foot[sw].z_m);
    else
        fprintf(f, ",,,");
    fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%u,%.6f,%d,", s->body_yaw_rad, r->sup[0],
            r->sup[1], r->sup[2], c * dx + sn * dy, -sn * dx + c * dy,
            c * s->com_vel_mps[0] + sn * s->com_vel_mps[1],
            -sn * s->com_vel_mps[0] + c * s->com_vel_mps[1], (unsigned)s->step_index, s->phase,
            s->walking);
    fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.9f,%.9f\n", s->com_vel_mps[2], s->com_acc_mps2[2],
            s->foot[0].pitch_rad, s->foot[0].roll_rad, s->foot[1].pitch_rad, s->foot[1].roll_rad);
}

/* The command line's choices. */
typedef struct {
    const char *scn_name, *steps_path, *out_path, *holds_path, *axes_path, *side_path;
    double rate;
    double zc, ts, td, a, b, lift;
    int set_zc, set_ts, set_td, set_a, set_b, set_lift, quiet;
} wp_opts_t;

/* Parse the command line into o. Returns -1 to go on, else the exit status (0 after --help, 1
 * for a bad option with its one-line message). */
static int parse_args(int argc, char **argv, wp_opts_t *o)
{
    double v;
    int i;
    memset(o, 0, sizeof *o);
    o->scn_name = "circle";
    o->rate = 1000.0;
    for (i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        double *dst = NULL;
        int *flag = NULL;
        if (!strcmp(a, "-h") || !strcmp(a, "--help")) {
            usage(stdout);
            return 0;
        } else if (!strcmp(a, "-q") || !strcmp(a, "--quiet")) {
            o->quiet = 1;
            continue;
        } else if (!strcmp(a, "--scenario") || !strcmp(a, "--steps") || !strcmp(a, "-o") ||
                   !strcmp(a, "--output") || !strcmp(a, "--footholds") || !strcmp(a, "--axes") ||
                   !strcmp(a, "--side")) {
            if (!val) return die("missing value for", a);
            if (!strcmp(a, "--scenario")) o->scn_name = val;
            else if (!strcmp(a, "--steps")) o->steps_path = val;
            else if (!strcmp(a, "--footholds")) o->holds_path = val;
            else if (!strcmp(a, "--axes")) o->axes_path = val;
            else if (!strcmp(a, "--side")) o->side_path = val;
            else o->out_path = val;
            i++;
            continue;
        } else if (!strcmp(a, "--rate")) {
            dst = &o->rate;
        } else if (!strcmp(a, "--z-c")) {
            dst = &o->zc; flag = &o->set_zc;
        } else if (!strcmp(a, "--t-single")) {
            dst = &o->ts; flag = &o->set_ts;
        } else if (!strcmp(a, "--t-double")) {
            dst = &o->td; flag = &o->set_td;
        } else if (!strcmp(a, "--a")) {
            dst = &o->a; flag = &o->set_a;
        } else if (!strcmp(a, "--b")) {
            dst = &o->b; flag = &o->set_b;
        } else if (!strcmp(a, "--lift")) {
            dst = &o->lift; flag = &o->set_lift;
        } else {
            return die("unknown option (see --help)", a);
        }
        if (!val) return die("missing value for", a);
        if (parse_double(val, -DBL_MAX, DBL_MAX, &v)) {
            fprintf(stderr, "walkplan: %s: not a finite number: %s\n", a, val);
            return 1;
        }
        *dst = v;
        if (flag) *flag = 1;
        i++;
    }
    if (!(o->rate >= 1.0 && o->rate <= 100000.0))
        return die("--rate must be within 1..100000 Hz", NULL);
    return -1;
}

/* The scenario: the step file's or the built-in one named, with the gait overrides of the
 * command line. 0, or 1 with its message. */
static int load_scenario(const wp_opts_t *o, scenario_t *scn)
{
    int err;
    if (o->steps_path) {
        const char *buf = NULL;
        uint32_t len = 0, line = 0;
        err = read_file(o->steps_path, &buf, &len);
        if (err) {
            fprintf(stderr, "walkplan: %s: %s\n", o->steps_path, strerror(-err));
            return 1;
        }
        err = scenario_parse_steps(buf, len, scn, &line);
        if (err) {
            fprintf(stderr, "walkplan: %s:%u: %s\n", o->steps_path, (unsigned)line, errstr(err));
            return 1;
        }
    } else if (scenario_by_name(o->scn_name, scn) != 0) {
        return die("unknown scenario (see --help)", o->scn_name);
    }
    if ((o->set_zc && !(o->zc > 0.0)) || (o->set_ts && !(o->ts > 0.0)) ||
        (o->set_td && !(o->td > 0.0)))
        return die("--z-c, --t-single and --t-double must be > 0", NULL);
    if ((o->set_a && !(o->a > 0.0)) || (o->set_b && !(o->b > 0.0)))
        return die("the control-law weights --a and --b must be > 0", NULL);
    if (o->set_lift && !(o->lift >= 0.0)) return die("--lift must be >= 0", NULL);
    if (o->set_zc) scn->gait.z_c_m = o->zc;
    if (o->set_ts) scn->gait.t_single_s = o->ts;
    if (o->set_td) scn->gait.t_double_s = o->td;
    if (o->set_a) scn->gait.weight_a = o->a;
    if (o->set_b) scn->gait.weight_b = o->b;
    if (o->set_lift) scn->gait.lift_m = o->lift;
    return 0;
}

/* The generator started for the scenario, its steps queued. 0, or 1 with its message. */
static int start_gait(const scenario_t *scn, gait_t *g)
{
    int err = gait_init(g, &scn->gait, scn->start_x_m, scn->start_y_m, scn->start_yaw_rad, 0.0);
    if (err) {
        fprintf(stderr, "walkplan: bad gait parameters (z_c, T_s, T_dbl, a, b, lift must be "
                        "finite and > 0, lift >= 0): %s\n", errstr(err));
        return 1;
    }
    err = scenario_queue(scn, g);
    if (err) {
        fprintf(stderr, "walkplan: cannot queue the steps: %s\n", errstr(err));
        return 1;
    }
    return 0;
}

/* Open `path` for writing into *f (NULL path: *f left as it is). 0, or 1 with its message. */
static int open_output(const char *path, FILE **f)
{
    if (!path) return 0;
    *f = fopen(path, "w");
    if (!*f) {
        fprintf(stderr, "walkplan: %s: %s\n", path, strerror(errno));
        return 1;
    }
    return 0;
}

static void write_header(FILE *out)
{
    fprintf(out, "t_s,com_x_m,com_y_m,com_z_m,com_vx_mps,com_vy_mps,com_ax_mps2,com_ay_mps2,"
                 "zmp_x_m,zmp_y_m,zmp_fd_x_m,zmp_fd_y_m,support,lf_x_m,lf_y_m,lf_z_m,lf_yaw_rad,"
                 "rf_x_m,rf_y_m,rf_z_m,rf_yaw_rad,swing_leg,sw_x_m,sw_y_m,sw_z_m,body_yaw_rad,"
                 "sup_x_m,sup_y_m,sup_yaw_rad,rel_x_m,rel_y_m,rel_vx_mps,rel_vy_mps,step,phase,"
                 "walking,com_vz_mps,com_az_mps2,lf_pitch_rad,lf_roll_rad,rf_pitch_rad,"
                 "rf_roll_rad\n");
}

/* At the start of a support (sample s): the axis of symmetry of its LIPM hyperbola, 0.15 m each
 * way from the support point (eqs. 33-38), as one segment. */
static void write_axis(FILE *axes, const gait_params_t *gp, const gait_sample_t *s)
{
    const gait_foot_t *f = &s->foot[s->support == GAIT_LEFT ? 0 : 1];
    lipm_state_t st;
    double tc = sqrt(gp->z_c_m / gp->g_mps2), th;
    st.x_m = s->com_m[0] - s->zmp_m[0];
    st.y_m = s->com_m[1] - s->zmp_m[1];
    st.vx_mps = s->com_vel_mps[0];
    st.vy_mps = s->com_vel_mps[1];
    th = lipm_symmetry_angle(tc, &st);
    fprintf(axes, "%.9f,%.9f\n%.9f,%.9f\n\n\n", f->x_m - 0.15 * sin(th) + (s->zmp_m[0] - f->x_m),
            f->y_m + 0.15 * cos(th) + (s->zmp_m[1] - f->y_m), s->zmp_m[0] + 0.15 * sin(th),
            s->zmp_m[1] - 0.15 * cos(th));
}

/* What the sampling run found, for the summary. */
typedef struct {
    double t_end;          /* the instant the walk came to rest */
    double worst, worst_t; /* worst margin of the finite-difference ZMP, and when */
    double worst_lipm;     /* worst margin of the LIPM's own ZMP */
    double start_com[2];
} wp_run_t;

/* Sample the pattern at rate from t = 0 until WP_TAIL_S after it comes to rest, one CSV row per
 * sample (the middle of a three-sample window, for the finite-difference ZMP), the axes of
 * symmetry into axes (may be NULL). 0, or 2 with its message for a generator failure or a walk
 * that never comes to rest. */
static int run_walk(const scenario_t *scn, gait_t *g, double rate, FILE *out, FILE *axes,
                    gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS], wp_run_t *res)
{
    row_t w[3];
    double h = 1.0 / rate, sup[3], omega2 = scn->gait.g_mps2 / scn->gait.z_c_m;
    uint64_t k, n = 0;
    int moved = 0, err;
    res->t_end = -1.0;
    res->worst = 1e9;
    res->worst_t = 0.0;
    res->worst_lipm = 1e9;
    memset(w, 0, sizeof w);
    for (k = 0;; k++) {
        row_t r;
        double t = (double)k * h;
        if (t > WP_MAX_DURATION_S) {
            fprintf(stderr, "walkplan: the walk did not come to rest within %.0f s\n",
                    WP_MAX_DURATION_S);
            return 2;
        }
        err = gait_sample(g, t, &r.s);
        if (err) {
            fprintf(stderr, "walkplan: gait_sample(%.6f) failed: %d\n", t, err);
            return 2;
        }
        if (k == 0) {
            sup[0] = 0.5 * (r.s.foot[0].x_m + r.s.foot[1].x_m);
            sup[1] = 0.5 * (r.s.foot[0].y_m + r.s.foot[1].y_m);
            sup[2] = r.s.foot[0].yaw_rad;
            res->start_com[0] = r.s.com_m[0];
            res->start_com[1] = r.s.com_m[1];
        }
        if (r.s.support != GAIT_DOUBLE && (k == 0 || w[2].s.support != r.s.support)) {
            /* a support begins: origin at its foot, axes of the frame its motion is aimed
             * in (paper section 4.2's local axes: the yaw of the step landing at its end, the
             * newest planned foothold) */
            const gait_foot_t *f = &r.s.foot[r.s.support == GAIT_LEFT ? 0 : 1];
            uint32_t nh = gait_footholds(g, holds, STRIDE_MAX_FOOTHOLDS);
            if (axes) write_axis(axes, &scn->gait, &r.s);
            sup[0] = f->x_m;
            sup[1] = f->y_m;
            sup[2] = nh > 0u ? holds[nh - 1u].foot.yaw_rad : f->yaw_rad;
        }
        memcpy(r.sup, sup, sizeof sup);
        if (r.s.walking) moved = 1;
        {
            double m = gait_zmp_margin(&scn->gait, r.s.support, r.s.foot, r.s.zmp_m);
            if (m < res->worst_lipm) res->worst_lipm = m;
        }
        w[0] = w[1];
        w[1] = w[2];
        w[2] = r;
        n++;
        if (n >= 3u) {
            double zfd[2], m;
            unsigned a;
            for (a = 0; a < 2u; a++)
                zfd[a] = w[1].s.com_m[a] -
                         (w[2].s.com_m[a] - 2.0 * w[1].s.com_m[a] + w[0].s.com_m[a]) /
                             (h * h) / omega2;
            m = gait_zmp_margin(&scn->gait, w[1].s.support, w[1].s.foot, zfd);
            if (m < res->worst) {
                res->worst = m;
                res->worst_t = w[1].s.t_s;
            }
            write_row(out, &w[1], zfd, 1);
        } else if (n == 2u) {
            write_row(out, &w[1], NULL, 0);
        }
        if (!r.s.walking && res->t_end < 0.0 && (moved || scn->n_steps == 0u)) res->t_end = t;
        if (res->t_end >= 0.0 && t >= res->t_end + WP_TAIL_S) {
            write_row(out, &w[2], NULL, 0);
            return 0;
        }
    }
}

/* The footholds as foot rectangles into path. 0, or 1 with its message. */
static int write_footholds(const char *path, const scenario_t *scn, const gait_t *g,
                           gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS])
{
    FILE *hf = fopen(path, "w");
    uint32_t nh = gait_footholds(g, holds, STRIDE_MAX_FOOTHOLDS), j;
    if (!hf) {
        fprintf(stderr, "walkplan: %s: %s\n", path, strerror(errno));
        return 1;
    }
    for (j = 0; j < nh; j++) write_rect(hf, &scn->gait, &holds[j]);
    fclose(hf);
    return 0;
}

/* The footholds' soles in side view (x, z of heel and toe) into path. 0, or 1 with its message. */
static int write_side(const char *path, const scenario_t *scn, const gait_t *g,
                      gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS])
{
    FILE *sf = fopen(path, "w");
    uint32_t nh = gait_footholds(g, holds, STRIDE_MAX_FOOTHOLDS), j;
    if (!sf) {
        fprintf(stderr, "walkplan: %s: %s\n", path, strerror(errno));
        return 1;
    }
    for (j = 0; j < nh; j++) {
        const gait_foot_t *f = &holds[j].foot;
        /* the sole's x axis, R(roll, pitch, yaw) e_x = (cos yaw cos pitch, ., -sin pitch) */
        double d = 0.5 * scn->gait.foot_length_m, ex = cos(f->yaw_rad) * cos(f->pitch_rad);
        double ez = -sin(f->pitch_rad);
        fprintf(sf, "%.9f,%.9f\n%.9f,%.9f\n\n", f->x_m - d * ex, f->z_m - d * ez, f->x_m + d * ex,
                f->z_m + d * ez);
    }
    fclose(sf);
    return 0;
}

/* The summary on stderr: steps and duration, the closure error of a closed path (else where
 * the COM came to rest), the worst ZMP margins. */
static void print_summary(const scenario_t *scn, gait_t *g, double rate, const wp_run_t *res,
                          gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS])
{
    uint32_t nh = gait_footholds(g, holds, STRIDE_MAX_FOOTHOLDS);
    gait_sample_t last;
    (void)gait_sample(g, res->t_end, &last);
    fprintf(stderr, "walkplan: %s: %u steps commanded, %u footholds, walk %.3f s, "
                    "sampled at %.0f Hz\n",
            scn->name, (unsigned)scn->n_steps, (unsigned)(nh >= 2u ? nh - 2u : 0u), res->t_end,
            rate);
    if (closed_path(scn) && nh >= 4u) {
        const gait_foothold_t *l0 = &holds[0], *r0 = &holds[1];
        const gait_foothold_t *la = NULL, *ra = NULL;
        uint32_t j;
        double ef, ec, v;
        for (j = 0; j < nh; j++) {
            if (holds[j].leg == 0) la = &holds[j];
            else ra = &holds[j];
        }
        ef = hypot(la->foot.x_m - l0->foot.x_m, la->foot.y_m - l0->foot.y_m);
        v = hypot(ra->foot.x_m - r0->foot.x_m, ra->foot.y_m - r0->foot.y_m);
        if (v > ef) ef = v;
        ec = hypot(last.com_m[0] - res->start_com[0], last.com_m[1] - res->start_com[1]);
        fprintf(stderr,
                "walkplan: closure error: footholds %.6f m (yaw %.2e rad), COM at rest "
                "%.6f m from its start (speed %.1e m/s)\n",
                ef, fabs(wrap(la->foot.yaw_rad - l0->foot.yaw_rad)), ec,
                hypot(last.com_vel_mps[0], last.com_vel_mps[1]));
    } else {
        fprintf(stderr, "walkplan: end: COM at rest at (%.4f, %.4f) m\n", last.com_m[0],
                last.com_m[1]);
    }
    fprintf(stderr,
            "walkplan: worst ZMP margin %.4f m at t = %.3f s (finite-difference ZMP of "
            "the sampled COM; the LIPM's own ZMP: %.4f m)\n",
            res->worst, res->worst_t, res->worst_lipm);
}

int main(int argc, char **argv)
{
    static scenario_t scn;
    static gait_t g;
    static gait_foothold_t holds[STRIDE_MAX_FOOTHOLDS];
    wp_opts_t o;
    wp_run_t res;
    FILE *out = stdout, *axes = NULL;
    int rc = parse_args(argc, argv, &o);
    if (rc >= 0) return rc;
    if (load_scenario(&o, &scn) || start_gait(&scn, &g)) return 1;
    if (open_output(o.out_path, &out) || open_output(o.axes_path, &axes)) return 1;
    write_header(out);
    rc = run_walk(&scn, &g, o.rate, out, axes, holds, &res);
    if (rc) return rc;
    if (out != stdout) fclose(out);
    if (axes) fclose(axes);
    if (o.holds_path && write_footholds(o.holds_path, &scn, &g, holds)) return 1;
    if (o.side_path && write_side(o.side_path, &scn, &g, holds)) return 1;
    if (!o.quiet) print_summary(&scn, &g, o.rate, &res, holds);
    return 0;
}
