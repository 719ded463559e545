// Loop's subdivision stencils (docs/algorithms.md §4, thesis §5.2.3), as pure functions on points,
// so that the refinement applies them to virtual triangle fans and the tests check them alone.
#pragma once

#include <span>

#include "core/geometry/point_batch.h"

namespace pcm {

// The new point on an interior edge (c, p) whose two triangles have the opposite vertices a and
// b: 3/8 (c + p) + 1/8 (a + b).
Vec3d LoopEdgePoint(const Vec3d& c, const Vec3d& p, const Vec3d& a, const Vec3d& b);

// The new point on a boundary or crease edge (c, p): its midpoint.
Vec3d MidEdgePoint(const Vec3d& c, const Vec3d& p);

// Warren's β for an interior vertex of valence k: 3 / (8k) for k > 3, 3/16 for k = 3.
double WarrenBeta(int valence);

// The moved interior vertex: (1 - kβ) c + β Σ ring. REQUIRES: ring.size() >= 3.
Vec3d LoopVertexPoint(const Vec3d& c, std::span<const Vec3d> ring);

// The moved crease vertex with crease neighbours a and b: 3/4 c + 1/8 (a + b).
Vec3d LoopCreaseVertexPoint(const Vec3d& c, const Vec3d& a, const Vec3d& b);

// Biermann et al.'s weight for edges at a crease or corner vertex: γ(θ) = 1/2 - 1/4 cos θ. The
// thesis prints 1/5; with 1/4 a regular crease (θ = π/3) gives 3/8 and the standard stencil.
double BiermannGamma(double theta);

// θ for a sector of `triangles` triangles around a crease or corner vertex, as docs/algorithms.md
// §4 takes it: π / k on a smooth crease, α / k at a convex corner whose sector spans the angle α,
// (π - α) / k at a concave one.
double SectorTheta(int triangles, bool corner, double alpha, bool concave);

// The new point on the edge from crease or corner vertex v to vertex w, with opposite vertices a
// and b: (3/4 - γ) v + γ w + 1/8 (a + b).
Vec3d CreaseAdjacentEdgePoint(const Vec3d& v, const Vec3d& w, const Vec3d& a, const Vec3d& b,
                              double theta);

}  // namespace pcm
