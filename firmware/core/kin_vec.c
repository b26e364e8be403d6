/* stride — rotations (contract in kin_vec.h), and the input
 * checks the kinematics files share (kin_impl.h): one copy, out of the hot paths. */
#include "kin_impl.h"

/* A finite proper rotation: R^T R = I to 1e-6 and det R > 0. No separate finiteness test: the
 * diagonal of R^T R holds every entry squared, so a NaN or an infinity anywhere (or an entry
 * whose square overflows) makes one of them NaN or infinite, which the test refuses. */
int kin_rot_valid(const kin_rot_t *R)
{
    for (unsigned i = 0; i < 3u; i++) {
        for (unsigned j = i; j < 3u; j++) { /* R^T R is symmetric: its upper triangle */
            double d = R->m[0][i] * R->m[0][j] + R->m[1][i] * R->m[1][j] + R->m[2][i] * R->m[2][j];
            double e = (i == j) ? d - 1.0 : d;
            if (!(fabs(e) <= 1e-6)) {
                return 0;
            }
        }
    }
    double det = R->m[0][0] * (R->m[1][1] * R->m[2][2] - R->m[1][2] * R->m[2][1]) -
                 R->m[0][1] * (R->m[1][0] * R->m[2][2] - R->m[1][2] * R->m[2][0]) +
                 R->m[0][2] * (R->m[1][0] * R->m[2][1] - R->m[1][1] * R->m[2][0]);
    return det > 0.0;
}

int kin_pose_valid(const kin_pose_t *p)
{
    return finite3(p->p_m) && kin_rot_valid(&p->R);
}

void kin_rot_rpy(double roll_rad, double pitch_rad, double yaw_rad, kin_rot_t *R)
{
    double c, s;
    rot_identity(R);
    cos_sin(yaw_rad, &c, &s);
    kin_rot_mul_z(R, c, s, R);
    cos_sin(pitch_rad, &c, &s);
    kin_rot_mul_y(R, c, s, R);
    cos_sin(roll_rad, &c, &s);
    kin_rot_mul_x(R, c, s, R);
}
