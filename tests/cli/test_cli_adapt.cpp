#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "cli_util.h"
#include "hexmag/io.h"

using namespace hexmag;
using test::run;

namespace {

std::string write_case(const std::string& name, const std::string& text) {
  const std::string p = test::tmp_path(name);
  std::ofstream(p) << text;
  return p;
}

const char* kPlate = R"({
  "name": "plate",
  "model": {"shape": "plate_with_hole", "W": 5, "a": 1, "t": 1, "spacing": 0.125},
  "mesh": {"target_hex": 800, "grid_axes": "xyz"},
  "material": {"E": 1000, "nu": 0.3},
  "supports": [
    {"plane": {"axis": "x", "value": 0}, "components": "x"},
    {"plane": {"axis": "y", "value": 0}, "components": "y"},
    {"plane": {"axis": "z", "value": 0}, "components": "z"}],
  "loads": [{"type": "traction", "plane": {"axis": "x", "value": 5}, "traction": [1, 0, 0]}],
  "qoi": {"type": "max_stress", "component": "xx"}
})";

// mean hex volume of the hexes whose centroid lies within r of the vertical line through
// (cx, cy) (the hole's axis, the bracket's re-entrant edge), over that of the hexes farther than R
double far_over_near_size(const std::string& vtu, double r, double R, double cx = 0, double cy = 0) {
  HexMesh m;
  EXPECT_TRUE(read_hex_mesh(vtu, m).ok()) << vtu;
  double vn = 0, vf = 0, nn = 0, nf = 0;
  for (Eigen::Index e = 0; e < m.H.rows(); ++e) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero(), lo = m.V.row(m.H(e, 0)).transpose(), hi = lo;
    for (int k = 0; k < 8; ++k) {
      c += m.V.row(m.H(e, k)).transpose() / 8;
      lo = lo.cwiseMin(m.V.row(m.H(e, k)).transpose());
      hi = hi.cwiseMax(m.V.row(m.H(e, k)).transpose());
    }
    const double rho = std::hypot(c.x() - cx, c.y() - cy), v = (hi - lo).prod();
    if (rho < r) vn += v, nn += 1;
    if (rho > R) vf += v, nf += 1;
  }
  return (vf / nf) / (vn / nn);
}

}  // namespace

TEST(CliAdapt, LoopRefinesWhereTheErrorIsAndWritesItsTables) {
  const std::string c = write_case("adapt_plate.json", kPlate), dir = test::tmp_path("adapt_plate_out");
  const auto r = run("adapt " + c + " -o " + dir + " --iterations 2 --start 800 --growth 1.2 --uniform 800");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = test::read_json(dir + "/convergence.json");
  ASSERT_EQ(j["rows"].size(), 3u);
  EXPECT_NE(j["stop_reason"].get<std::string>().find("iteration limit"), std::string::npos);
  for (const auto& row : j["rows"]) {
    EXPECT_GT(row["min_scaled_jacobian"].get<double>(), 0) << row.dump();
    EXPECT_GT(row["relative_error"].get<double>(), 0);
    EXPECT_LT(row["relative_error"].get<double>(), 1);
    EXPECT_GT(row["dofs"].get<long long>(), 0);
  }
  EXPECT_EQ(j["rows"][0]["max_scale"].get<double>(), 1.0);
  EXPECT_GT(j["rows"][1]["max_scale"].get<double>(), 1.5);
  // the first mesh is uniform; the second has smaller hexes at the hole, where the error was
  const double before = far_over_near_size(dir + "/adaptive_0.vtu", 1.6, 3.5);
  const double after = far_over_near_size(dir + "/adaptive_1.vtu", 1.6, 3.5);
  EXPECT_LT(before, 2.0) << "uniform";
  EXPECT_GT(after, 1.8 * before) << "refined at the hole";
  std::ifstream csv(dir + "/convergence.csv");
  std::string line;
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  EXPECT_EQ(lines, 4);
  std::ifstream svg(dir + "/convergence.svg");
  std::getline(svg, line);
  EXPECT_EQ(line.rfind("<svg", 0), 0u);
}

// Route (a): the faces along the bracket's re-entrant edge, where the error is, become an ROI
// magnified in its box; the hexes there come out smaller.
TEST(CliAdapt, RoiBoxRouteRefinesTheReentrantEdge) {
  const std::string c = write_case("adapt_bracket.json", R"({
    "model": {"shape": "l_bracket", "arm": 2, "width": 1, "t": 0.5, "spacing": 0.05},
    "mesh": {"target_hex": 1500, "grid_axes": "xyz"},
    "material": {"E": 1000, "nu": 0.3},
    "supports": [{"plane": {"axis": "y", "value": 2}, "components": "xyz"}],
    "loads": [{"type": "traction", "plane": {"axis": "x", "value": 2}, "total_force": [0, -1, 0]}],
    "qoi": {"type": "strain_energy"},
    "adapt": {"route": "boxes", "max_scale": 2.5}
  })");
  const std::string dir = test::tmp_path("adapt_bracket_out");
  // (at 800 hexes and triangles of 0.1 the box's factor had to drop to 1.3 for the surface not
  // to intersect itself, and the refinement did not show)
  const auto r = run("adapt " + c + " -o " + dir + " --iterations 2 --start 1500 --growth 1.2 --uniform 1500");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = test::read_json(dir + "/convergence.json");
  ASSERT_EQ(j["rows"].size(), 3u);
  EXPECT_GT(j["rows"][1]["min_scaled_jacobian"].get<double>(), 0);
  const double before = far_over_near_size(dir + "/adaptive_0.vtu", 0.3, 0.8, 1, 1);
  const double after = far_over_near_size(dir + "/adaptive_1.vtu", 0.3, 0.8, 1, 1);
  EXPECT_LT(before, 2.0) << "uniform";
  EXPECT_GT(after, 1.8 * before) << "refined at the re-entrant edge";
  const auto bad = run("adapt " + c + " -o " + dir + " --route magic");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("adapt_bracket.json: adapt: route must be 'scale' or 'boxes', not 'magic'"), std::string::npos) << bad.err;
}

TEST(CliAdapt, StopsAtTheTargetError) {
  const std::string c = write_case("adapt_plate2.json", kPlate), dir = test::tmp_path("adapt_plate_out2");
  const auto r = run("adapt " + c + " -o " + dir + " --iterations 3 --target-error 0.9 --uniform 800");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = test::read_json(dir + "/convergence.json");
  EXPECT_EQ(j["rows"].size(), 2u) << "one adaptive mesh, one uniform";
  EXPECT_NE(j["stop_reason"].get<std::string>().find("below the target"), std::string::npos);
}

TEST(CliAdapt, BadCasesGiveOneLineErrors) {
  const auto missing = run("adapt /nonexistent/case.json -o " + test::tmp_path("adapt_x"));
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.err.find("/nonexistent/case.json: cannot open"), std::string::npos) << missing.err;
  const std::string bad = write_case("adapt_bad.json", R"({"model": {"shape": "teapot"}})");
  const auto r = run("adapt " + bad + " -o " + test::tmp_path("adapt_y"));
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("adapt_bad.json: unknown shape 'teapot'"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;  // progress line + error
  const std::string notjson = write_case("adapt_notjson.json", "{ nope");
  EXPECT_EQ(run("adapt " + notjson).code, 1);
  const std::string c = write_case("adapt_plate3.json", kPlate);
  EXPECT_EQ(run("adapt " + c + " --iterations 0").code, 2);
  EXPECT_EQ(run("adapt " + c + " --growth nan").code, 2);
  const std::string planes = write_case("adapt_planes.json", R"({"model": {"shape": "l_bracket"}, "mesh": {"keep_planes": "yes"}})");
  const auto p = run("adapt " + planes + " -o " + test::tmp_path("adapt_z"));
  EXPECT_EQ(p.code, 1);
  EXPECT_NE(p.err.find("adapt_planes.json: mesh.keep_planes must be true or false"), std::string::npos) << p.err;
}

TEST(CliCompare, UniformAndAdaptiveAtTheSameCountAgainstAReference) {
  // a sphere with a thin cylinder: the cylinder is the automatic ROI
  const std::string c = write_case("compare_sc.json", R"({
    "name": "sphere_cylinder",
    "model": {"shape": "sphere_with_cylinder", "R": 1, "r": 0.3, "L": 1, "segments": 48},
    "mesh": {"target_hex": 800},
    "material": {"E": 1000, "nu": 0.3, "rho": 1},
    "analysis": "modal", "modes": 4,
    "qoi": {"type": "frequency", "mode": 1}
  })");
  const std::string json = test::tmp_path("compare_sc_out.json");
  const auto r = run("compare " + c + " -o " + test::tmp_path("compare_sc_dir") + " --reference-hex 3000 --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = test::read_json(json);
  for (const char* k : {"uniform", "adaptive", "reference"}) {
    ASSERT_TRUE(j.contains(k)) << k;
    for (const char* key : {"hex_count", "stiffness_eigenvalues", "eigenvalues", "qoi", "min_scaled_jacobian", "base_complex_components"})
      EXPECT_TRUE(j[k].contains(key)) << k << "." << key;
    EXPECT_GT(j[k]["min_scaled_jacobian"].get<double>(), 0) << k;
    EXPECT_EQ(j[k]["eigenvalues"].size(), 4u) << k;
    EXPECT_GT(j[k]["stiffness_eigenvalues"][0].get<double>(), 0) << k;
  }
  const double nu = j["uniform"]["hex_count"].get<double>(), na = j["adaptive"]["hex_count"].get<double>();
  EXPECT_LE(std::abs(nu - na), 0.02 * na) << "same count within 2%";
  EXPECT_GT(j["reference"]["hex_count"].get<double>(), 2.5 * na);
  EXPECT_GE(j["adaptive_rois"].get<int>(), 1);
  // the frequencies of both meshes are within 10% of the reference's (a sanity bound)
  const double fr = j["reference"]["qoi"].get<double>();
  EXPECT_NEAR(j["uniform"]["qoi"].get<double>(), fr, 0.1 * fr);
  EXPECT_NEAR(j["adaptive"]["qoi"].get<double>(), fr, 0.1 * fr);
}

// The plate case's floating planes (mesh.float_planes): the first adaptive mesh, refined at the
// hole while the plate stays flat, has a clearly smaller energy error than the uniform mesh of
// about the same dofs (measured: 0.0207 at 9,510 dofs against 0.0338 at 9,144).
TEST(CliAdapt, FloatingPlanesBeatTheUniformMeshOfTheSameSize) {
  std::string plate = kPlate;
  const std::string from = R"("mesh": {"target_hex": 800, "grid_axes": "xyz"})";
  plate.replace(plate.find(from), from.size(), R"("mesh": {"target_hex": 1500, "grid_axes": "xyz", "float_planes": true})");
  plate.replace(plate.find(R"("t": 1,)"), 7, R"("t": 0.5,)");
  const std::string c = write_case("adapt_plate_float.json", plate), dir = test::tmp_path("adapt_plate_float_out");
  const auto r = run("adapt " + c + " -o " + dir + " --iterations 2 --start 1500 --growth 1.5 --max-scale 3 --uniform 2250");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = test::read_json(dir + "/convergence.json");
  const nlohmann::json *adaptive = nullptr, *uniform = nullptr;
  for (const auto& row : j["rows"]) {
    if (row["kind"] == "adaptive" && row["iteration"] == 1) adaptive = &row;
    if (row["kind"] == "uniform" && row["hex_count"].get<long long>() > 1800) uniform = &row;
  }
  ASSERT_TRUE(adaptive && uniform) << j.dump();
  EXPECT_LT((*adaptive)["dofs"].get<double>(), 1.15 * (*uniform)["dofs"].get<double>());
  EXPECT_LT((*adaptive)["relative_error"].get<double>(), 0.75 * (*uniform)["relative_error"].get<double>())
      << "adaptive " << adaptive->dump() << "\nuniform " << uniform->dump();
  EXPECT_GT((*adaptive)["min_scaled_jacobian"].get<double>(), 0.2);
}
