/* stride — COM tracking and the joint-velocity reference (contract in kin_track.h). */
#include "kin_impl.h"

#include <errno.h>
#include <math.h>
#include <stddef.h>
#include <string.h>

/* The table's part of COM tracking (kin.h's kin_track_model_t). */
static void track_model(const robot_t *rb, kin_track_model_t *md)
{
    const robot_link_t *ln = rb->leg;
    md->rb = rb;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        kin_ik_reach(rb, (robot_leg_t)l, &md->c_min_m[l], &md->c_max_m[l]);
    }
    md->n_off = 0;
    for (unsigned k = 0; k < STRIDE_JOINTS_PER_LEG; k++) {
        const double *c = ln[k].com_m;
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            md->mc[l][k][0] = ln[k].mass_kg * c[0];
            md->mc[l][k][1] = ln[k].mass_kg * side_y((robot_leg_t)l, c[1]);
            md->mc[l][k][2] = ln[k].mass_kg * c[2];
        }
        if (!(fabs(c[0]) + fabs(c[1]) + fabs(c[2]) <= 0.0)) {
            md->off[md->n_off++] = k;
        }
        /* R_k c = R_(k-1) Rot(axis_k, q_k) c = R_(k-1) c when c lies on joint k's axis */
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            const double *a = rb->joint[robot_joint_index((robot_leg_t)l, (robot_joint_kind_t)k)].axis;
            const double *mc = md->mc[l][k];
            double x[3];
            kin_cross(mc, a, x);
            int on_axis = fabs(x[0]) + fabs(x[1]) + fabs(x[2]) <= 0.0;
            md->frame[l][k] = on_axis ? (int)k - 1 : (int)k;
        }
    }
    md->inner_hip = 0;
    for (unsigned n = 0; n < md->n_off; n++) {
        for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
            int fk = md->frame[l][md->off[n]];
            if (fk == 0 || fk == 1) {
                md->inner_hip = 1;
            }
        }
    }
    md->m_hip_kg = ln[0].mass_kg + ln[1].mass_kg + ln[2].mass_kg;
    md->m_knee_kg = ln[3].mass_kg;
    md->m_ankle_kg = ln[4].mass_kg + ln[5].mass_kg;
    md->m_all_kg = rb->body.mass_kg + 2.0 * (md->m_hip_kg + md->m_knee_kg + md->m_ankle_kg);
}

/* What stays fixed while a tracking call moves the pelvis: its rotation, the body COM's offset
 * from the pelvis origin, both legs' goals, the table's model. */
typedef struct {
    double body_w[3];                 /* body COM - pelvis origin, world */
    kin_ik_goal_t leg[STRIDE_NUM_LEGS];
    const kin_track_model_t *md;
} track_call_t;

static void track_call(const robot_t *rb, const kin_track_model_t *md, const kin_rot_t *Rp,
                       const kin_pose_t sole[STRIDE_NUM_LEGS], track_call_t *tc)
{
    kin_rot_apply(Rp, rb->body.com_m, tc->body_w);
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        kin_ik_goal(rb, (robot_leg_t)l, Rp, &sole[l], md->c_min_m[l], md->c_max_m[l], &tc->leg[l]);
    }
    tc->md = md;
}

/* One leg's mass-weighted link COMs (world) added to acc, from its frames: leg_com_acc with
 * the masses and offsets of tc. */
static void leg_com_tc(const track_call_t *tc, unsigned l, const kin_rot_t *Rp,
                       const kin_leg_frames_t *fr, double acc[3])
{
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] += tc->md->m_hip_kg * fr->link[0].p_m[i] + tc->md->m_knee_kg * fr->link[3].p_m[i] +
                  tc->md->m_ankle_kg * fr->link[4].p_m[i];
    }
    for (unsigned n = 0; n < tc->md->n_off; n++) {
        unsigned k = tc->md->off[n];
        double w[3];
        int fk = tc->md->frame[l][k];
        kin_rot_apply(fk < 0 ? Rp : &fr->link[fk].R, tc->md->mc[l][k], w);
        for (unsigned i = 0; i < 3u; i++) {
            acc[i] += w[i];
        }
    }
}

/* Both legs' IK for the pelvis at `pelvis` (its rotation the one tc was made with), then the
 * whole-body COM from the legs' frames. With q NULL (inner iterations) no angle is computed and
 * the joint limits are not applied; with q the angles are clamped to the limits, and a clamped
 * leg's frames are forward kinematics of its clamped angles, so the COM is the clamped
 * posture's. fr gets both legs' link frames (and, with q, their soles). Returns the OR of both
 * legs' flags. */
static unsigned track_eval(const robot_t *rb, const track_call_t *tc, const kin_pose_t *pelvis,
                           double *q, kin_leg_frames_t fr[STRIDE_NUM_LEGS], double com[3])
{
    double c[STRIDE_JOINTS_PER_LEG], s[STRIDE_JOINTS_PER_LEG], acc[3];
    for (unsigned i = 0; i < 3u; i++) {
        acc[i] = rb->body.mass_kg * (pelvis->p_m[i] + tc->body_w[i]);
    }
    unsigned f = 0;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        robot_leg_t leg = (robot_leg_t)l;
        f |= kin_ik_solve(rb, &tc->leg[l], pelvis->p_m, q != NULL || tc->md->inner_hip, &fr[l], c,
                          s);
        if (q != NULL) {
            unsigned lim = kin_ik_angles(rb, leg, c, s, &q[l * STRIDE_JOINTS_PER_LEG]);
            if (lim != 0u) {
                kin_fk_cs(rb, leg, pelvis, c, s, &fr[l]);
            } else {
                kin_ik_sole(rb, leg, &fr[l]);
            }
            f |= lim;
        }
        leg_com_tc(tc, l, &pelvis->R, &fr[l], acc);
    }
    for (unsigned i = 0; i < 3u; i++) {
        com[i] = acc[i] / tc->md->m_all_kg;
    }
    return f;
}

/* The walking posture with the pelvis origin at (x, y, stand_pelvis_z_m), upright, yaw 0. */
static unsigned nominal_eval(const robot_t *rb, double x, double y, double q[STRIDE_NUM_JOINTS],
                             double com[3])
{
    kin_pose_t pelvis, sole[STRIDE_NUM_LEGS];
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    rot_identity(&pelvis.R);
    pelvis.p_m[0] = x;
    pelvis.p_m[1] = y;
    pelvis.p_m[2] = rb->stand_pelvis_z_m;
    for (unsigned l = 0; l < STRIDE_NUM_LEGS; l++) {
        rot_identity(&sole[l].R);
        sole[l].p_m[0] = 0.0;
        sole[l].p_m[1] = (l == 0u) ? rb->stand_foot_y_m : -rb->stand_foot_y_m;
        sole[l].p_m[2] = 0.0;
    }
    kin_track_model_t md;
    track_model(rb, &md);
    track_call_t tc;
    track_call(rb, &md, &pelvis.R, sole, &tc);
    return track_eval(rb, &tc, &pelvis, q, fr, com);
}

void kin_tracker_reset(kin_tracker_t *tr)
{
    if (tr == NULL) {
        return;
    }
    for (unsigned i = 0; i < 3u; i++) {
        tr->offset_m[i] = tr->nominal_offset_m[i];
    }
    tr->have_last = 0;
    tr->have_prev = 0;
    tr->warm = 0;
    tr->frames_ok = 0;
}

int kin_tracker_init(kin_tracker_t *tr, const robot_t *rb)
{
    if (tr == NULL || rb == NULL) {
        return -EINVAL;
    }
    double q[STRIDE_NUM_JOINTS], c0[3], cp[3], cm[3];
    unsigned f = nominal_eval(rb, 0.0, 0.0, q, c0);
    if (f != 0u || !finite3(c0)) {
        return -EINVAL;
    }
    /* central differences of the COM against the pelvis position, 1 mm each way */
    const double h = 1e-3;
    double J[2][2];
    for (unsigned j = 0; j < 2u; j++) {
        f = nominal_eval(rb, j == 0u ? h : 0.0, j == 1u ? h : 0.0, q, cp);
        f |= nominal_eval(rb, j == 0u ? -h : 0.0, j == 1u ? -h : 0.0, q, cm);
        if (f != 0u) {
            return -EINVAL;
        }
        J[0][j] = (cp[0] - cm[0]) / (2.0 * h);
        J[1][j] = (cp[1] - cm[1]) / (2.0 * h);
    }
    double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
    if (!isfinite(det) || fabs(det) < 1e-3) {
        return -EINVAL;
    }
    tr->jinv[0][0] = J[1][1] / det;
    tr->jinv[0][1] = -J[0][1] / det;
    tr->jinv[1][0] = -J[1][0] / det;
    tr->jinv[1][1] = J[0][0] / det;
    track_model(rb, &tr->model);
    tr->nominal_offset_m[0] = c0[0];
    tr->nominal_offset_m[1] = c0[1];
    tr->nominal_offset_m[2] = c0[2] - rb->stand_pelvis_z_m;
    tr->stats.reach_clamps = 0;
    tr->stats.limit_clamps = 0;
    tr->stats.rate_clamps = 0;
    tr->stats.rejects = 0;
    kin_tracker_reset(tr);
    return 0;
}

static int target_valid(const kin_track_target_t *t)
{
    if (!isfinite(t->com_m[0]) || !isfinite(t->com_m[1]) || !isfinite(t->pelvis_z_m) ||
        !finite3(t->pelvis_rpy_rad)) {
        return 0;
    }
    return kin_pose_valid(&t->sole[0]) && kin_pose_valid(&t->sole[1]);
}

/* B = Rz(yaw) A Rz(yaw)^T (sign +1) or Rz(yaw)^T A Rz(yaw) (sign -1), c = cos yaw, s = sin yaw. */
static void turn2(double A[2][2], double c, double s, double B[2][2])
{
    double a00 = c * A[0][0] - s * A[1][0], a01 = c * A[0][1] - s * A[1][1];
    double a10 = s * A[0][0] + c * A[1][0], a11 = s * A[0][1] + c * A[1][1];
    B[0][0] = a00 * c - a01 * s;
    B[0][1] = a00 * s + a01 * c;
    B[1][0] = a10 * c - a11 * s;
    B[1][1] = a10 * s + a11 * c;
}

/* Broyden's update of the inverse Jacobian W from one step dp and the COM change dc it made:
 * W += (dp - W dc) (dp^T W) / (dp^T W dc), so that W dc = dp afterwards. Skipped when the step is
 * too short to measure (|dp| <= 1e-8 m) or the secant disagrees with W (dp . W dc <= dp . dp / 2);
 * W falls back to Wn when an entry strays from Wn's by more than half Wn's mean diagonal. */
static void broyden(double W[2][2], double Wn[2][2], const double dp[2], const double dc[2])
{
    double dd = dp[0] * dp[0] + dp[1] * dp[1];
    double wdc0 = W[0][0] * dc[0] + W[0][1] * dc[1], wdc1 = W[1][0] * dc[0] + W[1][1] * dc[1];
    double den = dp[0] * wdc0 + dp[1] * wdc1;
    if (!(dd > 1e-16) || !(den > 0.5 * dd)) {
        return;
    }
    double u0 = (dp[0] - wdc0) / den, u1 = (dp[1] - wdc1) / den;
    double v0 = dp[0] * W[0][0] + dp[1] * W[1][0], v1 = dp[0] * W[0][1] + dp[1] * W[1][1];
    W[0][0] += u0 * v0;
    W[0][1] += u0 * v1;
    W[1][0] += u1 * v0;
    W[1][1] += u1 * v1;
    double lim = 0.25 * (fabs(Wn[0][0]) + fabs(Wn[1][1]));
    for (unsigned i = 0; i < 2u; i++) {
        for (unsigned j = 0; j < 2u; j++) {
            if (!(fabs(W[i][j] - Wn[i][j]) <= lim)) {
                W[0][0] = Wn[0][0];
                W[0][1] = Wn[0][1];
                W[1][0] = Wn[1][0];
                W[1][1] = Wn[1][1];
                return;
            }
        }
    }
}

/* The pelvis rotation of the target (kin_rot_rpy's), keeping the yaw's cosine cy and sine sy
 * for the Jacobian. */
static void target_rotation(const kin_track_target_t *tgt, kin_rot_t *R, double *cy, double *sy)
{
    double ca, sa;
    cos_sin(tgt->pelvis_rpy_rad[2], cy, sy);
    rot_identity(R);
    kin_rot_mul_z(R, *cy, *sy, R);
    cos_sin(tgt->pelvis_rpy_rad[1], &ca, &sa);
    kin_rot_mul_y(R, ca, sa, R);
    cos_sin(tgt->pelvis_rpy_rad[0], &ca, &sa);
    kin_rot_mul_x(R, ca, sa, R);
}

/* The first pelvis position: the target less the last (or nominal) COM offset, turned with
 * the pelvis (warm after two solutions: the offset extrapolated by its last change). */
static void start_position(const kin_tracker_t *tr, const kin_track_target_t *tgt, int warm,
                           kin_pose_t *pelvis)
{
    double off_w[3], off_start[3];
    for (unsigned i = 0; i < 3u; i++) {
        off_start[i] = warm && tr->have_prev ? 2.0 * tr->offset_m[i] - tr->offset_prev_m[i]
                                             : tr->offset_m[i];
    }
    kin_rot_apply(&pelvis->R, off_start, off_w);
    pelvis->p_m[0] = tgt->com_m[0] - off_w[0];
    pelvis->p_m[1] = tgt->com_m[1] - off_w[1];
    pelvis->p_m[2] = tgt->pelvis_z_m;
}

/* The quasi-Newton steps (kin.h): `steps` of them (one for a warm start this near), each
 * refining W by Broyden's update, then the last evaluation with the joint limits, whose frames
 * go straight to the tracker (kin_tracker_fk). Moves pelvis, writes q and com; returns the
 * last evaluation's flags. */
static unsigned iterate(kin_tracker_t *tr, const robot_t *rb, const track_call_t *tc,
                        const kin_track_target_t *tgt, int warm, unsigned steps, double W[2][2],
                        double Wn[2][2], kin_pose_t *pelvis, double q[STRIDE_NUM_JOINTS],
                        double com[3])
{
    kin_leg_frames_t fr[STRIDE_NUM_LEGS];
    double c_prev[2] = { 0.0, 0.0 }, dp[2] = { 0.0, 0.0 };
    unsigned f = 0;
    for (unsigned it = 0; it <= steps; it++) {
        f = track_eval(rb, tc, pelvis, it == steps ? q : NULL, it == steps ? tr->last_frames : fr,
                       com);
        if (it > 0u) {
            double dc[2] = { com[0] - c_prev[0], com[1] - c_prev[1] };
            broyden(W, Wn, dp, dc);
        }
        if (it == steps) {
            break;
        }
        double ex = tgt->com_m[0] - com[0], ey = tgt->com_m[1] - com[1];
        if (warm && it == 0u && fabs(ex) + fabs(ey) <= KIN_TRACK_WARM_NEAR_M) {
            steps = 1u; /* a warm start this near needs one step (kin.h) */
        }
        dp[0] = W[0][0] * ex + W[0][1] * ey;
        dp[1] = W[1][0] * ex + W[1][1] * ey;
        c_prev[0] = com[0];
        c_prev[1] = com[1];
        pelvis->p_m[0] += dp[0];
        pelvis->p_m[1] += dp[1];
    }
    return f;
}

/* Keep a clean solution's pelvis, angles and COM offset for kin_tracker_fk and the next call
 * (warm when unflagged, with this call's W turned back into the yaw frame). */
static void keep_solution(kin_tracker_t *tr, const kin_pose_t *pelvis,
                          const double q[STRIDE_NUM_JOINTS], const double com[3], unsigned f,
                          double W[2][2], double cy, double sy)
{
    tr->frames_ok = 1;
    tr->last_pelvis = *pelvis;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        tr->last_q_rad[j] = q[j];
    }
    tr->warm = (f == 0u);
    if (f == 0u) {
        turn2(W, cy, -sy, tr->jinv_warm);
    }
    kin_count_flags(&tr->stats, f);
    double dw[3] = { com[0] - pelvis->p_m[0], com[1] - pelvis->p_m[1], com[2] - pelvis->p_m[2] };
    for (unsigned i = 0; i < 3u; i++) {
        tr->offset_prev_m[i] = tr->offset_m[i];
    }
    tr->have_prev = tr->have_last;
    mat_t_vec(&pelvis->R, dw, tr->offset_m);
    tr->have_last = 1;
}

int kin_track_com(kin_tracker_t *tr, const robot_t *rb, const kin_track_target_t *tgt,
                  kin_track_solution_t *out)
{
    if (tr == NULL) {
        return -EINVAL;
    }
    if (rb == NULL || tgt == NULL || out == NULL || !target_valid(tgt)) {
        tr->stats.rejects++;
        return -EINVAL;
    }

    kin_pose_t pelvis;
    double cy, sy;
    const int warm = tr->warm;
    target_rotation(tgt, &pelvis.R, &cy, &sy);
    start_position(tr, tgt, warm, &pelvis);

    /* the inverse Jacobian in the world: Rz(yaw) Jinv Rz(yaw)^T, the nominal one and the one
     * this call starts from */
    double Wn[2][2], W[2][2];
    turn2(tr->jinv, cy, sy, Wn);
    turn2(warm ? tr->jinv_warm : tr->jinv, cy, sy, W);

    kin_track_model_t md_now;
    const kin_track_model_t *md = &tr->model;
    if (md->rb != rb) {
        track_model(rb, &md_now);
        md = &md_now;
    }
    track_call_t tc;
    track_call(rb, md, &pelvis.R, tgt->sole, &tc);
    double q[STRIDE_NUM_JOINTS] = { 0.0 }, com[3];
    unsigned f = iterate(tr, rb, &tc, tgt, warm, warm ? KIN_TRACK_ITERS_WARM : KIN_TRACK_ITERS, W,
                         Wn, &pelvis, q, com);
    if (!finite3(com) || !finite3(pelvis.p_m)) {
        /* cannot happen with finite input; kept so that no NaN ever leaves */
        tr->frames_ok = 0;
        tr->warm = 0;
        tr->stats.rejects++;
        return -EINVAL;
    }
    keep_solution(tr, &pelvis, q, com, f, W, cy, sy);

    out->pelvis = pelvis;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        out->q_rad[j] = q[j];
    }
    for (unsigned i = 0; i < 3u; i++) {
        out->com_m[i] = com[i];
    }
    /* both finite and of metres: the squares cannot overflow, and only an error below 1e-154 m
     * would lose digits to underflow, so no hypot */
    const double ex = tgt->com_m[0] - com[0], ey = tgt->com_m[1] - com[1];
    out->com_err_m = sqrt(ex * ex + ey * ey);
    out->flags = f;
    return 0;
}

int kin_tracker_fk(const kin_tracker_t *tr, const robot_t *rb, const kin_pose_t *pelvis,
                   const double q_rad[STRIDE_NUM_JOINTS], kin_leg_frames_t fr[STRIDE_NUM_LEGS])
{
    if (tr != NULL && pelvis != NULL && q_rad != NULL && fr != NULL && tr->frames_ok &&
        memcmp(pelvis, &tr->last_pelvis, sizeof *pelvis) == 0 &&
        memcmp(q_rad, tr->last_q_rad, sizeof tr->last_q_rad) == 0) {
        fr[0] = tr->last_frames[0];
        fr[1] = tr->last_frames[1];
        return 0;
    }
    return kin_legs_fk(rb, pelvis, q_rad, fr);
}

/* ---- joint rates ----------------------------------------------------------------------------- */

int kin_rates_fd(const robot_t *rb, const double q_prev_rad[STRIDE_NUM_JOINTS],
                 const double q_now_rad[STRIDE_NUM_JOINTS], double dt_s,
                 double qd_rad_s[STRIDE_NUM_JOINTS], unsigned *flags, kin_stats_t *stats)
{
    if (rb == NULL || q_prev_rad == NULL || q_now_rad == NULL || qd_rad_s == NULL ||
        !isfinite(dt_s) || !(dt_s > 0.0)) {
        if (stats != NULL) {
            stats->rejects++;
        }
        return -EINVAL;
    }
    double qd[STRIDE_NUM_JOINTS];
    unsigned f = 0;
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        if (!isfinite(q_prev_rad[j]) || !isfinite(q_now_rad[j])) {
            if (stats != NULL) {
                stats->rejects++;
            }
            return -EINVAL;
        }
        double v = (q_now_rad[j] - q_prev_rad[j]) / dt_s;
        double lim = rb->joint[j].qd_max_rad_s;
        if (!isfinite(v) || v > lim || v < -lim) {
            v = clampd(isfinite(v) ? v : (v > 0.0 ? lim : -lim), -lim, lim);
            f |= KIN_FLAG_RATE;
        }
        qd[j] = v;
    }
    for (unsigned j = 0; j < STRIDE_NUM_JOINTS; j++) {
        qd_rad_s[j] = qd[j];
    }
    if (flags != NULL) {
        *flags = f;
    }
    if (stats != NULL && (f & KIN_FLAG_RATE)) {
        stats->rate_clamps++;
    }
    return 0;
}
