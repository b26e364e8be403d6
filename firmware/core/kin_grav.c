/* stride — gravity torques of a posture (contract in kin_grav.h). */
#include "kin_impl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

/* The ground force F = M (g e_z + com_acc) (com_acc may be NULL) and each foot's share of it
 * and point of application (kin_ground_split). */
static void ground_force(const robot_t *rb, const kin_leg_frames_t fr[STRIDE_NUM_LEGS],
                         unsigned support, const double zmp_m[2], const double *com_acc_mps2,
                         double f_tot[3], double share[STRIDE_NUM_LEGS],
                         double point[STRIDE_NUM_LEGS][3])
{
    double m_all = rb->body.mass_kg;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        m_all += 2.0 * rb->leg[k].mass_kg;
    }
    const double g = STRIDE_GRAVITY_MPS2;
    f_tot[0] = 0.0;
    f_tot[1] = 0.0;
    f_tot[2] = m_all * g;
    if (com_acc_mps2 != NULL) {
        for (unsigned i = 0; i < 3u; i++) {
            f_tot[i] += m_all * com_acc_mps2[i];
        }
    }
    kin_ground_split(fr, support, zmp_m, share, point);
}

/* One leg's six torques (tau[0..6), joint order) from its frames f, its ground force fl at
 * point: from the foot up, each joint holds the links below it and the ground force. */
static void leg_torques(const robot_t *rb, robot_leg_t leg, const kin_leg_frames_t *f,
                        const double point[3], const double fl[3],
                        double tau[STRIDE_JOINTS_PER_LEG])
{
    const double gv[3] = { 0.0, 0.0, -STRIDE_GRAVITY_MPS2 };
    double mc[3] = { 0.0, 0.0, 0.0 }; /* sum of m c over the links from k down */
    double m = 0.0;
    for (unsigned kk = STRIDE_JOINTS_PER_LEG; kk-- > 0u;) {
        const robot_link_t *ln = &rb->leg[kk];
        double c[3] = { ln->com_m[0], side_y(leg, ln->com_m[1]), ln->com_m[2] };
        double w[3];
        kin_rot_apply(&f->link[kk].R, c, w);
        for (unsigned i = 0; i < 3u; i++) {
            mc[i] += ln->mass_kg * (f->link[kk].p_m[i] + w[i]);
        }
        m += ln->mass_kg;
        /* moment about joint kk's origin o of the distal weights and the ground force:
         * (sum m c - m o) x g + (p - o) x F */
        const double *o = f->link[kk].p_m;
        double r_w[3], r_f[3], mw[3], mf[3], axis[3];
        for (unsigned i = 0; i < 3u; i++) {
            r_w[i] = mc[i] - m * o[i];
            r_f[i] = point[i] - o[i];
        }
        kin_cross(r_w, gv, mw);
        kin_cross(r_f, fl, mf);
        kin_rot_apply(&f->link[kk].R, rb->joint[robot_joint_index(leg, (robot_joint_kind_t)kk)].axis,
                      axis);
        tau[kk] = -(axis[0] * (mw[0] + mf[0]) + axis[1] * (mw[1] + mf[1]) + axis[2] * (mw[2] + mf[2]));
    }
}

int kin_gravity_torques(const robot_t *rb, const kin_pose_t *pelvis,
                        const double q_rad[STRIDE_NUM_JOINTS], unsigned support,
                        const double zmp_m[2], const double com_acc_mps2[3],
                        double tau_Nm[STRIDE_NUM_JOINTS])
{
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    if (zmp_m == NULL || tau_Nm == NULL || support > 2u || !isfinite(zmp_m[0]) ||
        !isfinite(zmp_m[1]) || (com_acc_mps2 != NULL && !finite3(com_acc_mps2)) ||
        kin_legs_fk(rb, pelvis, q_rad, fr) != 0) {
        return -EINVAL;
    }

    double f_tot[3], share[STRIDE_NUM_LEGS], point[STRIDE_NUM_LEGS][3];
    ground_force(rb, fr, support, zmp_m, com_acc_mps2, f_tot, share, point);
    double tau[STRIDE_NUM_JOINTS];
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        double fl[3] = { share[l] * f_tot[0], share[l] * f_tot[1], share[l] * f_tot[2] };
        leg_torques(rb, (robot_leg_t)l, &fr[l], point[l], fl, &tau[l * STRIDE_JOINTS_PER_LEG]);
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        tau_Nm[j] = tau[j];
    }
    return 0;
}
