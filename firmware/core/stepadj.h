/* stride — step adjustment: re-plan the footholds from the measured state when the ZMP would
 * leave the foot.
 *
 * The pattern's landings come from the control law (42) applied to the planned COM state. After
 * a push the measured state is not the planned one, and the ankles alone (the stabiliser,
 * stab.h) hold the divergent component of motion only while the ZMP it needs stays inside the
 * foot. In single support, with omega = sqrt(g / z_c), the measured DCM xi = c + cdot / omega
 * against the pattern's xi_ref: the ZMP that would bring the error e = xi - xi_ref back with
 * time constant t_conv_s is p_ref + k e, k = 1 + 1 / (omega t_conv_s) (stab.h). When that point
 * is less than margin_m inside the support foot (or outside it), and |e| is at least e_min_m,
 * the step is adjusted: gait_replan makes the measured state the pattern's from this instant
 * on, and (42) chooses the current swing's landing and the ones after it from it, each inside
 * the limits below. One pattern: the controller and the compensation's look-ahead both sample
 * the re-planned gait_t from then on.
 *
 * Limits of a landing, in the support foot's frame (x along its yaw, y toward the swing leg's
 * side), the landing's yaw kept:
 *  - length: |x| <= max_dx_m;
 *  - lateral: y <= max_sep_m (the centres' distance sideways);
 *  - self-collision: the swing foot's rectangle stays on its own side of the support foot's,
 *    margin_coll_m apart: y >= w/2 + margin_coll_m + (l/2 |sin dyaw| + w/2 |cos dyaw|), l x w
 *    the sole, dyaw the yaws' difference (the legs never cross nor the soles overlap);
 *  - reach: hypot(x, y) <= reach_m (x shortened toward the support foot to meet it).
 * The lateral rule wins over the reach.
 *
 * Units SI, world frame of the pattern (x forward, y left). Numbers: double (the pattern's).
 * Pure, fixed size, caller-owned state; stepadj_limit and stepadj_need are O(1), stepadj_update
 * is O(1) when it does not act and gait_replan's cost when it does. RT-safe.
 */
#ifndef STRIDE_STEPADJ_H
#define STRIDE_STEPADJ_H

#include <errno.h>
#include <stdint.h>

#include "gait.h"

/* Which limits stepadj_limit applied (bit set = the landing was moved by it). */
#define STEPADJ_LIM_LENGTH 0x01u
#define STEPADJ_LIM_LATERAL 0x02u
#define STEPADJ_LIM_COLLISION 0x04u
#define STEPADJ_LIM_REACH 0x08u

typedef struct {
    double omega_per_s;   /* sqrt(g / z_c) of the pattern, > 0 */
    double t_conv_s;      /* the DCM error's wanted time constant (the trigger's k), > 0 */
    double margin_m;      /* the trigger: p_ref + k e less than this inside the foot, >= 0 */
    double e_min_m;       /* the trigger: and |e| at least this, >= 0 (the estimate's noise) */
    double max_u;         /* no adjustment after this fraction of single support, 0..0.75 */
    double min_gap_s;     /* at least this long between two adjustments, >= 0 */
    double max_dx_m;      /* length limit, > 0 */
    double max_sep_m;     /* lateral limit, > the collision rule's minimum for equal yaws */
    double margin_coll_m; /* self-collision margin, >= 0 */
    double reach_m;       /* reach limit, > the collision rule's minimum */
    double foot_length_m; /* the sole (gait_params_t's), > 0 */
    double foot_width_m;
} stepadj_config_t;

typedef struct {
    uint64_t replans;     /* adjustments made */
    uint64_t refused;     /* ticks an adjustment was wanted and gait_replan refused it (-EBUSY:
                             a stop, a start or a pause in the plan, late in the swing) */
    uint64_t limited;     /* landings moved by a limit */
} stepadj_counters_t;

typedef struct {
    stepadj_config_t cfg;
    gait_params_t gp;     /* the support polygon's rectangle (gait_zmp_margin) */
    double k;             /* 1 + 1 / (omega t_conv_s) */
    double t_last_s;      /* the last adjustment's instant (-DBL_MAX: none) */
    unsigned last_flags;  /* STEPADJ_LIM_* of the last adjustment's landings, or-ed */
    stepadj_counters_t cnt;
} stepadj_t;

/* Defaults from the pattern's parameters: t_conv_s 0.15 s and margin_m 0.01 m (as stab.h),
 * e_min_m 0.015 m, max_u 0.6, min_gap_s 0.1 s, max_dx_m 0.35, max_sep_m 0.35, margin_coll_m
 * 0.01, reach_m 0.42 (stepadj.c says why). -EINVAL for NULL or a non-finite or non-positive
 * z_c, g or foot size (cfg untouched). */
int stepadj_default_config(stepadj_config_t *cfg, const gait_params_t *gp);

/* Check the configuration (ranges above), derive k, forget past adjustments. 0 or -EINVAL
 * (s untouched). */
int stepadj_init(stepadj_t *s, const stepadj_config_t *cfg, const gait_params_t *gp);

/* Move land (x, y) to the nearest foothold within the limits above for a swing of swing_leg
 * (0 left, 1 right) from the support foot sup. Returns the STEPADJ_LIM_* applied (0: land
 * untouched). Finite input is the caller's (the pattern's feet). O(1). */
unsigned stepadj_limit(const stepadj_config_t *cfg, const gait_foot_t *sup, unsigned swing_leg,
                       gait_foot_t *land);

/* 1 when the measured COM (c_m, v_mps: x, y) says the ZMP would leave the support foot of the
 * pattern's sample p (single support only; the rule above), else 0 (also for a non-finite
 * input or a sample not in single support). O(1). */
int stepadj_need(const stepadj_t *s, const gait_sample_t *p, const double c_m[2],
                 const double v_mps[2]);

/* One tick at p->t_s: when stepadj_need says so, p's single support is before max_u and
 * min_gap_s has passed, re-plan g from (c_m, v_mps) (gait_replan with stepadj_limit). Returns
 * 1 re-planned (the caller samples g again at p->t_s), 0 nothing to do or gait_replan refused
 * (-EBUSY, counted), -EINVAL NULL or gait_replan's -EINVAL (nothing changed). */
int stepadj_update(stepadj_t *s, gait_t *g, const gait_sample_t *p, const double c_m[2],
                   const double v_mps[2]);

#endif /* STRIDE_STEPADJ_H */
