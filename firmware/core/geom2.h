/* stride — plane geometry of support polygons: the orientation of three points and the convex
 * hull of two feet's corners. Shared by the pattern generator's ZMP margin (gait.h) and the
 * stabiliser's support polygon (stab.h), so both see the same polygon for the same corners.
 * Numbers: double, metres. Pure, RT-safe, fixed cost.
 */
#ifndef STRIDE_GEOM2_H
#define STRIDE_GEOM2_H

/* Points the hull takes: two feet of four corners. */
#define GEOM2_HULL_POINTS 8u

/* (a - o) x (b - o): positive when o, a, b turn counter-clockwise, 0 when they are collinear. */
static inline double geom2_cross(const double o[2], const double a[2], const double b[2])
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

/* Convex hull of pt[0..8) by Andrew's monotone chain: pt is sorted in place (by x, then y;
 * insertion sort), h gets the hull counter-clockwise from the lowest-x point, collinear points
 * dropped (h needs room for 2 x 8 points while the chains are built). Returns the hull's number
 * of points, 1..8. Inputs are not checked (finite corners from the caller). Fixed cost. */
unsigned geom2_hull8(double pt[GEOM2_HULL_POINTS][2], double h[2u * GEOM2_HULL_POINTS][2]);

#endif /* STRIDE_GEOM2_H */
