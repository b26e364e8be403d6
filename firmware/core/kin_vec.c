/* stride — rotations (contract in kin_vec.h). */
#include "kin_impl.h"

void kin_rot_rpy(double roll_rad, double pitch_rad, double yaw_rad, kin_rot_t *R)
{
    double c, s;
    rot_identity(R);
    cos_sin(yaw_rad, &c, &s);
    rot_mul_z(R, c, s, R);
    cos_sin(pitch_rad, &c, &s);
    rot_mul_y(R, c, s, R);
    cos_sin(roll_rad, &c, &s);
    rot_mul_x(R, c, s, R);
}
