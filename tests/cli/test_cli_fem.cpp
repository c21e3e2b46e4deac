// hexmag modal and hexmag solve end to end, on the reference meshes of fem_reference.md.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

#include "hexmag/io.h"
#include "cli/cli_util.h"
#include "test_util.h"

using namespace hexmag;

namespace {

using test::CliRun;
using test::read_json;
using test::run;

std::string box_vtk() { return test::shared_dir() + "/reference/perturbed_box_6x4x3.vtk"; }

}  // namespace

TEST(CliModal, PerturbedBoxMatchesReference) {
  const std::string json = test::tmp_path("modal.json"), vtu = test::tmp_path("modes.vtu");
  const CliRun r = run("modal " + box_vtk() + " --E 1000 --nu 0.3 --rho 1 --json " + json + " -o " + vtu);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  const double k[] = {11.64492333724, 18.99489864477, 23.53489828939, 34.06695718734, 37.14286633666, 40.22646863009};
  const double g[] = {353.7615006856, 528.4018276903, 649.8030481758, 1060.286805954, 1125.521157740, 1377.284762995};
  ASSERT_EQ(j["stiffness_eigenvalues"].size(), 6u);
  ASSERT_EQ(j["eigenvalues"].size(), 6u);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(j["stiffness_eigenvalues"][i].get<double>(), k[i], 1e-8 * k[i]);
    EXPECT_NEAR(j["eigenvalues"][i].get<double>(), g[i], 1e-8 * g[i]);
    EXPECT_NEAR(j["frequencies_hz"][i].get<double>(), std::sqrt(g[i]) / (2 * std::acos(-1.0)), 1e-8);
  }
  HexMesh m;
  MeshData d;
  ASSERT_TRUE(read_hex_mesh(vtu, m, &d).ok());
  ASSERT_NE(d.find_point("mode_1"), nullptr);
  EXPECT_EQ(d.find_point("mode_6")->components, 3);
}

TEST(CliModal, ClampedHasNoRigidModes) {
  const std::string json = test::tmp_path("modal_fixed.json");
  const CliRun r = run("modal " + box_vtk() + " --E 1000 --fix x=0 --modes 3 --quad 4 --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  EXPECT_FALSE(j["free_body"].get<bool>());
  ASSERT_EQ(j["eigenvalues"].size(), 3u);
  // A clamped body is stiffer than nothing and softer than the free body's higher modes.
  EXPECT_GT(j["eigenvalues"][0].get<double>(), 1.0);
  EXPECT_LT(j["eigenvalues"][0].get<double>(), 353.0);
}

TEST(CliSolve, PerturbedBoxStaticCase) {
  const std::string c = test::tmp_path("case.json"), json = test::tmp_path("solve.json"), vtu = test::tmp_path("solve.vtu");
  std::ofstream(c) << R"({"material": {"E": 1000, "nu": 0.3, "rho": 1},
    "supports": [{"plane": {"axis": "x", "value": 0}}],
    "loads": [{"type": "traction", "plane": {"axis": "x", "value": 3}, "total_force": [0, 0, -1]}]})";
  const CliRun r = run("solve " + box_vtk() + " --case " + c + " --json " + json + " -o " + vtu);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  EXPECT_NEAR(j["max_abs_displacement"][2].get<double>(), 0.01686418781744, 1e-8 * 0.0169);
  EXPECT_NEAR(j["strain_energy"].get<double>(), 0.008393078145537, 1e-8 * 0.0084);
  HexMesh m;
  MeshData d;
  ASSERT_TRUE(read_hex_mesh(vtu, m, &d).ok());
  ASSERT_NE(d.find_point("displacement"), nullptr);
  ASSERT_NE(d.find_point("von_mises"), nullptr);
}

TEST(CliSolve, FacingGroupEqualsPlane) {
  // On the box, the faces facing -x are the faces on x = 0, and those facing +x are on x = 3.
  const std::string c = test::tmp_path("case_facing.json"), json = test::tmp_path("solve_facing.json");
  std::ofstream(c) << R"({"material": {"E": 1000, "nu": 0.3},
    "supports": [{"facing": {"normal": [-1, 0, 0]}}],
    "loads": [{"type": "traction", "facing": {"normal": [1, 0, 0], "max_angle_deg": 5}, "total_force": [0, 0, -1]}]})";
  const CliRun r = run("solve " + box_vtk() + " --case " + c + " --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(read_json(json)["max_abs_displacement"][2].get<double>(), 0.01686418781744, 1e-8 * 0.0169);
}

TEST(CliSolve, BadCasesAndOptions) {
  const std::string c = test::tmp_path("bad_case.json");
  auto solve_with = [&](const std::string& text) {
    std::ofstream(c) << text;
    return run("solve " + box_vtk() + " --case " + c);
  };
  CliRun r = solve_with("{ not json");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("not valid JSON"), std::string::npos) << r.err;
  r = solve_with(R"({"supports": [], "loads": []})");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("supports"), std::string::npos) << r.err;
  r = solve_with(R"({"supports": [{"plane": {"axis": "x", "value": 99}}], "loads": []})");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("support 1 selects no nodes"), std::string::npos) << r.err;
  r = solve_with(R"({"material": {"nu": 0.7}, "supports": [{"plane": {"axis": "x", "value": 0}}], "loads": []})");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nu"), std::string::npos) << r.err;
  r = solve_with(R"({"supports": [{"box": {"min": [0,0,0], "max": [0,0,0]}, "components": "z"}],
                    "loads": [{"type": "body", "force": [0, 0, -1]}]})");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("singular"), std::string::npos) << r.err;
  EXPECT_EQ(run("solve " + box_vtk()).code, 2);  // no --case
  EXPECT_EQ(run("modal " + box_vtk() + " --nu 0.5").code, 2);
  EXPECT_EQ(run("modal " + box_vtk() + " --modes 0").code, 2);
  EXPECT_EQ(run("modal " + box_vtk() + " --fix w=0").code, 2);
  r = run("modal " + box_vtk() + " --fix x=77");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("selects no nodes"), std::string::npos) << r.err;
}

TEST(CliModal, TangledMeshIsAnError) {
  HexMesh m = test::grid(2, 1, 1);
  m.V.row(m.H(0, 6)) << -0.5, -0.5, -0.5;
  const std::string path = test::tmp_path("tangled.vtk");
  ASSERT_TRUE(write_hex_mesh(path, m).ok());
  const CliRun r = run("modal " + path);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("tangled"), std::string::npos) << r.err;
}
