/* stride simulator — clearance between the two feet (oriented boxes).
 *
 * sim_footsep: boxes that a separating axis test (the 15 axes of two boxes) finds apart get
 * their exact Euclidean distance in closed form: the closest points of two convex polyhedra lie
 * on a vertex of one against the other box (vertex-face, -edge, -vertex: a point-to-box
 * distance, 16 of them) or on two edges (a segment-to-segment distance, 144 of them). About 10
 * thousand instructions, no iteration, no tolerance. Overlapping boxes get a negative
 * separation: minus libccd's MPR penetration depth (ccdMPRPenetration, tolerance 1e-9).
 *
 * sim_footsep_ccd: the same answer from libccd alone, an independent method kept to check the
 * closed form (and about seven times slower). libccd 2.1 answers "do they intersect" (GJK, MPR)
 * and "how deep" (MPR penetration), but has no distance query for separated shapes. The
 * separation is found by growing one box into a rounded box (the box swept by a sphere of
 * radius s: support point of the box plus s along the query direction) and bisecting on s for
 * the smallest radius at which libccd reports contact: that radius is exactly the Euclidean
 * distance between the two boxes. GJK (ccdGJKIntersect) decides overlap first; the bisection
 * asks MPR (ccdMPRIntersect, tolerance 1e-9), because GJK's answer near grazing contact was
 * seen 2e-5 m off for edge-to-edge cases.
 *
 * Not RT code (the simulator), but bounded: at most SIM_FOOTSEP_MAX_ITER libccd queries, no
 * allocation.
 */
#ifndef STRIDE_SIM_FOOTSEP_H
#define STRIDE_SIM_FOOTSEP_H

#include "sim_world.h"

#define SIM_FOOTSEP_MAX_ITER 40u

/* Separation of boxes a and b in metres (> 0 apart, 0 touching, < 0 the penetration depth),
 * to within tol_m (> 0) when apart (sim_footsep is exact there, to rounding). Returns 0 with
 * *sep_m set, or -EINVAL for a non-finite centre or rotation, a size <= 0, or tol_m <= 0 or
 * not finite (*sep_m untouched). R must be a rotation (orthonormal columns: the box axes). */
int sim_footsep(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m);
int sim_footsep_ccd(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m);

#endif /* STRIDE_SIM_FOOTSEP_H */
