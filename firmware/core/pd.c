/* stride — joint PD (contract in pd.h). */
#include "pd.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

int pd_torque(const pd_gains_t *g, double q_ref_rad, double qd_ref_rad_s, double q_rad,
              double qd_rad_s, double tau_ff_Nm, double *tau_Nm, int *sat)
{
    int st = PD_OK, err = 0;
    double tau = 0.0;

    if (g == NULL || tau_Nm == NULL || !isfinite(g->kp_Nm_per_rad) ||
        !isfinite(g->kd_Nms_per_rad) || !isfinite(g->tau_max_Nm) || g->kp_Nm_per_rad < 0.0 ||
        g->kd_Nms_per_rad < 0.0 || !(g->tau_max_Nm > 0.0) || !isfinite(q_ref_rad) ||
        !isfinite(qd_ref_rad_s) || !isfinite(q_rad) || !isfinite(qd_rad_s) ||
        !isfinite(tau_ff_Nm)) {
        err = -EINVAL;
    } else {
        tau = g->kp_Nm_per_rad * (q_ref_rad - q_rad) + g->kd_Nms_per_rad * (qd_ref_rad_s - qd_rad_s) +
              tau_ff_Nm;
        /* finite inputs can still overflow: +-inf saturates below, inf - inf is refused */
        if (isnan(tau)) {
            tau = 0.0;
            err = -EINVAL;
        } else if (tau > g->tau_max_Nm) {
            tau = g->tau_max_Nm;
            st = PD_SAT_HIGH;
        } else if (tau < -g->tau_max_Nm) {
            tau = -g->tau_max_Nm;
            st = PD_SAT_LOW;
        }
    }
    if (tau_Nm != NULL) {
        *tau_Nm = tau;
    }
    if (sat != NULL) {
        *sat = st;
    }
    return err;
}
