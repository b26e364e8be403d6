/* stride — plane geometry of support polygons (contract in geom2.h). */
#include "geom2.h"

unsigned geom2_hull8(double pt[GEOM2_HULL_POINTS][2], double h[2u * GEOM2_HULL_POINTS][2])
{
    const unsigned n = GEOM2_HULL_POINTS;
    unsigned i, j, k = 0u, lower;
    for (i = 1; i < n; i++) { /* sort by x, then y */
        double a0 = pt[i][0], a1 = pt[i][1];
        for (j = i; j > 0u && (pt[j - 1][0] > a0 || (!(pt[j - 1][0] < a0) && pt[j - 1][1] > a1));
             j--) {
            pt[j][0] = pt[j - 1][0];
            pt[j][1] = pt[j - 1][1];
        }
        pt[j][0] = a0;
        pt[j][1] = a1;
    }
    for (i = 0; i < n; i++) { /* lower hull */
        while (k >= 2u && geom2_cross(h[k - 2], h[k - 1], pt[i]) <= 0.0) k--;
        h[k][0] = pt[i][0];
        h[k][1] = pt[i][1];
        k++;
    }
    lower = k + 1u;
    for (i = n - 1u; i-- > 0u;) { /* upper hull */
        while (k >= lower && geom2_cross(h[k - 2], h[k - 1], pt[i]) <= 0.0) k--;
        h[k][0] = pt[i][0];
        h[k][1] = pt[i][1];
        k++;
    }
    return k - 1u; /* the last point is the first */
}
