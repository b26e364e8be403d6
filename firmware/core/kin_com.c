/* stride — whole-body centre of mass (contract in kin_com.h). */
#include "kin_impl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>

/* Mass-weighted sum of one leg's link COMs (world) added to acc; returns the leg's mass. */
static double leg_com_acc(const robot_t *rb, robot_leg_t leg, const kin_leg_frames_t *fr,
                          double acc[3])
{
    double m = 0.0;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        const robot_link_t *ln = &rb->leg[k];
        double c[3] = { ln->com_m[0], side_y(leg, ln->com_m[1]), ln->com_m[2] };
        double w[3];
        kin_rot_apply(&fr->link[k].R, c, w);
        for (unsigned i = 0; i < 3u; i++) {
            acc[i] += ln->mass_kg * (fr->link[k].p_m[i] + w[i]);
        }
        m += ln->mass_kg;
    }
    return m;
}

static void body_com_core(const robot_t *rb, const kin_pose_t *pelvis,
                          const kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com[3])
{
    double acc[3], w[3];
    kin_rot_apply(&pelvis->R, rb->body.com_m, w);
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] = rb->body.mass_kg * (pelvis->p_m[i] + w[i]);
    }
    double m = rb->body.mass_kg;
    m += leg_com_acc(rb, ROBOT_LEFT, &fr[0], acc);
    m += leg_com_acc(rb, ROBOT_RIGHT, &fr[1], acc);
    for (unsigned i = 0; i < 3u; i++) {
        com[i] = acc[i] / m;
    }
}

int kin_body_com(const robot_t *rb, const kin_pose_t *pelvis,
                 const double q_rad[STRIDE_NUM_JOINTS], double com_m[3])
{
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    if (com_m == NULL || kin_legs_fk(rb, pelvis, q_rad, fr) != 0) {
        return -EINVAL;
    }
    body_com_core(rb, pelvis, fr, com_m);
    return 0;
}

int kin_body_com_frames(const robot_t *rb, const kin_pose_t *pelvis,
                        const kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com_m[3])
{
    if (rb == NULL || pelvis == NULL || fr == NULL || com_m == NULL || !kin_pose_valid(pelvis)) {
        return -EINVAL;
    }
    body_com_core(rb, pelvis, fr, com_m);
    return 0;
}
