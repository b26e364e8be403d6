/* stride simulator — foot clearance: closed form when apart, libccd when overlapping (see
 * sim_footsep.h). */
#include "sim_footsep.h"

#include <ccd/ccd.h>
#include <errno.h>
#include <math.h>

typedef struct {
    const sim_box_t *box;
    double grow_m; /* sphere radius swept around the box */
} rounded_box_t;

static void box_support(const void *obj, const ccd_vec3_t *dir, ccd_vec3_t *out)
{
    const rounded_box_t *o = obj;
    const sim_box_t *b = o->box;
    double d[3] = {(double)dir->v[0], (double)dir->v[1], (double)dir->v[2]};
    double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    double p[3] = {b->c_m[0], b->c_m[1], b->c_m[2]};
    for (int k = 0; k < 3; ++k) { /* box axis k is column k of R */
        double ax[3] = {b->R[k], b->R[3 + k], b->R[6 + k]};
        double dot = ax[0] * d[0] + ax[1] * d[1] + ax[2] * d[2];
        double h = 0.5 * b->size_m[k] * (dot >= 0.0 ? 1.0 : -1.0);
        for (int i = 0; i < 3; ++i) p[i] += h * ax[i];
    }
    if (n > 0.0)
        for (int i = 0; i < 3; ++i) p[i] += o->grow_m * d[i] / n;
    for (int i = 0; i < 3; ++i) out->v[i] = (ccd_real_t)p[i];
}

static void box_centre(const void *obj, ccd_vec3_t *out)
{
    const rounded_box_t *o = obj;
    for (int i = 0; i < 3; ++i) out->v[i] = (ccd_real_t)o->box->c_m[i];
}

static int box_ok(const sim_box_t *b)
{
    for (int i = 0; i < 3; ++i)
        if (!isfinite(b->c_m[i]) || !isfinite(b->size_m[i]) || !(b->size_m[i] > 0.0)) return 0;
    for (int i = 0; i < 9; ++i)
        if (!isfinite(b->R[i])) return 0;
    return 1;
}

static int args_ok(const sim_box_t *a, const sim_box_t *b, double tol_m, const double *sep_m)
{
    return a && b && sep_m && box_ok(a) && box_ok(b) && isfinite(tol_m) && tol_m > 0.0;
}

static void ccd_setup(ccd_t *ccd)
{
    CCD_INIT(ccd);
    ccd->support1 = box_support;
    ccd->support2 = box_support;
    ccd->center1 = box_centre;
    ccd->center2 = box_centre;
    ccd->max_iterations = 1000;
    ccd->dist_tolerance = (ccd_real_t)1e-12;
    ccd->mpr_tolerance = (ccd_real_t)1e-9;
    ccd->epa_tolerance = (ccd_real_t)1e-9;
}

/* Overlapping boxes: minus the MPR penetration depth (0 when MPR gives none). */
static double penetration(const sim_box_t *a, const sim_box_t *b)
{
    ccd_t ccd;
    ccd_setup(&ccd);
    rounded_box_t oa = {a, 0.0}, ob = {b, 0.0};
    ccd_real_t depth = 0;
    ccd_vec3_t dir, pos;
    if (ccdMPRPenetration(&oa, &ob, &ccd, &depth, &dir, &pos) == 0) return -(double)depth;
    return 0.0;
}

/* ---- closed form ------------------------------------------------------------------------- */
static double dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static double clamp01(double x)
{
    return x < 0.0 ? 0.0 : (x > 1.0 ? 1.0 : x);
}

/* Axis k of box b (column k of R) and its half size. */
static void box_axis(const sim_box_t *b, int k, double ax[3])
{
    ax[0] = b->R[k];
    ax[1] = b->R[3 + k];
    ax[2] = b->R[6 + k];
}

/* Separating axis test for two boxes (the 3 + 3 face normals and the 9 edge-direction cross
 * products): 1 when some axis separates them. Edge pairs that are parallel give a zero cross
 * product, which separates nothing and is skipped. */
static int boxes_apart(const sim_box_t *a, const sim_box_t *b)
{
    double A[3][3], B[3][3], d[3];
    for (int k = 0; k < 3; ++k) {
        box_axis(a, k, A[k]);
        box_axis(b, k, B[k]);
    }
    for (int i = 0; i < 3; ++i) d[i] = b->c_m[i] - a->c_m[i];
    double axes[15][3];
    int n = 0;
    for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < 3; ++i) axes[n][i] = A[k][i];
        n++;
        for (int i = 0; i < 3; ++i) axes[n][i] = B[k][i];
        n++;
    }
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) {
            axes[n][0] = A[p][1] * B[q][2] - A[p][2] * B[q][1];
            axes[n][1] = A[p][2] * B[q][0] - A[p][0] * B[q][2];
            axes[n][2] = A[p][0] * B[q][1] - A[p][1] * B[q][0];
            n++;
        }
    for (int t = 0; t < n; ++t) {
        const double *u = axes[t];
        double uu = dot3(u, u);
        if (!(uu > 1e-12)) continue;
        double ra = 0.0, rb = 0.0;
        for (int k = 0; k < 3; ++k) {
            ra += 0.5 * a->size_m[k] * fabs(dot3(A[k], u));
            rb += 0.5 * b->size_m[k] * fabs(dot3(B[k], u));
        }
        if (fabs(dot3(d, u)) > ra + rb) return 1;
    }
    return 0;
}

/* Corner v (bits 0..2 pick the sign along axes 0..2) of box b. */
static void box_corner(const sim_box_t *b, unsigned v, double out[3])
{
    for (int i = 0; i < 3; ++i) {
        out[i] = b->c_m[i];
        for (int k = 0; k < 3; ++k) {
            double h = 0.5 * b->size_m[k] * ((v >> k) & 1u ? 1.0 : -1.0);
            out[i] += h * b->R[i * 3 + k];
        }
    }
}

/* Squared distance from point p to box b (0 inside): clamp in the box's frame. */
static double point_box_d2(const double p[3], const sim_box_t *b)
{
    double r[3] = {p[0] - b->c_m[0], p[1] - b->c_m[1], p[2] - b->c_m[2]}, d2 = 0.0;
    for (int k = 0; k < 3; ++k) {
        double ax[3], h = 0.5 * b->size_m[k];
        box_axis(b, k, ax);
        double x = dot3(r, ax), e = x > h ? x - h : (x < -h ? x + h : 0.0);
        d2 += e * e;
    }
    return d2;
}

/* Squared distance between segments p1 + s d1 and p2 + t d2 (s, t in [0, 1], |d1|, |d2| > 0):
 * the unconstrained closest parameters, clamped to the segments one after the other. */
static double seg_seg_d2(const double p1[3], const double d1[3], const double p2[3],
                         const double d2[3])
{
    double r[3] = {p1[0] - p2[0], p1[1] - p2[1], p1[2] - p2[2]};
    double a = dot3(d1, d1), e = dot3(d2, d2), b = dot3(d1, d2), c = dot3(d1, r), f = dot3(d2, r);
    double den = a * e - b * b, s = 0.0, t;
    if (den > 1e-12 * a * e) s = clamp01((b * f - c * e) / den);
    t = (b * s + f) / e;
    if (t < 0.0) {
        t = 0.0;
        s = clamp01(-c / a);
    } else if (t > 1.0) {
        t = 1.0;
        s = clamp01((b - c) / a);
    }
    double q = 0.0;
    for (int i = 0; i < 3; ++i) {
        double x = r[i] + s * d1[i] - t * d2[i];
        q += x * x;
    }
    return q;
}

/* Faces of box a that box b reaches beyond (bit 2 k for the face on the minus side of axis k,
 * bit 2 k + 1 the plus side): b's extent along the face normal passes the face's plane. */
static unsigned faces_facing(const sim_box_t *a, const sim_box_t *b)
{
    double d[3] = {b->c_m[0] - a->c_m[0], b->c_m[1] - a->c_m[1], b->c_m[2] - a->c_m[2]};
    unsigned mask = 0;
    for (int k = 0; k < 3; ++k) {
        double n[3], reach = 0.0;
        box_axis(a, k, n);
        for (int l = 0; l < 3; ++l) {
            double m[3];
            box_axis(b, l, m);
            reach += 0.5 * b->size_m[l] * fabs(dot3(n, m));
        }
        double c = dot3(n, d), h = 0.5 * a->size_m[k] - 1e-12;
        if (c + reach > h) mask |= 2u << (2 * k);  /* beyond the plus face */
        if (reach - c > h) mask |= 1u << (2 * k);  /* beyond the minus face */
    }
    return mask;
}

/* Face bit of corner v's face across axis k (see faces_facing). */
static unsigned face_bit(unsigned v, int k)
{
    return 1u << (2 * k + (int)((v >> k) & 1u));
}

/* The edges of box b next to a face in mask (12 at most): start corner and direction (full
 * length). Returns their number. */
static int box_edges(const sim_box_t *b, unsigned mask, double start[12][3], double dir[12][3])
{
    int n = 0;
    for (int k = 0; k < 3; ++k) {
        int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
        double ax[3];
        box_axis(b, k, ax);
        for (unsigned v = 0; v < 8u; ++v) {
            if ((v >> k) & 1u) continue; /* the edge from the corner on the axis's minus side */
            if (!(mask & (face_bit(v, k1) | face_bit(v, k2)))) continue;
            box_corner(b, v, start[n]);
            for (int i = 0; i < 3; ++i) dir[n][i] = b->size_m[k] * ax[i];
            n++;
        }
    }
    return n;
}

/* The smallest squared distance from the corners of a next to a face in mask to box b. */
static double corners_d2(const sim_box_t *a, unsigned mask, const sim_box_t *b)
{
    double best = INFINITY;
    for (unsigned v = 0; v < 8u; ++v) {
        if (!(mask & (face_bit(v, 0) | face_bit(v, 1) | face_bit(v, 2)))) continue;
        double p[3];
        box_corner(a, v, p);
        best = fmin(best, point_box_d2(p, b));
    }
    return best;
}

/* Distance between two boxes that do not overlap: the closest points of two convex polyhedra
 * lie on a vertex of one against the other (vertex-face, -edge, -vertex), or on two edges. A
 * feature of a can hold the closest point only when the direction to b's closest point lies in
 * its normal cone, so b reaches beyond the plane of one of the faces at that feature: the others
 * are skipped (about half of them for two feet side by side). */
static double apart_distance(const sim_box_t *a, const sim_box_t *b)
{
    unsigned ma = faces_facing(a, b), mb = faces_facing(b, a);
    double best = fmin(corners_d2(a, ma, b), corners_d2(b, mb, a));
    double sa[12][3], da[12][3], sb[12][3], db[12][3];
    int na = box_edges(a, ma, sa, da), nb = box_edges(b, mb, sb, db);
    for (int i = 0; i < na; ++i)
        for (int j = 0; j < nb; ++j) best = fmin(best, seg_seg_d2(sa[i], da[i], sb[j], db[j]));
    return sqrt(best);
}

int sim_footsep(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m)
{
    if (!args_ok(a, b, tol_m, sep_m)) return -EINVAL;
    *sep_m = boxes_apart(a, b) ? apart_distance(a, b) : penetration(a, b);
    return 0;
}

/* ---- libccd alone ------------------------------------------------------------------------ */
int sim_footsep_ccd(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m)
{
    if (!args_ok(a, b, tol_m, sep_m)) return -EINVAL;
    ccd_t ccd;
    ccd_setup(&ccd);
    rounded_box_t oa = {a, 0.0}, ob = {b, 0.0};

    if (ccdGJKIntersect(&oa, &ob, &ccd)) {
        *sep_m = penetration(a, b);
        return 0;
    }
    /* Apart: grow a until it touches b. hi = centre distance surely touches (a's grown sphere
     * then contains b's centre). */
    double lo = 0.0, hi = 0.0;
    for (int i = 0; i < 3; ++i) hi += (a->c_m[i] - b->c_m[i]) * (a->c_m[i] - b->c_m[i]);
    hi = sqrt(hi);
    for (unsigned it = 0; it < SIM_FOOTSEP_MAX_ITER && hi - lo > tol_m; ++it) {
        double mid = 0.5 * (lo + hi);
        oa.grow_m = mid;
        if (ccdMPRIntersect(&oa, &ob, &ccd)) hi = mid;
        else lo = mid;
    }
    *sep_m = 0.5 * (lo + hi);
    return 0;
}
