/* stride — inverse dynamics of the reference motion (contract in invdyn.h). */
#include "invdyn.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

static int finite3(const double v[3])
{
    return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]);
}

static int posture_ok(const kin_pose_t *pelvis, const double q[STRIDE_NUM_JOINTS])
{
    unsigned i, j;
    if (!finite3(pelvis->p_m)) return 0;
    for (i = 0; i < 3u; i++)
        for (j = 0; j < 3u; j++)
            if (!isfinite(pelvis->R.m[i][j])) return 0;
    for (j = 0; j < STRIDE_NUM_JOINTS; j++)
        if (!isfinite(q[j])) return 0;
    return 1;
}

/* A leg link's COM offset in its own frame (the right leg mirrors the table in y). */
static void link_offset(const robot_t *rb, unsigned leg, unsigned k, double c[3])
{
    c[0] = rb->leg[k].com_m[0];
    c[1] = leg == (unsigned)ROBOT_RIGHT ? -rb->leg[k].com_m[1] : rb->leg[k].com_m[1];
    c[2] = rb->leg[k].com_m[2];
}

/* Link COMs from the legs' frames. */
static void coms_from_frames(const robot_t *rb, const kin_pose_t *pelvis,
                             const kin_leg_frames_t fr[STRIDE_NUM_LEGS], invdyn_links_t *pos_m)
{
    unsigned l, k, i;
    double w[3];
    kin_rot_apply(&pelvis->R, rb->body.com_m, w);
    for (i = 0; i < 3u; i++) pos_m->v[0][i] = pelvis->p_m[i] + w[i];
    for (k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        /* off its joint or not, the same in both legs (the mirror keeps zeros) */
        const double *ct = rb->leg[k].com_m;
        const int off = fabs(ct[0]) + fabs(ct[1]) + fabs(ct[2]) > 0.0;
        for (l = 0; l < STRIDE_NUM_LEGS; l++) {
            double *o = pos_m->v[1u + STRIDE_JOINTS_PER_LEG * l + k];
            if (off) {
                double c[3];
                link_offset(rb, l, k, c);
                kin_rot_apply(&fr[l].link[k].R, c, w);
                for (i = 0; i < 3u; i++) o[i] = fr[l].link[k].p_m[i] + w[i];
            } else {
                for (i = 0; i < 3u; i++) o[i] = fr[l].link[k].p_m[i]; /* COM on the joint */
            }
        }
    }
}

/* 1 if every entry of the n poses is finite, from their sum: a NaN or an infinity anywhere
 * makes it NaN or infinite. (Entries so large that the sum overflows, near 1e308, are refused
 * too; no pose of a robot has them.) */
static int poses_finite(const kin_pose_t *p, unsigned n)
{
    double sum = 0.0;
    unsigned k, i, j;
    for (k = 0; k < n; k++) {
        for (i = 0; i < 3u; i++) {
            sum += p[k].p_m[i];
            for (j = 0; j < 3u; j++) sum += p[k].R.m[i][j];
        }
    }
    return isfinite(sum);
}

/* 1 if the pelvis and every leg frame (soles, links) are finite. */
static int frames_finite(const kin_pose_t *pelvis, const kin_leg_frames_t fr[STRIDE_NUM_LEGS])
{
    unsigned l;
    if (!poses_finite(pelvis, 1u)) return 0;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        if (!poses_finite(&fr[l].sole, 1u) || !poses_finite(fr[l].link, STRIDE_JOINTS_PER_LEG))
            return 0;
    }
    return 1;
}

int invdyn_link_coms_from_frames(const robot_t *rb, const kin_pose_t *pelvis,
                                 const kin_leg_frames_t fr[STRIDE_NUM_LEGS], invdyn_links_t *pos_m)
{
    if (rb == NULL || pelvis == NULL || fr == NULL || pos_m == NULL || !frames_finite(pelvis, fr))
        return -EINVAL;
    coms_from_frames(rb, pelvis, fr, pos_m);
    return 0;
}

int invdyn_posture_from_frames(const robot_t *rb, const kin_pose_t *pelvis,
                               const kin_leg_frames_t fr[STRIDE_NUM_LEGS], invdyn_posture_t *out)
{
    if (rb == NULL || pelvis == NULL || fr == NULL || out == NULL || !frames_finite(pelvis, fr))
        return -EINVAL;
    out->pelvis = *pelvis;
    if (fr != out->leg) {
        out->leg[0] = fr[0];
        out->leg[1] = fr[1];
    }
    coms_from_frames(rb, pelvis, out->leg, &out->com_m);
    return 0;
}

int invdyn_posture(const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], invdyn_posture_t *out)
{
    int err;
    if (rb == NULL || pelvis == NULL || q_rad == NULL || out == NULL) return -EINVAL;
    if (!posture_ok(pelvis, q_rad)) return -EINVAL;
    err = kin_legs_fk(rb, pelvis, q_rad, out->leg);
    if (err) return err;
    out->pelvis = *pelvis;
    coms_from_frames(rb, pelvis, out->leg, &out->com_m);
    return 0;
}

int invdyn_link_coms(const robot_t *rb, const kin_pose_t *pelvis,
                     const double q_rad[STRIDE_NUM_JOINTS], invdyn_links_t *pos_m)
{
    invdyn_posture_t ps;
    int err;
    if (pos_m == NULL) return -EINVAL;
    err = invdyn_posture(rb, pelvis, q_rad, &ps);
    if (err) return err;
    *pos_m = ps.com_m;
    return 0;
}

int invdyn_torques(const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], const invdyn_links_t *acc_mps2,
                   unsigned support, const double zmp_m[2], double tau_Nm[STRIDE_NUM_JOINTS])
{
    invdyn_posture_t ps;
    int err = invdyn_posture(rb, pelvis, q_rad, &ps);
    if (err) return err;
    return invdyn_torques_posture(rb, &ps, acc_mps2, support, zmp_m, tau_Nm);
}

/* The force each link needs, m (acc + g e_z) (acc NULL: m g e_z), and the ground's total. */
static void link_forces(const robot_t *rb, const invdyn_links_t *acc_mps2,
                        double force[INVDYN_LINKS][3], double f_tot[3])
{
    const double g = STRIDE_GRAVITY_MPS2;
    unsigned i, k = 0u;
    f_tot[0] = f_tot[1] = f_tot[2] = 0.0;
    for (i = 0; i < INVDYN_LINKS; i++) {
        /* link i: the body, then each leg's links in order (k counts them without a division) */
        const double m = i == 0u ? rb->body.mass_kg : rb->leg[k].mass_kg;
        if (i > 0u) k = k + 1u == STRIDE_JOINTS_PER_LEG ? 0u : k + 1u;
        if (acc_mps2 != NULL) {
            force[i][0] = m * acc_mps2->v[i][0];
            force[i][1] = m * acc_mps2->v[i][1];
            force[i][2] = m * (acc_mps2->v[i][2] + g);
        } else {
            force[i][0] = 0.0;
            force[i][1] = 0.0;
            force[i][2] = m * g;
        }
        f_tot[0] += force[i][0];
        f_tot[1] += force[i][1];
        f_tot[2] += force[i][2];
    }
}

/* Leg l's six torques into tau (global joint order), from the foot up: the distal links' needs
 * less the ground's push fl at point. With mom = sum over the distal links of p_i x f_i - p_F x F
 * and fsum = sum f_i - F, the moment about the joint origin o is sum (p_i - o) x f_i -
 * (p_F - o) x F = mom - o x fsum. Each torque is added to *sum (the finiteness witness). */
static void leg_torques(const robot_t *rb, unsigned l, const kin_leg_frames_t *fr,
                        const invdyn_links_t *pos, const double force[INVDYN_LINKS][3],
                        const double point[3], const double fl[3],
                        double tau[STRIDE_NUM_JOINTS], double *sum)
{
    double mom[3], fsum[3];
    unsigned i, k;
    kin_cross(point, fl, mom);
    for (i = 0; i < 3u; i++) {
        mom[i] = -mom[i];
        fsum[i] = -fl[i];
    }
    for (k = STRIDE_JOINTS_PER_LEG; k-- > 0u;) {
        unsigned li = 1u + STRIDE_JOINTS_PER_LEG * l + k, j = STRIDE_JOINTS_PER_LEG * l + k;
        const double *o = fr->link[k].p_m;
        double pxf[3], oxf[3], axis[3];
        kin_cross(pos->v[li], force[li], pxf);
        for (i = 0; i < 3u; i++) {
            mom[i] += pxf[i];
            fsum[i] += force[li][i];
        }
        kin_cross(o, fsum, oxf);
        kin_rot_apply(&fr->link[k].R, rb->joint[j].axis, axis);
        tau[j] = axis[0] * (mom[0] - oxf[0]) + axis[1] * (mom[1] - oxf[1]) +
                 axis[2] * (mom[2] - oxf[2]);
        *sum += tau[j];
    }
}

int invdyn_torques_posture(const robot_t *rb, const invdyn_posture_t *ps,
                           const invdyn_links_t *acc_mps2, unsigned support, const double zmp_m[2],
                           double tau_Nm[STRIDE_NUM_JOINTS])
{
    double force[INVDYN_LINKS][3];
    double f_tot[3], share[STRIDE_NUM_LEGS], point[STRIDE_NUM_LEGS][3];
    double tau[STRIDE_NUM_JOINTS], sum = 0.0;
    unsigned i, l;
    if (rb == NULL || ps == NULL || zmp_m == NULL || tau_Nm == NULL || support > 2u ||
        !isfinite(zmp_m[0]) || !isfinite(zmp_m[1]))
        return -EINVAL;
    if (acc_mps2 != NULL) {
        /* all finite iff their sum is (as poses_finite) */
        for (i = 0; i < INVDYN_LINKS; i++) sum += acc_mps2->v[i][0] + acc_mps2->v[i][1] + acc_mps2->v[i][2];
        if (!isfinite(sum)) return -EINVAL;
    }
    link_forces(rb, acc_mps2, force, f_tot);
    /* where the ground pushes, and how much on each foot */
    kin_ground_split(ps->leg, support, zmp_m, share, point);
    sum = 0.0;
    for (l = 0; l < STRIDE_NUM_LEGS; l++) {
        double fl[3];
        for (i = 0; i < 3u; i++) fl[i] = share[l] * f_tot[i];
        leg_torques(rb, l, &ps->leg[l], &ps->com_m, (const double(*)[3])force, point[l], fl, tau,
                    &sum);
    }
    if (!isfinite(sum)) return -EINVAL;
    for (i = 0; i < STRIDE_NUM_JOINTS; i++) tau_Nm[i] = tau[i];
    return 0;
}
