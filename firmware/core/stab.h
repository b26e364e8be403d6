/* stride — the stabiliser: feedback on the LIPM's divergent component of motion (the DCM, or
 * capture point) that moves the ZMP inside the support polygon.
 *
 * The LIPM cddot = omega^2 (c - p), omega = sqrt(g / z_c), splits into the convergent c - xi
 * and the divergent xi = c + cdot / omega, with xi_dot = omega (xi - p). The pattern's own DCM
 * xi_ref = c_ref + cdot_ref / omega obeys it with p_ref, so the error e = xi - xi_ref obeys
 * e_dot = omega (e - dp) for a ZMP moved by dp. The law dp = k e gives
 * e_dot = -omega (k - 1) e: the error decays with time constant t_conv_s for
 *
 *     k = 1 + 1 / (omega t_conv_s)
 *
 * (k = 1 only holds the error, k < 1 lets it diverge). The ZMP p_ref + dp is then clamped to
 * the support polygon shrunk by margin_m: the stance foot's rectangle (foot_length_m x
 * foot_width_m, yawed with the foot) in single support, the convex hull of both rectangles in
 * double support. What does not fit, r = k e - dp_clamped, is the part the ankles cannot do:
 * with hip_max_Nm > 0 it becomes a torque on the torso (the hip strategy: a rate of change of
 * angular momentum Ldot about the COM moves the centroidal moment pivot by Ldot / (m g), so
 * Ldot_y = m g r_x, Ldot_x = -m g r_y), saturated to hip_max_Nm per axis; the rest is left
 * (STAB_FLAG_SATURATED) for a step adjustment.
 *
 * Frames: the pattern's world frame (x forward, y left, floor z = 0), horizontal axes only. Units
 * SI. Numbers: double (the estimate and the pattern are). Pure, fixed size, caller-owned state,
 * no allocation; stab_update is RT-safe with fixed cost (a hull of eight points at most).
 */
#ifndef STRIDE_STAB_H
#define STRIDE_STAB_H

#include <errno.h>
#include <stdint.h>

#include "gait.h"
#include "stride_config.h"

/* Flags of the last stab_update (bit set = happened). */
#define STAB_FLAG_BAD_INPUT 0x01u /* a non-finite estimate, reference or foot: no correction */
#define STAB_FLAG_CLAMPED 0x02u   /* the wanted ZMP was outside the shrunk support polygon */
#define STAB_FLAG_HIP 0x04u       /* part of the rest went to the torso (hip strategy) */
#define STAB_FLAG_SATURATED 0x08u /* something was left over: the hip cap was reached or off */

typedef struct {
    double omega_per_s;   /* sqrt(g / z_c) of the pattern's LIPM, > 0 */
    double t_conv_s;      /* DCM error time constant, > 0 */
    double margin_m;      /* the corrected ZMP stays this far inside the polygon, >= 0 and less
                             than half the foot's width */
    double foot_length_m; /* the sole's rectangle (gait_params_t's), > 0 */
    double foot_width_m;
    double mass_kg;       /* the whole robot's mass (the hip strategy's m g), > 0 */
    double g_mps2;        /* > 0 */
    double hip_max_Nm;    /* torso torque cap per axis, >= 0 (0: no hip strategy) */
} stab_config_t;

typedef struct {
    double xi_m[2];       /* the measured DCM */
    double xi_ref_m[2];   /* the pattern's */
    double dp_want_m[2];  /* k (xi - xi_ref) */
    double dp_m[2];       /* the correction applied: zmp_m - the pattern's ZMP */
    double zmp_m[2];      /* the ZMP to realise (inside the shrunk polygon) */
    double ldot_Nm[2];    /* the torso's rate of angular momentum wanted about x and y (world) */
    unsigned flags;       /* STAB_FLAG_* */
} stab_out_t;

typedef struct {
    uint64_t updates;     /* stab_update calls with a correction */
    uint64_t bad_input;   /* calls refused for a non-finite input */
    uint64_t clamped;     /* ticks clamped to the polygon */
    uint64_t saturated;   /* ticks with a rest left over */
} stab_counters_t;

typedef struct {
    stab_config_t cfg;
    double k;             /* 1 + 1 / (omega t_conv_s) */
    stab_counters_t cnt;
    /* the last support polygon and what it was built from (the support and the supporting
     * feet's x, y, yaw): the feet stand still through a support, so it is built once a phase */
    int poly_ok, poly_n;
    gait_support_t poly_support;
    double poly_feet[STRIDE_NUM_LEGS][3];
    double poly[8][2];
} stab_t;

/* Defaults from the pattern's parameters (omega from g and z_c, the foot's rectangle) and the
 * robot's mass: t_conv_s 0.15 s, margin_m 0.01 m, hip_max_Nm 0 (stab.c says why). Writes
 * nothing and returns -EINVAL for NULL, a non-finite or non-positive z_c, g or mass. */
int stab_default_config(stab_config_t *cfg, const gait_params_t *gp, double mass_kg);

/* Check the configuration and derive the gain. Returns 0, or -EINVAL for NULL or a
 * configuration out of the ranges above (s untouched). */
int stab_init(stab_t *s, const stab_config_t *cfg);

/* One tick. c_m, cdot_mps: the estimated COM and its velocity (x, y); c_ref_m, cdot_ref_mps:
 * the reference they should follow; p: the pattern's sample (its ZMP, support and feet).
 * Returns 0 with out filled; for a non-finite input -EDOM with out holding no correction (the
 * pattern's ZMP, dp = 0, ldot = 0, STAB_FLAG_BAD_INPUT); -EINVAL for a NULL argument or a
 * support state out of range (nothing written). RT-safe, fixed cost (the support polygon
 * built when the support or a supporting foot changes, kept otherwise). */
int stab_update(stab_t *s, const double c_m[2], const double cdot_mps[2], const double c_ref_m[2],
                const double cdot_ref_mps[2], const gait_sample_t *p, stab_out_t *out);

/* The support polygon of p shrunk by margin_m, as a convex polygon, counter-clockwise: writes
 * up to 8 corners into xy and returns their count (4 in single support), or -EINVAL for NULL or
 * a support out of range. RT-safe. */
int stab_support_polygon(const stab_config_t *cfg, const gait_sample_t *p, double xy[8][2]);

#endif /* STRIDE_STAB_H */
