#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "hexmag/aabb.h"
#include "hexmag/extract_polycube.h"
#include "hexmag/hex_topology.h"
#include "hexmag/io.h"
#include "hexmag/optimize.h"
#include "hexmag/pipeline.h"
#include "hexmag/quality.h"
#include "hexmag/segment.h"
#include "hexmag/polycube.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "hexmag/tetrahedralize.h"
#include "test_util.h"

using namespace hexmag;

namespace {

// every chart's area-weighted mean normal lies within `deg` degrees of its label's direction
double worst_chart_angle(const TriMesh& s, const PolycubeLabeling& lab) {
  std::vector<Eigen::Vector3d> sum(lab.chart_label.size(), Eigen::Vector3d::Zero());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d a = s.V.row(s.F(f, 0)), b = s.V.row(s.F(f, 1)), c = s.V.row(s.F(f, 2));
    sum[lab.chart[f]] += (b - a).cross(c - a);
  }
  double worst = 0;
  for (size_t c = 0; c < sum.size(); ++c)
    worst = std::max(worst, std::acos(std::clamp(sum[c].normalized().dot(label_direction(lab.frame, lab.chart_label[c])), -1.0, 1.0)));
  return worst * 180 / std::acos(-1.0);
}

}  // namespace

TEST(PolycubeLabel, BoxGetsItsSixFacesExactly) {
  const TriMesh s = test::box_surface(2, 1.5, 1);
  PolycubeLabeling lab;
  const Status st = label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(lab.valid());
  EXPECT_EQ(lab.chart_label.size(), 6u);
  EXPECT_EQ(lab.corners.size(), 8u);
  EXPECT_EQ(lab.repairs, 0);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    EXPECT_GT(triangle_normal(s.V, s.F, f).dot(label_direction(lab.frame, lab.label[f])), 1 - 1e-12);
}

TEST(PolycubeLabel, SphereIsACubeOfSixChartsAndEightCorners) {
  const TriMesh s = uv_sphere(1.0, 48);
  PolycubeLabeling lab;
  const Status st = label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(lab.chart_label.size(), 6u);
  EXPECT_EQ(lab.corners.size(), 8u);
  std::set<int> labels(lab.chart_label.begin(), lab.chart_label.end());
  EXPECT_EQ(labels.size(), 6u) << "one chart per direction";
  EXPECT_LT(worst_chart_angle(s, lab), 5.0);
  double total = 0;
  for (const double a : lab.chart_area) total += a;
  for (const double a : lab.chart_area) EXPECT_NEAR(a, total / 6, 0.1 * total / 6) << "about equal charts";
}

TEST(PolycubeLabel, SphereWithCylinderIsValidInARotatedFrame) {
  TriMesh s = sphere_with_cylinder(1, 0.3, 1, 48);
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  const Eigen::Matrix3d frame = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  PolycubeLabeling lab;
  const Status st = label_polycube(s, frame, PolycubeLabelParams{}, lab);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_TRUE(lab.valid()) << lab.problems();
  EXPECT_GE(lab.chart_label.size(), 6u);
  EXPECT_LT(worst_chart_angle(s, lab), 45.0);
}

TEST(PolycubeLabel, NoTriangleIsLeftAsATooth) {
  // A triangle two of whose neighbours carry one other label has its three corners on that
  // chart boundary, a line in the polycube: the labelling hands it to that label (unless a
  // neighbour has the opposite one).  The bear's working surface has some after its repairs
  // (two of them flattened tets in the polycube).
  TriMesh raw;
  ASSERT_TRUE(read_surface(test::data_dir() + "/meshes/bear.off", raw).ok());
  SegmentParams sp;
  Segmentation seg;
  ASSERT_TRUE(segment_surface(raw, sp, seg).ok());
  const TriMesh& s = seg.surface;
  PolycubeLabeling lab;
  ASSERT_TRUE(label_polycube(s, volume_principal_axes(s), PolycubeLabelParams{}, lab).ok());
  EXPECT_GT(lab.teeth, 0);  // 2 measured
  const auto ef = edge_faces_of(s.F);
  std::vector<std::vector<int>> nbr(s.F.rows());
  for (const auto& [e, fs] : ef)
    if (fs.size() == 2) {
      nbr[fs[0]].push_back(fs[1]);
      nbr[fs[1]].push_back(fs[0]);
    }
  long long teeth = 0;
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    for (int l = 0; l < 6; ++l) {
      if (l == lab.label[f]) continue;
      int same = 0;
      bool opposed = false;
      for (const int g : nbr[f]) {
        same += lab.label[g] == l;
        opposed = opposed || lab.label[g] == (l ^ 1);
      }
      teeth += same >= 2 && !opposed;
    }
  EXPECT_EQ(teeth, 0);
}

TEST(PolycubeLabel, TheSearchAloneRepairsTheBear) {
  // The bear's graph cut needs 6 greedy repairs; with none allowed the search must make the
  // labelling valid by itself, with every chart still near its label.
  TriMesh raw;
  ASSERT_TRUE(read_surface(test::data_dir() + "/meshes/bear.off", raw).ok());
  Segmentation seg;
  ASSERT_TRUE(segment_surface(raw, SegmentParams{}, seg).ok());
  const TriMesh& s = seg.surface;
  PolycubeLabelParams p;
  p.max_repair_rounds = 0;
  p.search_rounds = 0;
  PolycubeLabeling lab;
  EXPECT_FALSE(label_polycube(s, volume_principal_axes(s), p, lab).ok()) << "the graph cut alone is no polycube";
  const double unrepaired = problem_score(lab);
  EXPECT_GT(unrepaired, 0);
  p.search_rounds = 40;
  StageStats st("label");
  const Status ok = label_polycube(s, volume_principal_axes(s), p, lab, &st);
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_TRUE(lab.valid());
  EXPECT_EQ(problem_score(lab), 0);
  EXPECT_GT(lab.repairs, 0);
  EXPECT_LT(worst_chart_angle(s, lab), 60.0);
}

TEST(PolycubeLabel, InvalidLabellingsAreCounted) {
  // one of the box's two top triangles labelled -Z: two opposite charts side by side
  const TriMesh s = test::box_surface(1, 1, 1);
  PolycubeLabeling lab;
  ASSERT_TRUE(label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab).ok());
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    if (lab.label[f] == 4) {
      lab.label[f] = 5;
      break;
    }
  polycube_charts(s, 0.002, lab);
  EXPECT_FALSE(lab.valid());
  EXPECT_EQ(lab.opposite_adjacent, 1) << "the -Z triangle touches the +Z one";
  EXPECT_NE(lab.problems().find("opposite"), std::string::npos) << lab.problems();
}

namespace {

// Label and deform a closed surface; the polycube's charts must be planar and no tet inverted.
PolycubeMap deform(const TriMesh& s, const Eigen::Matrix3d& frame, PolycubeLabeling& lab) {
  TetMesh tets;
  EXPECT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  EXPECT_TRUE(label_polycube(s, frame, PolycubeLabelParams{}, lab).ok());
  PolycubeMap pm;
  StageStats st("polycube");
  const Status status = deform_to_polycube(tets, s.F, lab, PolycubeDeformParams{}, pm, &st);
  EXPECT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(pm.inverted_tets, 0);
  const Eigen::VectorXd vol = tet_volumes(pm.polycube);
  EXPECT_GT(vol.minCoeff(), 0);
  EXPECT_LT(pm.plane_error, 1e-9);
  return pm;
}

}  // namespace

TEST(PolycubeDeform, SphereBecomesABoxOfSixPlanes) {
  const TriMesh s = uv_sphere(1.0, 32);
  PolycubeLabeling lab;
  const PolycubeMap pm = deform(s, Eigen::Matrix3d::Identity(), lab);
  ASSERT_EQ(pm.chart_offset.size(), 6u);
  // +X and -X planes (and so on) a similar distance apart: a cube-like box
  double width[3] = {0, 0, 0};
  for (size_t c = 0; c < 6; ++c) width[lab.chart_label[c] / 2] += (lab.chart_label[c] % 2 == 0 ? 1 : -1) * pm.chart_offset[c];
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(width[k], 1.0) << "axis " << k;
    EXPECT_LT(width[k], 2.0) << "axis " << k;
  }
  // every surface vertex lies on the box: on one of the six planes
  const Eigen::MatrixX3d X = pm.polycube.V.topRows(s.V.rows());
  for (Eigen::Index v = 0; v < X.rows(); ++v) {
    double nearest = 1e300;
    for (size_t c = 0; c < 6; ++c) nearest = std::min(nearest, std::abs(X(v, lab.chart_label[c] / 2) - pm.chart_offset[c]));
    EXPECT_LT(nearest, 1e-9) << "vertex " << v;
  }
}

TEST(PolycubeDeform, ChordsAreSplit) {
  // A cube of twelve triangles: each face's diagonal joins two corners, a chord of its chart
  // (at a concave corner of a chart a chord could not lie in it).  Each is split at a vertex
  // on the face's plane, and the surface stays closed.
  TriMesh s;
  s.V.resize(8, 3);
  for (int v = 0; v < 8; ++v) s.V.row(v) << (v & 1), (v >> 1 & 1), (v >> 2 & 1);
  s.F.resize(12, 3);
  s.F << 0, 2, 1, 1, 2, 3, 4, 5, 6, 5, 7, 6, 0, 1, 4, 1, 5, 4, 2, 6, 3, 3, 6, 7, 0, 4, 2, 2, 4, 6, 1, 3, 5, 3, 7, 5;
  ASSERT_TRUE(check_surface("cube", s, SurfaceCheckParams{}).ok());
  PolycubeLabeling lab;
  PolycubeLabelParams lp;
  lp.compactness = 0;
  ASSERT_TRUE(label_polycube(s, Eigen::Matrix3d::Identity(), lp, lab).ok());
  TetMesh tets;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeMap pm;
  ASSERT_TRUE(deform_to_polycube(tets, s.F, lab, PolycubeDeformParams{}, pm).ok());
  EXPECT_EQ(pm.chords, 6);
  ASSERT_EQ(pm.faces.rows(), 24);
  TriMesh cube = polycube_surface(pm);
  EXPECT_TRUE(check_surface("cube", cube, SurfaceCheckParams{}).ok());
  for (const auto& [e, fs] : edge_faces_of(pm.faces)) {
    ASSERT_EQ(fs.size(), 2u);
    if (pm.face_chart[fs[0]] != pm.face_chart[fs[1]]) continue;
    const auto planes = [&](int v) { return (pm.plane_of.row(v).array() >= 0).count(); };
    EXPECT_EQ(std::min(planes(e.first), planes(e.second)), 1) << "a chord is left: " << e.first << "-" << e.second;
  }
  EXPECT_GT(tet_volumes(pm.polycube).minCoeff(), 0);
  for (Eigen::Index f = 0; f < pm.faces.rows(); ++f)
    EXPECT_GT(triangle_normal(pm.polycube.V, pm.faces, f).dot(label_direction(Eigen::Matrix3d::Identity(), pm.face_label[f])), 1 - 1e-9);
}

TEST(PolycubeDeform, SphereWithCylinderInARotatedFrame) {
  TriMesh s = sphere_with_cylinder(1, 0.3, 1, 32);
  ASSERT_TRUE(check_surface("shape", s, SurfaceCheckParams{}).ok());
  PolycubeLabeling lab;
  const PolycubeMap pm = deform(s, volume_principal_axes(s), lab);
  EXPECT_EQ(pm.chart_offset.size(), lab.chart_label.size());
}

TEST(PolycubeDeform, RemeshedSphereWithCylinderHasNoInvertedTet) {
  // The working resolution the mesher uses: Gregson-style rotation rounds folded 7,336 tets of
  // this one; the flattening keeps every tet positive (an edge under a curved chart is split).
  const TriMesh raw = sphere_with_cylinder(1, 0.3, 1, 64);
  SegmentParams sp;
  sp.target_faces = 4000;
  Segmentation seg;
  ASSERT_TRUE(segment_surface(raw, sp, seg).ok());
  PolycubeLabeling lab;
  const PolycubeMap pm = deform(seg.surface, volume_principal_axes(seg.surface), lab);
  EXPECT_EQ(pm.chart_offset.size(), lab.chart_label.size());
  EXPECT_LT(pm.misfit_deg, 10.0) << "the flattening rounds leave every chart within a few degrees of its plane";
}

TEST(PolycubeAlign, ARotatedBoxTurnsBackAsAWhole) {
  // A box turned 25 degrees about z, in the frame x, y, z: its four sides lie 25 degrees from
  // their nearest axes.  The rounds turn it back without bending it.
  TriMesh s = test::box_surface(2, 1.5, 1);
  const double deg = std::acos(-1.0) / 180;
  s.V = (s.V * Eigen::AngleAxisd(25 * deg, Eigen::Vector3d::UnitZ()).toRotationMatrix().transpose()).eval();
  TetMesh tets;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeAlignParams p;
  p.rounds = 8;
  Eigen::MatrixX3d V;
  StageStats st("align");
  const Status a = align_to_axes(tets, s.F, Eigen::Matrix3d::Identity(), p, V, &st);
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_EQ(V.rows(), tets.V.rows());
  EXPECT_GT(tet_volumes(TetMesh{V, tets.T}).minCoeff(), 0);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f)
    EXPECT_GT(triangle_normal(V, s.F, f).cwiseAbs().maxCoeff(), std::cos(3 * deg)) << "triangle " << f;
  for (int u = 0; u < 8; ++u)
    for (int v = u + 1; v < 8; ++v)
      EXPECT_NEAR((V.row(u) - V.row(v)).norm(), (s.V.row(u) - s.V.row(v)).norm(), 0.02) << "corners " << u << ", " << v;
  double before = -1, after = -1;
  for (const auto& [key, value] : st.figures) {
    if (key == "axis_angle_before") before = value;
    if (key == "axis_angle_after") after = value;
  }
  EXPECT_GT(before, 10.0);
  EXPECT_LT(after, 3.0);
  // the labelling of the aligned box is exact, and the deformation starts from it
  PolycubeLabeling lab;
  ASSERT_TRUE(label_polycube(TriMesh{V.topRows(s.V.rows()), s.F}, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab).ok());
  EXPECT_EQ(lab.chart_label.size(), 6u);
  PolycubeMap pm;
  const Status d = deform_to_polycube(tets, s.F, lab, PolycubeDeformParams{}, pm, nullptr, &V);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(pm.turned_labels, 0);
  EXPECT_GT(tet_volumes(pm.polycube).minCoeff(), 0);
  EXPECT_LT(pm.plane_error, 1e-9);
}

TEST(PolycubeAlign, BadInputIsAnError) {
  TetMesh tets;
  const TriMesh s = test::box_surface();
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  Eigen::MatrixX3d V;
  PolycubeAlignParams p;
  p.rounds = 2;
  p.growth = 0.5;
  EXPECT_FALSE(align_to_axes(tets, s.F, Eigen::Matrix3d::Identity(), p, V).ok());
  p.growth = 1.5;
  Eigen::MatrixX3i off = s.F;
  off(0, 0) = static_cast<int>(tets.V.rows());
  EXPECT_FALSE(align_to_axes(tets, off, Eigen::Matrix3d::Identity(), p, V).ok()) << "a triangle off the tets";
  TetMesh flipped = tets;
  flipped.T.col(0).swap(flipped.T.col(1));
  const Status st = align_to_axes(flipped, s.F, Eigen::Matrix3d::Identity(), p, V);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("inverted"), std::string::npos) << st.message();
  // a start that inverts a tet is refused by the deformation
  PolycubeLabeling lab;
  ASSERT_TRUE(label_polycube(s, Eigen::Matrix3d::Identity(), PolycubeLabelParams{}, lab).ok());
  Eigen::MatrixX3d mirrored = tets.V;
  mirrored.col(0) *= -1;
  PolycubeMap pm;
  EXPECT_FALSE(deform_to_polycube(tets, s.F, lab, PolycubeDeformParams{}, pm, nullptr, &mirrored).ok());
}

namespace {

// The polycube hex mesh of a closed surface at about n hexes.
PolycubeExtraction polycube_mesh(const TriMesh& s, long long n, double padding) {
  TetMesh tets;
  EXPECT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeParams p;
  p.target_hexes = n;
  p.padding = padding;
  PolycubeExtraction out;
  StageStats st("extract polycube");
  const Status status = extract_polycube(tets, s, p, out, &st);
  EXPECT_TRUE(status.ok()) << status.message();
  return out;
}

}  // namespace

TEST(ExtractPolycube, SphereIsAPaddedCubeOfLatticeHexes) {
  const TriMesh s = uv_sphere(1.0, 32);
  const PolycubeExtraction pc = polycube_mesh(s, 3000, 0.3);
  const HexMesh& m = pc.hex.mesh;
  ASSERT_GT(m.H.rows(), 0);
  EXPECT_NEAR(static_cast<double>(m.H.rows()), 3000.0, 0.2 * 3000);
  EXPECT_EQ(pc.lattice_hexes + pc.padding_hexes, m.H.rows());
  // the planes were moved to multiples of h
  for (const double o : pc.map.plane_offset) EXPECT_NEAR(o / pc.h, std::round(o / pc.h), 1e-9);
  // a box of n0 x n1 x n2 lattice cells with one padding hex on each boundary quad
  std::array<long long, 3> n{};
  for (int k = 0; k < 3; ++k) {
    double lo = 1e300, hi = -1e300;
    for (size_t c = 0; c < pc.labeling.chart_label.size(); ++c)
      if (pc.labeling.chart_label[c] / 2 == k) {
        lo = std::min(lo, pc.map.chart_offset[c]);
        hi = std::max(hi, pc.map.chart_offset[c]);
      }
    n[k] = std::llround((hi - lo) / pc.h);
  }
  EXPECT_EQ(pc.lattice_hexes, n[0] * n[1] * n[2]);
  EXPECT_EQ(pc.padding_hexes, 2 * (n[0] * n[1] + n[1] * n[2] + n[0] * n[2]));
  // valid, with every surface vertex on the sphere, and the simple structure of a padded cube:
  // 7 base-complex components (the core and the padding of each face: pillowing puts no hex
  // on an edge or a corner)
  QualityReport q;
  ASSERT_TRUE(quality_report(m, &s, QualityParams{}, q).ok());
  EXPECT_EQ(q.inverted_count, 0);
  // the worst hexes are the padding's at the cube's corners, where three boundary quads meet
  // at 120 degrees on the sphere (measured 0.195; 0.004 before the interior was smoothed)
  EXPECT_GT(q.min_scaled_jacobian, 0.15);
  EXPECT_GT(q.avg_scaled_jacobian, 0.85);
  EXPECT_EQ(q.base_complex_components, 7);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (pc.hex.on_surface[v]) {
      EXPECT_NEAR(m.V.row(v).norm(), 1.0, 0.01) << "vertex " << v;
    }
  // the cube's edges lie on the smooth sphere: no vertex is kept on a crease or a corner
  EXPECT_EQ(std::count_if(pc.hex.feature.begin(), pc.hex.feature.end(), [](char f) { return f != 0; }), 0);
}

TEST(ExtractPolycube, WithoutPaddingTheLatticeBoundaryIsTheSurface) {
  const TriMesh s = uv_sphere(1.0, 32);
  const PolycubeExtraction pc = polycube_mesh(s, 2000, 0.0);
  EXPECT_EQ(pc.padding_hexes, 0);
  EXPECT_EQ(pc.hex.mesh.H.rows(), pc.lattice_hexes);
  const HexTopology t = hex_topology(pc.hex.mesh);
  for (Eigen::Index v = 0; v < pc.hex.mesh.V.rows(); ++v) EXPECT_EQ(pc.hex.on_surface[v] != 0, t.vertex_on_boundary[v] != 0);
}

TEST(ExtractPolycube, ATwoPlaneSlabNeverCollapses) {
  // a flat box 20 h long and 0.3 h thick: its two opposite planes stay a lattice step apart
  const TriMesh s = test::box_surface(2.0, 2.0, 0.03);
  TetMesh tets;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeParams p;
  p.h = 0.1;
  p.padding = 0;
  p.principal_axes = false;
  p.label.compactness = 0;  // the thin sides keep their labels
  PolycubeExtraction out;
  const Status st = extract_polycube(tets, s, p, out);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(out.lattice_hexes, 20 * 20 * 1);
}

TEST(ExtractPolycube, BadInputIsAnError) {
  const TriMesh s = uv_sphere(1.0, 16);
  TetMesh tets;
  ASSERT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeParams p;
  p.padding = 0.7;
  PolycubeExtraction out;
  const Status st = extract_polycube(tets, s, p, out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("padding"), std::string::npos) << st.message();
}

namespace {

// The polycube hex mesh of a closed surface at element size h, labelled along x, y, z.
PolycubeExtraction polycube_mesh_xyz(const TriMesh& s, double h, StageStats* st) {
  TetMesh tets;
  EXPECT_TRUE(tetrahedralize(s, TetParams{}, tets).ok());
  PolycubeParams p;
  p.h = h;
  p.principal_axes = false;
  p.label.compactness = 0;  // flat faces: the normals decide
  PolycubeExtraction out;
  const Status status = extract_polycube(tets, s, p, out, st);
  EXPECT_TRUE(status.ok()) << status.message();
  return out;
}

}  // namespace

TEST(ExtractPolycube, ABoxBoundedByCreasesGetsNoPadding) {
  // every chart of a box runs along creases: the lattice is the box, nothing to pad
  const TriMesh s = test::box_surface(1.0, 0.6, 0.4);
  StageStats st("extract polycube");
  const PolycubeExtraction pc = polycube_mesh_xyz(s, 0.1, &st);
  ASSERT_EQ(pc.chart_padded.size(), 6u);
  EXPECT_EQ(std::count(pc.chart_padded.begin(), pc.chart_padded.end(), 0), 6);
  EXPECT_EQ(pc.padding_hexes, 0);
  EXPECT_EQ(pc.lattice_hexes, 10 * 6 * 4);
  const Eigen::VectorXd sj = scaled_jacobian(pc.hex.mesh);
  EXPECT_GT(sj.minCoeff(), 0.99);
  // the box's edges are creases and its corners corners: the lattice vertices on them are kept
  // there (4 x (9 + 5 + 3) inside the edges, 8 corners)
  EXPECT_EQ(std::count(pc.hex.feature.begin(), pc.hex.feature.end(), 1), 4 * (9 + 5 + 3));
  EXPECT_EQ(std::count(pc.hex.feature.begin(), pc.hex.feature.end(), 2), 8);
}

TEST(ExtractPolycube, OnlyTheHolesWallOfAPlateIsPadded) {
  // the symmetric eighth of a plate with a hole: its flat faces are bounded by creases and stay
  // lattice faces; the hole's curved wall is padded, and its padding hexes meet the flat faces at
  // the rim in a ring of quads (one face on the wall, one on the flat face)
  const double a = 0.3;
  const TriMesh s = plate_with_hole_quarter(1.0, a, 0.2, 0.04);
  StageStats st("extract polycube");
  const PolycubeExtraction pc = polycube_mesh_xyz(s, 0.05, &st);
  ASSERT_EQ(pc.chart_padded.size(), pc.labeling.chart_label.size());
  std::vector<int> on_wall(pc.chart_padded.size(), 1);
  for (Eigen::Index f = 0; f < s.F.rows(); ++f) {
    const Eigen::Vector3d c = (s.V.row(s.F(f, 0)) + s.V.row(s.F(f, 1)) + s.V.row(s.F(f, 2))).transpose() / 3;
    if (std::abs(std::hypot(c.x(), c.y()) - a) > 0.02) on_wall[pc.labeling.chart[f]] = 0;
  }
  ASSERT_GE(std::count(on_wall.begin(), on_wall.end(), 1), 1);
  for (size_t c = 0; c < on_wall.size(); ++c) EXPECT_EQ(pc.chart_padded[c] != 0, on_wall[c] != 0) << "chart " << c;
  EXPECT_GT(pc.padding_hexes, 0);
  EXPECT_EQ(pc.lattice_hexes + pc.padding_hexes, pc.hex.mesh.H.rows());
  QualityReport q;
  ASSERT_TRUE(quality_report(pc.hex.mesh, &s, QualityParams{}, q).ok());
  EXPECT_EQ(q.inverted_count, 0);
  EXPECT_GT(q.min_scaled_jacobian, 0.7);  // measured 0.855
  EXPECT_LT(q.base_complex_components, 10);
  EXPECT_LT(q.hausdorff_permille, 3.0);
}

TEST(ExtractPolycube, GuardedSlidingRaisesTheSpheresWorstPaddingHexes) {
  // The padded cube in the sphere starts valid with its worst hexes at the cube's corners; the
  // pipeline's polycube optimizer (short sliding rounds, each projection guarded) moves the
  // surface vertices along the sphere, keeps them on it, and never makes the worst hex worse.
  const TriMesh s = uv_sphere(1.0, 32);
  const PolycubeExtraction pc = polycube_mesh(s, 3000, 0.3);
  HexMesh m = pc.hex.mesh;
  OptimizeReport r;
  const Status o = optimize_hex(s, pc.hex.on_surface, pc.hex.feature, pc.hex.labels,
                                PipelineParams::polycube_optimize_params(), m, &r);
  ASSERT_TRUE(o.ok()) << o.message();
  EXPECT_EQ(r.inverted_after, 0);
  EXPECT_FALSE(r.kept_input);
  EXPECT_EQ(r.polish_rounds, 20);
  EXPECT_GT(r.min_sj_after, r.min_sj_before + 0.2);  // measured 0.195 -> 0.537
  EXPECT_GT(r.avg_sj_after, 0.85);
  for (Eigen::Index v = 0; v < m.V.rows(); ++v)
    if (pc.hex.on_surface[v]) {
      EXPECT_NEAR(m.V.row(v).norm(), 1.0, 0.01) << "vertex " << v;
    }
}

TEST(PipelinePolycube, ItsMeshSlidesOnTheWorkingSurfaceNotTheFittingOne) {
  // With a fitting surface, the grid's mesh is optimized on it in the original space, the
  // polycube's on the working surface (on the fitting surface the magnified bear fell from 0.333
  // to 0.145, bench/README.md, session 27).  Here the fitting surface is the working surface
  // offset by 0.001 (the radii are 1 and 0.3), so each boundary vertex tells which surface it
  // was kept on.  The cylinder is magnified, so the optimizer in the original space has work to
  // do and keeps its result (unmagnified, it found nothing to better and handed back its input;
  // so does the library's grid optimizer here, whose worst-hex search is off by default).
  Segmentation seg;
  SegmentParams sp;
  sp.target_faces = 3000;
  ASSERT_TRUE(segment_surface(sphere_with_cylinder(1, 0.3, 1, 48), sp, seg).ok());
  ASSERT_TRUE(select_rois("auto", {}, sp, seg).ok());
  // the fitting surface: each vertex moved 0.001 along its (area-weighted) normal
  seg.fit_surface = seg.surface;
  Eigen::MatrixX3d normal = Eigen::MatrixX3d::Zero(seg.surface.V.rows(), 3);
  for (Eigen::Index f = 0; f < seg.surface.F.rows(); ++f) {
    const Eigen::Vector3d a = seg.surface.V.row(seg.surface.F(f, 0)), b = seg.surface.V.row(seg.surface.F(f, 1)),
                          c = seg.surface.V.row(seg.surface.F(f, 2));
    for (int k = 0; k < 3; ++k) normal.row(seg.surface.F(f, k)) += (b - a).cross(c - a).transpose();
  }
  seg.fit_surface.V += 0.001 * normal.rowwise().normalized();
  const TriangleTree working(seg.surface.V, seg.surface.F), fitting(seg.fit_surface.V, seg.fit_surface.F);
  PipelineParams p;
  p.extractor = "polycube";
  p.grid.target_hexes = 2000;
  PipelineResult out;
  const Status s = run_pipeline(seg, p, out);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_TRUE(out.optimized.ok()) << out.optimized.message();
  ASSERT_EQ(out.extractor, "polycube");
  long long on = 0, near_working = 0, near_fitting = 0;
  for (Eigen::Index v = 0; v < out.mesh.V.rows(); ++v)
    if (out.grid.on_surface[v]) {
      const Eigen::Vector3d x = out.mesh.V.row(v).transpose();
      ++on;
      near_working += working.squared_distance(x) < 2.5e-4 * 2.5e-4;
      near_fitting += fitting.squared_distance(x) < 2.5e-4 * 2.5e-4;
    }
  ASSERT_GT(on, 500);
  // (a few vertices at the cap's rim, where the offset surface is nearer, may count for both;
  // sliding on the fitting surface, none lay near the working one)
  EXPECT_GT(near_working, 0.95 * on);
  EXPECT_LT(near_fitting, 0.05 * on);
}
