/* stride — joint PD: tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff, saturated.
 *
 * Per joint, per tick, in double (the rest of the core computes in double; the cost is a
 * handful of flops). Pure and RT-safe: O(1), no globals, no I/O. Never returns a NaN: a
 * non-finite input or gain gives tau = 0 and an error status (a stale or corrupt measurement
 * must not kick a joint), and |tau| <= tau_max_Nm always.
 *
 * Signs: q_ref > q gives tau > 0 (drives the joint towards the reference along its positive
 * direction, robot.h's right-hand rule), qd_ref > qd likewise.
 */
#ifndef STRIDE_PD_H
#define STRIDE_PD_H

/* Gains of one joint. kp, kd >= 0; tau_max_Nm > 0 is the saturation (the joint's limit). */
typedef struct {
    double kp_Nm_per_rad;
    double kd_Nms_per_rad;
    double tau_max_Nm;
} pd_gains_t;

/* Status values written by pd_torque (besides the negative errno). */
#define PD_OK 0
#define PD_SAT_HIGH 1  /* the sum exceeded +tau_max_Nm: tau = +tau_max_Nm */
#define PD_SAT_LOW 2   /* the sum was below -tau_max_Nm: tau = -tau_max_Nm */

/* The PD torque of one joint, saturated to +-g->tau_max_Nm.
 * *status (may be NULL): PD_OK, PD_SAT_HIGH / PD_SAT_LOW when saturated (so "status != 0"
 * means "not the plain PD value"), or -EINVAL (tau = 0) for a NULL gains pointer, a non-finite
 * input, a non-finite or negative gain, or tau_max_Nm not finite or <= 0. RT-safe, O(1). */
double pd_torque(const pd_gains_t *g, double q_ref_rad, double qd_ref_rad_s, double q_rad,
                 double qd_rad_s, double tau_ff_Nm, int *status);

#endif /* STRIDE_PD_H */
