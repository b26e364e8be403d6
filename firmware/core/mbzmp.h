/* stride — compensation of the legs' dynamics in the COM reference.
 *
 * The COM offset Dc(t) (world x, y, m) that brings the multibody ZMP of the reference motion
 * (13 point masses) back onto the pattern's LIPM ZMP: the two-sided exponential filter of their
 * difference Dp, sampled every MBZMP_DT_S from the controller's own pattern MBZMP_AHEAD_S ahead
 * of t. Derivation, windows and the commitment rule that sharing the pattern implies:
 * firmware/DESIGN.md sections 8 and 7.5.
 *
 * Cost: one look-ahead sample (pattern + COM tracking + 12-joint FK) every MBZMP_DT_S, at most
 * MBZMP_MAX_SAMPLES_PER_CALL per call; a window sum when t enters a new grid cell. RT-safe: no
 * heap, no I/O. Double precision like the rest of the core.
 */
#ifndef STRIDE_MBZMP_H
#define STRIDE_MBZMP_H

#include <stdint.h>
#include "gait.h"
#include "invdyn.h"
#include "kin.h"
#include "robot.h"
#include "stride_config.h"

#define MBZMP_DT_S 0.005
#define MBZMP_AHEAD_S 0.8
#define MBZMP_BEHIND_S 0.8
#define MBZMP_RING 336u /* >= (AHEAD + BEHIND) / DT + 4 */
/* Filter windows, in grid samples. The window ahead stops short of the look-ahead's reach so
 * that every grid value is computed from a complete window (its far end known when it is
 * first needed): a value that lacked its last samples would differ from its neighbour's by
 * tens of micrometres, enough for a kink that the PD feed-forward would feel. */
#define MBZMP_WIN_BEHIND 150u
#define MBZMP_WIN_AHEAD 150u /* + 2 for the spline's far point, + 1 for Dp's own lag */
#define MBZMP_MAX_SAMPLES_PER_CALL 2u

STRIDE_STATIC_ASSERT(MBZMP_WIN_BEHIND == MBZMP_WIN_AHEAD &&
                     MBZMP_RING >= MBZMP_WIN_BEHIND + MBZMP_WIN_AHEAD + 4u &&
                     MBZMP_WIN_AHEAD + 4u <= 160u /* AHEAD / DT = 160 grid samples */, mbzmp_windows);
/* The ring holds both windows; their lengths are AHEAD / DT and BEHIND / DT. */

typedef struct {
    const robot_t *robot;
    gait_t *look;              /* the controller's pattern (not owned), sampled ahead */
    kin_tracker_t kin;
    double t0_s;               /* grid origin: the walk's start */
    double z_eff_m;            /* height at which a COM shift acts (see mbzmp.c) */
    double w_rad_s;            /* sqrt(g / z_eff) */
    double mass_kg[INVDYN_LINKS];
    uint32_t k_next;           /* next grid index to sample */
    invdyn_links_t pos[3];     /* link COMs at grid k_next-3 .. k_next-1 (oldest first) */
    double lipm_zmp[2][2];     /* pattern ZMP c - c_dd/w^2 at grid k_next-2, k_next-1 */
    double dp[MBZMP_RING][2];  /* Dp at grid index k, stored at k % MBZMP_RING */
    uint32_t n_dp;             /* Dp known for grid indices 0 .. n_dp-1 */
    double max_dp_m;           /* largest |Dp| seen (diagnostics) */
    double weight[MBZMP_WIN_BEHIND + 1u]; /* exp(-w j DT) */
    int64_t cache_k;           /* the grid cell whose end values are cached */
    double cache_v[4][2];      /* the correction at grid cache_k - 1 .. cache_k + 2 */
    int cache_valid;
} mbzmp_t;

/* The COM-tracking target of a pattern sample, as the controller walks it: the pattern's COM
 * (x, y) plus off_m (may be NULL), the robot table's pelvis height, an upright pelvis facing the
 * body yaw, both soles flat at the pattern's feet. Pure. */
void mbzmp_track_target(const robot_t *r, const gait_sample_t *p, const double off_m[2],
                        kin_track_target_t *tgt);

/* Start the compensation for the pattern g, the one the controller walks (kept by pointer:
 * g must outlive m; steps pushed to g later are seen when the look-ahead reaches them); t0 is
 * the walk's start. Call at start-up. Returns 0, or -EINVAL for NULL / non-finite t0 /
 * z_c <= 0 / g <= 0, or kin_tracker_init's error. */
int mbzmp_init(mbzmp_t *m, const robot_t *robot, gait_t *g, double t0_s);

/* Advance the look-ahead to cover t_s + MBZMP_AHEAD_S (at most MBZMP_MAX_SAMPLES_PER_CALL
 * samples; call every tick). Before t0 - AHEAD it does nothing. Returns 0, or the pattern's /
 * kinematics' negative errno (the sample is then treated as Dp = 0 and counted). RT-safe. */
int mbzmp_update(mbzmp_t *m, double t_s);

/* The COM correction Dc at t_s (world x, y; add it to the pattern's COM). Zero before the walk.
 * Between the grid points it is the Catmull-Rom spline of the filter's values there, each grid
 * point evaluated once with the Dp known then: continuous, with a continuous rate.
 * RT-safe, O(MBZMP_RING) when t enters a new grid cell, O(1) otherwise. */
void mbzmp_offset(mbzmp_t *m, double t_s, double off_m[2]);

/* Dp at the grid point nearest t_s, if known (diagnostics, tests): 0 if known, -EAGAIN if not. */
int mbzmp_dp_at(const mbzmp_t *m, double t_s, double dp_m[2]);

#endif /* STRIDE_MBZMP_H */
