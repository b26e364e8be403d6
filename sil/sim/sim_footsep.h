/* stride simulator — clearance between the two feet (oriented boxes), with libccd.
 *
 * libccd 2.1 answers "do they intersect" (GJK, MPR) and "how deep" (MPR penetration), but has
 * no distance query for separated shapes. The separation is found by growing one box into a
 * rounded box (the box swept by a sphere of radius s: support point of the box plus s along the
 * query direction) and bisecting on s for the smallest radius at which libccd reports contact:
 * that radius is exactly the Euclidean distance between the two boxes. GJK (ccdGJKIntersect)
 * decides overlap first; the bisection asks MPR (ccdMPRIntersect, tolerance 1e-9), because GJK's
 * answer near grazing contact was seen 2e-5 m off for edge-to-edge cases. Overlapping boxes get
 * a negative separation: minus the MPR penetration depth.
 *
 * Not RT code (the simulator), but bounded: at most SIM_FOOTSEP_MAX_ITER GJK queries, no
 * allocation.
 */
#ifndef STRIDE_SIM_FOOTSEP_H
#define STRIDE_SIM_FOOTSEP_H

#include "sim_world.h"

#define SIM_FOOTSEP_MAX_ITER 40u

/* Separation of boxes a and b in metres (> 0 apart, 0 touching, < 0 the penetration depth),
 * to within tol_m (> 0) when apart. Returns 0 with *sep_m set, or -EINVAL for a non-finite
 * centre or rotation, a size <= 0, or tol_m <= 0 (*sep_m untouched). */
int sim_footsep(const sim_box_t *a, const sim_box_t *b, double tol_m, double *sep_m);

#endif /* STRIDE_SIM_FOOTSEP_H */
