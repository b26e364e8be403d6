/* stride simulator — foot clearance by libccd (see sim_footsep.h). */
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

int sim_footsep(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m)
{
    if (!a || !b || !sep_m || !box_ok(a) || !box_ok(b) || !isfinite(tol_m) || !(tol_m > 0.0))
        return -EINVAL;
    ccd_t ccd;
    CCD_INIT(&ccd);
    ccd.support1 = box_support;
    ccd.support2 = box_support;
    ccd.center1 = box_centre;
    ccd.center2 = box_centre;
    ccd.max_iterations = 1000;
    ccd.dist_tolerance = (ccd_real_t)1e-12;
    ccd.mpr_tolerance = (ccd_real_t)1e-9;
    ccd.epa_tolerance = (ccd_real_t)1e-9;
    rounded_box_t oa = {a, 0.0}, ob = {b, 0.0};

    if (ccdGJKIntersect(&oa, &ob, &ccd)) {
        ccd_real_t depth = 0;
        ccd_vec3_t dir, pos;
        if (ccdMPRPenetration(&oa, &ob, &ccd, &depth, &dir, &pos) == 0) *sep_m = -(double)depth;
        else *sep_m = 0.0;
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
