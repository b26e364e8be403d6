/* stride — every field of a generated robot table against the hand-typed paper table
 * (paper_ref.c). tests/robotgen/test_robotgen.sh compiles it with a table robotgen wrote.
 *
 * Doubles are compared bit for bit (the generator prints them so that they read back exactly),
 * integers and names exactly; but the walking posture (stand_*, max_hip_ankle_m), which robotgen
 * may compute from the geometry rather than copy, within POSTURE_TOL (a tenth of a millimetre,
 * or of a milliradian: the hand-typed COM height is the paper's rounded 0.542 m). Prints "FIELD: generated X, wanted Y" for each difference and
 * "fields: N compared, M differ"; exit status 0 when none differ, 1 otherwise. */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "robot.h"

const robot_t *paper_ref_table(void);

#define POSTURE_TOL 1e-4

static unsigned n_cmp, n_bad;

static void ct(const char *field, double got, double want)
{
    n_cmp++;
    if (!(got - want <= POSTURE_TOL && want - got <= POSTURE_TOL)) {
        n_bad++;
        printf("%s: generated %.17g, wanted %.17g within %g\n", field, got, want, POSTURE_TOL);
    }
}

static void cd(const char *field, int i, double got, double want)
{
    n_cmp++;
    if (memcmp(&got, &want, sizeof got) != 0) {
        n_bad++;
        printf("%s[%d]: generated %.17g, wanted %.17g\n", field, i, got, want);
    }
}

static void cu(const char *field, int i, long got, long want)
{
    n_cmp++;
    if (got != want) {
        n_bad++;
        printf("%s[%d]: generated %ld, wanted %ld\n", field, i, got, want);
    }
}

static void cs(const char *field, int i, const char *got, const char *want)
{
    n_cmp++;
    if (!got || !want || strcmp(got, want) != 0) {
        n_bad++;
        printf("%s[%d]: generated \"%s\", wanted \"%s\"\n", field, i, got ? got : "(null)",
               want ? want : "(null)");
    }
}

static void link_cmp(const char *what, int i, const robot_link_t *g, const robot_link_t *w)
{
    char f[64];
    snprintf(f, sizeof f, "%s.name", what);
    cs(f, i, g->name, w->name);
    snprintf(f, sizeof f, "%s.mass_kg", what);
    cd(f, i, g->mass_kg, w->mass_kg);
    for (int k = 0; k < 3; k++) {
        snprintf(f, sizeof f, "%s[%d].com_m", what, i);
        cd(f, k, g->com_m[k], w->com_m[k]);
        snprintf(f, sizeof f, "%s[%d].inertia_kgm2", what, i);
        cd(f, k, g->inertia_kgm2[k], w->inertia_kgm2[k]);
        snprintf(f, sizeof f, "%s[%d].box_m", what, i);
        cd(f, k, g->box_m[k], w->box_m[k]);
    }
}

int main(void)
{
    const robot_t *g = robot_table(), *w = paper_ref_table();
    cd("pelvis_width_m", 0, g->pelvis_width_m, w->pelvis_width_m);
    cd("thigh_m", 0, g->thigh_m, w->thigh_m);
    cd("shank_m", 0, g->shank_m, w->shank_m);
    cd("ankle_to_sole_m", 0, g->ankle_to_sole_m, w->ankle_to_sole_m);
    cd("foot_length_m", 0, g->foot_length_m, w->foot_length_m);
    cd("foot_width_m", 0, g->foot_width_m, w->foot_width_m);
    for (int l = 0; l < 2; l++) {
        for (int k = 0; k < 3; k++) cd(l ? "hip_offset_m[1]" : "hip_offset_m[0]", k, g->hip_offset_m[l][k], w->hip_offset_m[l][k]);
        cd("sole_offset_m", l, g->sole_offset_m[l], w->sole_offset_m[l]);
    }
    link_cmp("body", 0, &g->body, &w->body);
    for (int k = 0; k < (int)STRIDE_JOINTS_PER_LEG; k++) link_cmp("leg", k, &g->leg[k], &w->leg[k]);
    for (int j = 0; j < (int)STRIDE_NUM_JOINTS; j++) {
        const robot_joint_t *a = &g->joint[j], *b = &w->joint[j];
        const robot_drive_t *p = &a->drive, *q = &b->drive;
        cs("joint.name", j, a->name, b->name);
        for (int k = 0; k < 3; k++) cd("joint.axis", j * 3 + k, a->axis[k], b->axis[k]);
        cd("joint.q_min_rad", j, a->q_min_rad, b->q_min_rad);
        cd("joint.q_max_rad", j, a->q_max_rad, b->q_max_rad);
        cd("joint.qd_max_rad_s", j, a->qd_max_rad_s, b->qd_max_rad_s);
        cd("joint.tau_max_Nm", j, a->tau_max_Nm, b->tau_max_Nm);
        cd("joint.kp_Nm_per_rad", j, a->kp_Nm_per_rad, b->kp_Nm_per_rad);
        cd("joint.kd_Nms_per_rad", j, a->kd_Nms_per_rad, b->kd_Nms_per_rad);
        cu("drive.motor_id", j, p->motor_id, q->motor_id);
        cu("drive.bus", j, p->bus, q->bus);
        cu("drive.cmd_id", j, p->cmd_id, q->cmd_id);
        cu("drive.reply_id", j, p->reply_id, q->reply_id);
        cd("drive.p_min_rad", j, p->p_min_rad, q->p_min_rad);
        cd("drive.p_max_rad", j, p->p_max_rad, q->p_max_rad);
        cd("drive.v_min_rad_s", j, p->v_min_rad_s, q->v_min_rad_s);
        cd("drive.v_max_rad_s", j, p->v_max_rad_s, q->v_max_rad_s);
        cd("drive.kp_min", j, p->kp_min, q->kp_min);
        cd("drive.kp_max", j, p->kp_max, q->kp_max);
        cd("drive.kd_min", j, p->kd_min, q->kd_min);
        cd("drive.kd_max", j, p->kd_max, q->kd_max);
        cd("drive.t_min_Nm", j, p->t_min_Nm, q->t_min_Nm);
        cd("drive.t_max_Nm", j, p->t_max_Nm, q->t_max_Nm);
        cu("drive.direction", j, p->direction, q->direction);
        cd("drive.gear_ratio", j, p->gear_ratio, q->gear_ratio);
        cd("drive.zero_offset_rad", j, p->zero_offset_rad, q->zero_offset_rad);
    }
    cu("imu.quat_bus", 0, g->imu.quat_bus, w->imu.quat_bus);
    cu("imu.quat_id", 0, g->imu.quat_id, w->imu.quat_id);
    cu("imu.rate_bus", 0, g->imu.rate_bus, w->imu.rate_bus);
    cu("imu.rate_id", 0, g->imu.rate_id, w->imu.rate_id);
    cu("imu.period_ticks", 0, (long)g->imu.period_ticks, (long)w->imu.period_ticks);
    ct("stand_pelvis_z_m", g->stand_pelvis_z_m, w->stand_pelvis_z_m);
    ct("stand_com_z_m", g->stand_com_z_m, w->stand_com_z_m);
    ct("stand_foot_y_m", g->stand_foot_y_m, w->stand_foot_y_m);
    ct("stand_knee_rad", g->stand_knee_rad, w->stand_knee_rad);
    ct("max_hip_ankle_m", g->max_hip_ankle_m, w->max_hip_ankle_m);
    cd("tilt_limit_rad", 0, g->tilt_limit_rad, w->tilt_limit_rad);
    cd("damping_kd_Nms_per_rad", 0, g->damping_kd_Nms_per_rad, w->damping_kd_Nms_per_rad);
    cd("total_mass_kg", 0, g->total_mass_kg, w->total_mass_kg);
    printf("fields: %u compared, %u differ\n", n_cmp, n_bad);
    return n_bad ? 1 : 0;
}
