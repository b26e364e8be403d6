/* stride — joint PD: tau = kp (q_ref - q) + kd (qd_ref - qd) + tau_ff, saturated.
 *
 * Per joint, per tick, in double (the rest of the core computes in double; the cost is a
 * handful of flops). Pure and RT-safe: O(1), no globals, no I/O. Never returns a NaN: a
 * non-finite input or gain gives tau = 0 and an error (a stale or corrupt measurement must
 * not kick a joint), and |tau| <= tau_max_Nm always.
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

/* Saturation flags written by pd_torque (never an error: errors are its return value). */
#define PD_OK 0
#define PD_SAT_HIGH 1  /* the sum exceeded +tau_max_Nm: tau = +tau_max_Nm */
#define PD_SAT_LOW 2   /* the sum was below -tau_max_Nm: tau = -tau_max_Nm */

/* The PD torque of one joint, saturated to +-g->tau_max_Nm, into *tau_Nm.
 * Returns 0, or -EINVAL (*tau_Nm = 0 when tau_Nm is not NULL) for a NULL gains or output
 * pointer, a non-finite input, a non-finite or negative gain, or tau_max_Nm not finite or <= 0.
 * *sat (may be NULL): PD_SAT_HIGH / PD_SAT_LOW when the torque was saturated, else PD_OK (also
 * on an error), so a caller counting saturations never counts an error. RT-safe, O(1). */
int pd_torque(const pd_gains_t *g, double q_ref_rad, double qd_ref_rad_s, double q_rad,
              double qd_rad_s, double tau_ff_Nm, double *tau_Nm, int *sat);

#endif /* STRIDE_PD_H */
