// hexmag segment on the public models of libcgal-demo (checks that can fail, no pictures).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include "cli/cli_util.h"
#include "hexmag/io.h"
#include "hexmag/shapes.h"
#include "hexmag/surface_check.h"
#include "test_util.h"

using namespace hexmag;
using test::CliRun;
using test::model;
using test::read_json;
using test::run;

namespace {

struct Result {
  nlohmann::json j;
  TriMesh surface;
};

Result segment(const std::string& name, const std::string& extra = "") {
  Result r;
  const std::string json = test::tmp_path(name + "_seg.json"), ply = test::tmp_path(name + "_seg.ply");
  const CliRun c = run("segment " + model(name) + " --json " + json + " -o " + ply + " " + extra);
  EXPECT_EQ(c.code, 0) << c.err;
  if (c.code != 0) return r;
  r.j = read_json(json);
  EXPECT_TRUE(read_surface(ply, r.surface).ok());
  return r;
}

int largest(const nlohmann::json& j) {
  int best = 0;
  for (const auto& s : j["segments"])
    if (s["area"].get<double>() > j["segments"][best]["area"].get<double>()) best = s["id"].get<int>();
  return best;
}

int rois(const nlohmann::json& j) {
  int n = 0;
  for (const auto& s : j["segments"]) n += s["roi"].get<bool>();
  return n;
}

}  // namespace

TEST(CliSegment, EveryPublicModelFinishesAndKeepsItsBody) {
  for (const char* name : {"bunny00", "fandisk", "anchor"}) {
    const Result r = segment(name);
    ASSERT_FALSE(r.j.is_null()) << name;
    EXPECT_FALSE(r.j["segments"][largest(r.j)]["roi"].get<bool>()) << name << ": the largest segment is an ROI";
    EXPECT_EQ(r.j["face_segment"].size(), static_cast<size_t>(r.surface.F.rows()));
  }
}

TEST(CliSegment, BearEarsAndLimbsAreTheRois) {
  // Body (with head) is the largest segment, not an ROI; every ROI lies mostly outside the
  // body's median radius around the body's centroid.  Measured: 6 ROIs, 68-100% of each ROI's
  // faces outside that radius; the count is not pinned.
  const Result r = segment("bear");
  ASSERT_FALSE(r.j.is_null());
  const int body = largest(r.j);
  EXPECT_FALSE(r.j["segments"][body]["roi"].get<bool>());
  EXPECT_GE(rois(r.j), 4);
  const auto& lab = r.j["face_segment"];
  auto centroid = [&](Eigen::Index f) {
    return ((r.surface.V.row(r.surface.F(f, 0)) + r.surface.V.row(r.surface.F(f, 1)) + r.surface.V.row(r.surface.F(f, 2))) / 3).eval();
  };
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  std::vector<double> d;
  int nb = 0;
  for (Eigen::Index f = 0; f < r.surface.F.rows(); ++f)
    if (lab[f].get<int>() == body) {
      c += centroid(f);
      ++nb;
    }
  c /= nb;
  for (Eigen::Index f = 0; f < r.surface.F.rows(); ++f)
    if (lab[f].get<int>() == body) d.push_back((centroid(f) - c).norm());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  const double radius = d[d.size() / 2];
  for (const auto& s : r.j["segments"]) {
    if (!s["roi"].get<bool>()) continue;
    int out = 0, all = 0;
    for (Eigen::Index f = 0; f < r.surface.F.rows(); ++f)
      if (lab[f].get<int>() == s["id"].get<int>()) {
        ++all;
        out += (centroid(f) - c).norm() > radius;
      }
    EXPECT_GE(out, 0.6 * all) << "ROI " << s["id"] << " lies inside the body";
  }
}

TEST(CliSegment, ElephantBodyIsNotAnRoiAndThinPartsAre) {
  const Result r = segment("elephant", "--sdf");
  ASSERT_FALSE(r.j.is_null());
  const int body = largest(r.j);
  EXPECT_FALSE(r.j["segments"][body]["roi"].get<bool>());
  EXPECT_GE(rois(r.j), 3);
  // Independent check: every ROI is thinner than the body by the ray-cast shape diameter too.
  for (const auto& s : r.j["segments"]) {
    if (s["roi"].get<bool>()) {
      EXPECT_LT(s["sdf_radius"].get<double>(), r.j["segments"][body]["sdf_radius"].get<double>()) << s["id"];
    }
  }
}

TEST(CliSegment, KnotRoisAreWhereTheTubeIsThinner) {
  // CGAL's knot.off is not a uniform tube: where the strands cross in the middle it is about
  // half as thick (skeleton distance 0.04-0.05 against 0.09, ray-cast SDF/2 0.033-0.043 against
  // 0.087-0.090).  So it has ROIs; the ray-cast SDF, computed independently, must agree.
  const Result r = segment("knot", "--sdf");
  ASSERT_FALSE(r.j.is_null());
  double thick = 0;
  for (const auto& s : r.j["segments"])
    if (!s["roi"].get<bool>()) thick = std::max(thick, s["sdf_radius"].get<double>());
  for (const auto& s : r.j["segments"]) {
    if (s["roi"].get<bool>()) {
      EXPECT_LT(s["sdf_radius"].get<double>(), 0.75 * thick) << s["id"];
    }
  }
}

TEST(CliSegment, TwoRunsIdentical) {
  const std::string a = test::tmp_path("det_a.json"), b = test::tmp_path("det_b.json");
  ASSERT_EQ(run("segment " + model("bear") + " --json " + a).code, 0);
  ASSERT_EQ(run("segment " + model("bear") + " --json " + b).code, 0);
  const auto ja = read_json(a), jb = read_json(b);
  EXPECT_EQ(ja["face_segment"], jb["face_segment"]);
  EXPECT_EQ(ja["segments"], jb["segments"]);
}

// Isotropic remeshing to 8,000 faces makes CGAL's dino intersect itself (11 face pairs, where two
// parts lie closer than an edge).  Its 7,828 input faces are then the working surface, said in a
// warning, and that surface is free of self-intersections.  Armadillo's 52,000 are too many to
// keep: a one-line error that names the file, the cause and what to try.
TEST(CliSegment, RemeshingThatCrossesItselfFallsBackToTheInput) {
  const Result r = segment("dino");
  ASSERT_FALSE(r.j.is_null());
  EXPECT_EQ(r.j["faces"].get<long long>(), 7828);
  EXPECT_EQ(r.surface.F.rows(), 7828);
  std::string warnings;
  for (const auto& st : r.j["stages"])
    if (st.contains("warnings"))
      for (const auto& w : st["warnings"]) warnings += w.get<std::string>() + "\n";
  EXPECT_NE(warnings.find("intersect itself"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find("the input's 7828 faces are the working surface"), std::string::npos) << warnings;
  TriMesh working = r.surface;
  const Status sc = check_surface("dino working surface", working, SurfaceCheckParams{});
  EXPECT_TRUE(sc.ok()) << sc.message();
  const CliRun c = run("segment " + model("armadillo"));
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("armadillo.off"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("intersect itself"), std::string::npos) << c.err;
  EXPECT_NE(c.err.find("--faces 0"), std::string::npos) << c.err;
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 2) << "a progress line and the error: " << c.err;
}

TEST(CliSegment, BadInput) {
  const std::string open = test::tmp_path("open_seg.off");
  TriMesh s = uv_sphere(1, 16);
  s.F.conservativeResize(s.F.rows() - 1, 3);
  ASSERT_TRUE(write_surface(open, s).ok());
  CliRun r = run("segment " + open);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not closed"), std::string::npos) << r.err;
  r = run("segment " + model("bear") + " --scale 99=2");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--scale"), std::string::npos) << r.err;
  EXPECT_EQ(run("segment " + model("bear") + " --faces 10").code, 2);
  EXPECT_EQ(run("segment " + model("bear") + " --max-scale nan").code, 2);
}

// hexmag polycube: the public models the polycube issue names get valid labellings, written as
// a coloured working surface (every face one of the six label colours); bad options fail in a line.
TEST(CliPolycube, PublicModelsGetValidLabellings) {
  for (const std::string name : {"bunny00", "bear", "elephant", "pipe"}) {
    const std::string ply = test::tmp_path(name + "_pc.ply");
    const CliRun c = run("polycube " + model(name) + " -o " + ply);
    EXPECT_EQ(c.code, 0) << name << ": " << c.err;
    EXPECT_NE(c.out.find("a valid polycube labelling"), std::string::npos) << c.out;
    TriMesh s;
    ASSERT_TRUE(read_surface(ply, s).ok()) << ply;
    EXPECT_GT(s.F.rows(), 1000);
    std::ifstream in(ply);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("property uchar red"), std::string::npos) << "faces coloured by label";
  }
  const CliRun bad = run("polycube " + model("bear") + " --axes diagonal");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--axes must be 'principal' or 'xyz', not 'diagonal'"), std::string::npos) << bad.err;
  const CliRun missing = run("polycube /nonexistent.off");
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("/nonexistent.off"), std::string::npos) << missing.err;
}

// The repairs' merges label some of bunny00's triangles more than 90 degrees from their normals
// (340 of 9,500).  The prisms over the surface triangles turn every one of them round during
// the flattening; without the prisms 272 stayed turned and the exact step left 231 tets
// inverted.  Laying the polycube's surface out first (its chords split, its edges spaced from
// corner to corner) leaves none; the snap with the surface free left 5.
TEST(CliPolycube, Bunny00FlattensIntoAValidPolycube) {
  const std::string cube = test::tmp_path("bunny00_cube.ply");
  const CliRun c = run("polycube " + model("bunny00") + " --polycube " + cube);
  EXPECT_EQ(c.code, 0) << c.err;
  EXPECT_NE(c.out.find("turned_triangles 0,"), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("inverted_tets 0,"), std::string::npos) << c.out;
  TriMesh s;
  ASSERT_TRUE(read_surface(cube, s).ok());
  EXPECT_TRUE(check_surface(cube, s, SurfaceCheckParams{}).ok()) << "the polycube's surface is closed and manifold";
}
