#pragma once
/// @file shapes.h
/// Generated closed surfaces for tests and cases: shapes with known feature sizes.
#include <map>
#include <string>

#include "hexmag/status.h"
#include "hexmag/types.h"

namespace hexmag {

/// A sphere of radius R at the origin with a cylinder of radius r < R fused onto it along +z; the
/// cylinder runs from where it meets the sphere (z = sqrt(R^2 - r^2)) for a length L and is
/// capped flat.  Closed, manifold, outward.  `segments` points around the cylinder (>= 8).
TriMesh sphere_with_cylinder(double R, double r, double L, int segments);

/// A UV sphere of radius R: `segments` around, segments / 2 rings.
TriMesh uv_sphere(double R, int segments);

/// The quarter x, y >= 0 of a square plate [-W, W]^2 with a central hole of radius a < W, and
/// the half z in [0, t] of its thickness 2t: Kirsch's plate in tension, modelled by symmetry (the
/// planes x = 0, y = 0 and z = 0 are cut faces).  Triangles of about `spacing`.
TriMesh plate_with_hole_quarter(double W, double a, double t, double spacing);

/// An L-shaped bracket: the square [0, arm]^2 without [width, arm]^2 (re-entrant corner at
/// (width, width)), extruded over z in [0, t].
TriMesh l_bracket(double arm, double width, double t, double spacing);

/// A beam [0, L] x [0, H] x [0, T] with a V notch of depth d and half-width w cut into its top
/// face (y = H) at x = L / 2.
TriMesh notched_beam(double L, double H, double T, double d, double w, double spacing);

/// A generated shape by name, for case files and `hexmag shape`: "plate_with_hole" (W a t
/// spacing), "l_bracket" (arm width t spacing), "notched_beam" (L H T d w spacing),
/// "sphere_with_cylinder" (R r L segments).  Parameters not given take the defaults that
/// shape_defaults lists.
/// @return error naming an unknown shape or parameter, or a parameter that makes no shape
Status make_shape(const std::string& name, const std::map<std::string, double>& params, TriMesh& out);

/// The parameters of a shape with their defaults (empty for an unknown name).
std::map<std::string, double> shape_defaults(const std::string& name);

}  // namespace hexmag
