#pragma once
/// @file shapes.h
/// Generated closed surfaces for tests and cases: shapes with known feature sizes.
#include "hexmag/types.h"

namespace hexmag {

/// A sphere of radius R at the origin with a cylinder of radius r < R fused onto it along +z; the
/// cylinder runs from where it meets the sphere (z = sqrt(R^2 - r^2)) for a length L and is
/// capped flat.  Closed, manifold, outward.  `segments` points around the cylinder (>= 8).
TriMesh sphere_with_cylinder(double R, double r, double L, int segments);

/// A UV sphere of radius R: `segments` around, segments / 2 rings.
TriMesh uv_sphere(double R, int segments);

}  // namespace hexmag
