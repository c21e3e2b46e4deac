#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "hexmag/features.h"
#include "hexmag/magnify.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"

using namespace hexmag;

namespace {

const double kR = 0.15, kL = 1, kZ0 = std::sqrt(1 - kR * kR);

// The shape (sphere R = 1, cylinder r = 0.15, L = 1) segmented, then relabelled exactly
// (cylinder: faces above the junction plane).  The stage is tested on exact labels, not on the
// skeleton's, whose boundary near the junction moves with CGAL's heap layout: in one clean clone
// it dipped onto the sphere and the sphere moved 1.45% of the diagonal.
Segmentation cylinder_roi(const std::string& scale) {
  TriMesh s = sphere_with_cylinder(1, kR, kL, 48);
  EXPECT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  Segmentation seg;
  EXPECT_TRUE(segment_surface(s, SegmentParams{}, seg).ok());
  for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f) {
    double z = 0;
    for (int k = 0; k < 3; ++k) z += seg.surface.V(seg.surface.F(f, k), 2) / 3;
    seg.face_segment[f] = z > kZ0 ? 1 : 0;
  }
  EXPECT_TRUE(segments_from_labels(seg).ok());
  EXPECT_EQ(seg.segments.size(), 2u);
  EXPECT_TRUE(select_rois("none", {"1=" + scale}, SegmentParams{}, seg).ok());
  return seg;
}

// Mean distance from the z axis of the cylinder vertices at mid-height, before and after.
std::pair<double, double> mid_radius(const Eigen::MatrixX3d& V0, const Eigen::MatrixX3d& V1) {
  double r0 = 0, r1 = 0;
  int n = 0;
  for (Eigen::Index v = 0; v < V0.rows(); ++v)
    if (std::abs(V0(v, 2) - (kZ0 + 0.5 * kL)) < 0.05 && std::hypot(V0(v, 0), V0(v, 1)) > 0.9 * kR) {
      r0 += std::hypot(V0(v, 0), V0(v, 1));
      r1 += std::hypot(V1(v, 0), V1(v, 1));
      ++n;
    }
  EXPECT_GT(n, 10);
  return {r0 / n, r1 / n};
}

// A block with two square prongs side by side, the boundary of a union of cubes of side u:
// the base [0, 24) x [0, 6) x [0, 10), prong 1 at x in [4, 10), prong 2 at [11, 17) (a gap of one
// cube), both z in [2, 8) and y up to 30.  Faces labelled by their centres: 1 and 2 the prongs'
// (above the base), 0 the rest.  Each prong magnified about its own base grows s times wider
// about its axis, so the two meet once s > 1 + gap / width = 7/6.
constexpr double kU = 0.05;
bool fork_cube(int i, int j, int k) {
  if (i < 0 || j < 0 || k < 0) return false;
  if (j < 6) return i < 24 && k < 10;
  return j < 30 && k >= 2 && k < 8 && ((i >= 4 && i < 10) || (i >= 11 && i < 17));
}

Segmentation two_prongs(double scale) {
  TriMesh s;
  std::map<std::array<int, 3>, int> index;
  std::vector<Eigen::Vector3d> pts;
  std::vector<Eigen::Vector3i> tris;
  auto vertex = [&](std::array<int, 3> p) {
    auto [it, fresh] = index.emplace(p, static_cast<int>(pts.size()));
    if (fresh) pts.emplace_back(p[0] * kU, p[1] * kU, p[2] * kU);
    return it->second;
  };
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 30; ++j)
      for (int k = 0; k < 10; ++k) {
        if (!fork_cube(i, j, k)) continue;
        for (int a = 0; a < 3; ++a)
          for (int side : {0, 1}) {
            std::array<int, 3> n = {i, j, k};
            n[a] += side ? 1 : -1;
            if (fork_cube(n[0], n[1], n[2])) continue;
            // corners of the face in the order whose normal is +e_a, reversed for -e_a
            const int b = (a + 1) % 3, c = (a + 2) % 3;
            std::array<int, 3> p0 = {i, j, k};
            p0[a] += side;
            std::array<int, 3> p1 = p0, p2 = p0, p3 = p0;
            p1[b] += 1;
            p2[b] += 1;
            p2[c] += 1;
            p3[c] += 1;
            std::array<int, 4> q = {vertex(p0), vertex(p1), vertex(p2), vertex(p3)};
            if (!side) std::swap(q[1], q[3]);
            tris.emplace_back(q[0], q[1], q[2]);
            tris.emplace_back(q[0], q[2], q[3]);
          }
      }
  s.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t v = 0; v < pts.size(); ++v) s.V.row(static_cast<Eigen::Index>(v)) = pts[v].transpose();
  s.F.resize(static_cast<Eigen::Index>(tris.size()), 3);
  for (size_t f = 0; f < tris.size(); ++f) s.F.row(static_cast<Eigen::Index>(f)) = tris[f].transpose();
  const Status sc = check_surface("two prongs", s, SurfaceCheckParams{});
  EXPECT_TRUE(sc.ok()) << sc.message();
  Segmentation seg;
  seg.surface = s;
  seg.vertex_medial = Eigen::VectorXd::Constant(s.V.rows(), 3 * kU);
  seg.face_medial = Eigen::VectorXd::Constant(s.F.rows(), 3 * kU);
  seg.face_segment.resize(s.F.rows());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) c += s.V.row(s.F(f, k)).transpose() / 3;
    seg.face_segment[f] = c.y() <= 6 * kU + 1e-9 ? 0 : (c.x() < 10.5 * kU ? 1 : 2);
  }
  EXPECT_TRUE(segments_from_labels(seg).ok());
  EXPECT_EQ(seg.segments.size(), 3u);
  const std::string f = std::to_string(scale);
  EXPECT_TRUE(select_rois("none", {"1=" + f, "2=" + f}, SegmentParams{}, seg).ok());
  return seg;
}

}  // namespace

TEST(MagnifyVolume, ProngsSideBySideAreMagnifiedTogetherNotCutToNothing) {
  const Segmentation seg = two_prongs(2);
  // Apart, the prongs grow into each other until their factors are cut to about 7/6.
  VolumeParams apart;
  apart.merge_after = -1;
  VolumeMagnification va;
  Status s = magnify_volume(seg, MagnifyParams{}, apart, va);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(va.rois.size(), 2u);
  EXPECT_EQ(va.merges, 0);
  for (const auto& r : va.rois) {
    EXPECT_TRUE(r.together.empty());
    EXPECT_LT(r.scale_used[0], 1.25) << "ROI " << r.id;
  }
  // Merged after three reductions: one similarity at 1 + (0.75^3) = 1.42 for both.
  VolumeMagnification vm;
  s = magnify_volume(seg, MagnifyParams{}, VolumeParams{}, vm);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(vm.merges, 1);
  EXPECT_EQ(vm.reductions, 3);
  EXPECT_EQ(vm.inverted_tets, 0);
  EXPECT_EQ(vm.self_intersections, 0);
  ASSERT_EQ(vm.rois.size(), 2u);
  const double f = 1 + std::pow(0.75, 3);
  for (const auto& r : vm.rois) {
    EXPECT_EQ(r.scale_used, (std::array<double, 3>{f, f, f})) << "ROI " << r.id;
    EXPECT_EQ(r.together, std::vector<int>{r.id == 1 ? 2 : 1});
  }
  // Every vertex of the two prongs moved by that one similarity: the differences between any
  // two scale by f exactly, so the gap between them opens to f cubes instead of closing.
  std::vector<int> prong;
  for (Eigen::Index t = 0; t < seg.surface.F.rows(); ++t)
    if (seg.face_segment[t] > 0)
      for (int k = 0; k < 3; ++k) prong.push_back(seg.surface.F(t, k));
  ASSERT_GT(prong.size(), 100u);
  const Eigen::MatrixX3d& V0 = seg.surface.V;
  const Eigen::MatrixX3d V1 = vm.deformed.V.topRows(vm.surface_vertices);
  const int ref = prong[0];
  double worst = 0;
  for (int v : prong)
    worst = std::max(worst, ((V1.row(v) - V1.row(ref)) - f * (V0.row(v) - V0.row(ref))).norm());
  EXPECT_LT(worst, 1e-9 * f);
  EXPECT_GT(tet_volumes(vm.deformed).minCoeff(), 0);
}

TEST(MagnifySurface, CylinderTwiceAsLongAndWideSphereStill) {
  const double L = kL, z0 = kZ0;
  const Segmentation seg = cylinder_roi("2");
  SurfaceMagnification mag;
  StageStats st;
  // the narrow band: the sphere stays where it is (the default band, 1.0, moves it by up to
  // 1.17% of the diagonal for a gentler size transition; checked below)
  MagnifyParams narrow;
  narrow.band = 0.5;
  const Status status = magnify_surface(seg, narrow, mag, &st);
  ASSERT_TRUE(status.ok()) << status.message();
  const Eigen::MatrixX3d& V0 = seg.surface.V;
  const Eigen::MatrixX3d& V1 = mag.V;
  // Length: the cap rises to about z0 + 2L (base on the junction plane).
  EXPECT_NEAR(V1.col(2).maxCoeff() - z0, 2 * L, 0.15 * 2 * L);
  // Radius at mid-height of the original cylinder doubles.
  const auto [r0, r1] = mid_radius(V0, V1);
  EXPECT_NEAR(r1 / r0, 2.0, 0.15 * 2.0);
  // Sphere vertices farther than 0.3 from the junction move less than 1% of the diagonal.
  const double diag = (V0.colwise().maxCoeff() - V0.colwise().minCoeff()).norm();
  double worst = 0;
  for (Eigen::Index v = 0; v < V0.rows(); ++v) {
    if (V0(v, 2) > z0 + 0.01) continue;  // cylinder
    if ((V0.row(v) - Eigen::RowVector3d(0, 0, z0)).norm() <= 0.3) continue;
    worst = std::max(worst, (V1.row(v) - V0.row(v)).norm());
  }
  EXPECT_LT(worst, 0.01 * diag);
  // The deformed surface is still closed and does not intersect itself.
  TriMesh d{V1, seg.surface.F};
  const Status sc = check_surface("deformed", d, SurfaceCheckParams{});
  EXPECT_TRUE(sc.ok()) << sc.message();
  RecordProperty("sphere_max_move_rel", std::to_string(worst / diag));
}

TEST(MagnifySurface, VerticesBeyondTheBandStayExactlyWhereTheyAre) {
  const Segmentation seg = cylinder_roi("2");
  for (const double band : {0.5, MagnifyParams{}.band}) {
    MagnifyParams p;
    p.band = band;
    SurfaceMagnification mag;
    ASSERT_TRUE(magnify_surface(seg, p, mag).ok());
    ASSERT_EQ(mag.rois.size(), 1u);
    const RoiBox& box = mag.rois[0].box;
    const double reach = band * 2 * std::max(box.extent.x(), box.extent.y());
    const Eigen::MatrixX3d& V0 = seg.surface.V;
    std::vector<char> in_roi(V0.rows(), 0);
    for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f)
      if (seg.segments[seg.face_segment[f]].roi)
        for (int k = 0; k < 3; ++k) in_roi[seg.surface.F(f, k)] = 1;
    long long beyond = 0, moved = 0, near = 0;
    for (Eigen::Index v = 0; v < V0.rows(); ++v) {
      if (in_roi[v]) continue;
      double d = std::numeric_limits<double>::infinity();
      for (Eigen::Index c = 0; c < V0.rows(); ++c)
        if (in_roi[c]) d = std::min(d, (V0.row(v) - V0.row(c)).norm());
      if (d < reach) {
        near += mag.V.row(v) != V0.row(v);
        continue;
      }
      ++beyond;
      moved += mag.V.row(v) != V0.row(v);
    }
    EXPECT_GT(beyond, 0) << "band " << band;
    EXPECT_EQ(moved, 0) << "band " << band;
    EXPECT_GT(near, 0) << "band " << band << ": the band itself moves";
  }
}

TEST(MagnifyVolume, CylinderTwiceTetsFollowWithoutInversion) {
  const Segmentation seg = cylinder_roi("2");
  VolumeMagnification vm;
  std::vector<StageStats> stages;
  const Status s = magnify_volume(seg, MagnifyParams{}, VolumeParams{}, vm, &stages);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(vm.inverted_tets, 0);
  EXPECT_EQ(vm.self_intersections, 0);
  EXPECT_EQ(vm.reductions, 0);
  ASSERT_EQ(vm.rois.size(), 1u);
  EXPECT_EQ(vm.rois[0].scale_used, (std::array<double, 3>{2, 2, 2}));
  // identical connectivity, surface vertices first, every deformed tet positive
  EXPECT_EQ(vm.original.T, vm.deformed.T);
  EXPECT_GT(vm.original.V.rows(), vm.surface_vertices);
  EXPECT_GT(tet_volumes(vm.deformed).minCoeff(), 0);
  // the cylinder's volume grows by the factor cubed (the box holds the cylinder and little else)
  const double expected = M_PI * kR * kR * (1 + 1 - kZ0);  // up to the cap's top
  EXPECT_NEAR(vm.rois[0].volume_before, expected, 0.15 * expected);
  EXPECT_NEAR(vm.rois[0].volume_after / vm.rois[0].volume_before, 8.0, 0.15 * 8.0);
  // the deformed surface is the tet mesh's boundary, still free of self-intersections
  TriMesh d{vm.deformed.V.topRows(vm.surface_vertices), seg.surface.F};
  const Status sc = check_surface("deformed", d, SurfaceCheckParams{});
  EXPECT_TRUE(sc.ok()) << sc.message();
  ASSERT_EQ(stages.size(), 4u);
  EXPECT_EQ(stages[0].name, "tetrahedralize");
}

TEST(MagnifyVolume, AnisotropicStretchesAlongThePrincipalDirectionOnly) {
  const Segmentation seg = cylinder_roi("1x1x3");  // factors along the box's u, v, n
  VolumeMagnification vm;
  const Status s = magnify_volume(seg, MagnifyParams{}, VolumeParams{}, vm);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(vm.inverted_tets, 0);
  EXPECT_EQ(vm.self_intersections, 0);
  const Eigen::MatrixX3d V1 = vm.deformed.V.topRows(vm.surface_vertices);
  const auto [r0, r1] = mid_radius(seg.surface.V, V1);
  EXPECT_LT(std::abs(r1 / r0 - 1), 0.10) << "radius " << r0 << " -> " << r1;
  EXPECT_NEAR(V1.col(2).maxCoeff() - kZ0, 3 * kL, 0.15 * 3 * kL);
  EXPECT_NEAR(vm.rois[0].volume_after / vm.rois[0].volume_before, 3.0, 0.15 * 3.0);
}

TEST(MagnifyByScale, ConstantFieldIsAScalingAndALocalFieldGrowsItsRegion) {
  const TriMesh s = uv_sphere(1.0, 24);
  TetMesh t;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, t).ok());
  const double v0 = tet_volumes(t).sum();
  {
    VolumeMagnification vm;
    const Status st = magnify_by_scale(t, s.F, s.V.rows(), Eigen::VectorXd::Constant(t.T.rows(), 2.0), ScaleFieldParams{}, vm);
    ASSERT_TRUE(st.ok()) << st.message();
    EXPECT_NEAR(tet_volumes(vm.deformed).sum(), 8 * v0, 1e-3 * v0) << "a constant 2 scales volumes by 8";
    const Eigen::VectorXd ratio = tet_volumes(vm.deformed).cwiseQuotient(tet_volumes(t));
    EXPECT_NEAR(ratio.minCoeff(), 8, 0.01);
    EXPECT_NEAR(ratio.maxCoeff(), 8, 0.01);
  }
  // factor 2 for x > 0.3, 1 elsewhere: the tets there grow most, none inverts
  Eigen::VectorXd f(t.T.rows());
  for (Eigen::Index k = 0; k < t.T.rows(); ++k) f[k] = tet_centroid(t, k).x() > 0.3 ? 2.0 : 1.0;
  VolumeMagnification vm;
  ASSERT_TRUE(magnify_by_scale(t, s.F, s.V.rows(), f, ScaleFieldParams{}, vm).ok());
  EXPECT_EQ(vm.inverted_tets, 0);
  EXPECT_EQ(vm.self_intersections, 0);
  const Eigen::VectorXd ratio = tet_volumes(vm.deformed).cwiseQuotient(tet_volumes(t));
  double in = 0, out = 0, nin = 0, nout = 0;
  for (Eigen::Index k = 0; k < t.T.rows(); ++k) {
    const double x = tet_centroid(t, k).x();
    if (x > 0.6) in += ratio[k], nin += 1;
    if (x < -0.3) out += ratio[k], nout += 1;
  }
  EXPECT_GT(in / nin, 2.5 * (out / nout)) << "magnified where the field asks";
}

// The generated plate [0, W]^2 x [0, t] with a hole of radius a at the origin: six planes and
// the hole's cylinder, which is no plane.
TEST(PlanarPatches, PlateHasSixPlanesAndNoCylinderPatch) {
  const TriMesh s = plate_with_hole_quarter(5, 1, 0.5, 0.1);
  const PlanarPatches pp = planar_patches(s);
  EXPECT_EQ(pp.normal.size(), 6u);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d c = (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2))).transpose() / 3;
    const bool on_cylinder = std::hypot(c.x(), c.y()) < 1.01 && c.z() > 1e-9 && c.z() < 0.5 - 1e-9;
    EXPECT_EQ(pp.face_patch[f] < 0, on_cylinder) << "face " << f;
    if (pp.face_patch[f] >= 0) {
      EXPECT_GT(std::abs(pp.normal[pp.face_patch[f]].dot(triangle_normal(s.V, s.F, f))), 1 - 1e-9);
    }
  }
}

namespace {

// The plate's quarter (half thickness 0.5) with a factor of 2 at the hole falling to 1 at
// radius 2.5, magnified by scale; per face (top, bottom, x = 0, y = 0, x = 5) the range of its
// coordinate after the deformation.
std::array<std::pair<double, double>, 5> plate_face_ranges(const ScaleFieldParams& p) {
  const double t_half = 0.5;
  const TriMesh s = plate_with_hole_quarter(5, 1, t_half, 0.25);
  TetMesh tets;
  EXPECT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  Eigen::VectorXd f(tets.T.rows());
  for (Eigen::Index k = 0; k < tets.T.rows(); ++k) {
    const Eigen::Vector3d c = tet_centroid(tets, k);
    f[k] = 1 + std::clamp(1 - (std::hypot(c.x(), c.y()) - 1) / 1.5, 0.0, 1.0);
  }
  VolumeMagnification vm;
  const Status st = magnify_by_scale(tets, s.F, s.V.rows(), f, p, vm);
  EXPECT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(vm.inverted_tets, 0);
  std::array<std::pair<double, double>, 5> range;
  range.fill({1e300, -1e300});
  auto add = [&](int k, double x) { range[k] = {std::min(range[k].first, x), std::max(range[k].second, x)}; };
  for (Eigen::Index v = 0; v < s.V.rows(); ++v) {
    const Eigen::Vector3d x0 = s.V.row(v).transpose(), x1 = vm.deformed.V.row(v).transpose();
    if (std::abs(x0.z() - t_half) < 1e-12) add(0, x1.z());
    if (std::abs(x0.z()) < 1e-12) add(1, x1.z());
    if (std::abs(x0.x()) < 1e-12) add(2, x1.x());
    if (std::abs(x0.y()) < 1e-12) add(3, x1.y());
    if (std::abs(x0.x() - 5) < 1e-12) add(4, x1.x());
  }
  return range;
}

double largest_spread(const std::array<std::pair<double, double>, 5>& range) {
  double spread = 0;
  for (const auto& [lo, hi] : range) spread = std::max(spread, hi - lo);
  return spread;
}

}  // namespace

// With keep_planes the plate's faces stay exactly in their planes (its creases stay where the
// grid padding finds them); without, the faces bulge.
TEST(MagnifyByScale, KeepsPlanarFacesPlanar) {
  ScaleFieldParams keep, none;
  keep.keep_planes = true;
  EXPECT_LT(largest_spread(plate_face_ranges(keep)), 1e-9);
  EXPECT_GT(largest_spread(plate_face_ranges(none)), 1e-2) << "the test would pass without the constraint";
}

// Nothing is held, so both start from the uniform scaling by the mean factor; with keep_planes
// the faces then stay in those planes, with float_planes each face stays one plane but moves
// along its normal (the outer face x = 5 comes back towards 5, the far part keeping factor 1).
TEST(MagnifyByScale, FloatingPlanesStayPlanarButMove) {
  ScaleFieldParams keep, floating;
  keep.keep_planes = true;
  floating.float_planes = true;
  const auto fl = plate_face_ranges(floating), kp = plate_face_ranges(keep);
  EXPECT_LT(largest_spread(fl), 1e-9) << "every face stays one plane";
  EXPECT_LT(largest_spread(kp), 1e-9);
  EXPECT_LT(fl[4].first, kp[4].first - 0.1) << "the outer face floats back: " << fl[4].first << " against " << kp[4].first;
  EXPECT_GT(fl[4].first, 5.0);
}
