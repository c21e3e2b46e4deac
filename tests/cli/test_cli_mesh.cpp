// hexmag mesh end to end on public models at a small size (checks that can fail).
#include <gtest/gtest.h>

#include <cmath>

#include "cli/cli_util.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "test_util.h"

using namespace hexmag;
using test::CliRun;
using test::model;
using test::read_json;
using test::run;

TEST(CliMesh, BearIsValidAndItsRoisHoldSmallerHexes) {
  const std::string out = test::tmp_path("bear_mesh.vtu"), rep = test::tmp_path("bear_mesh.report.json");
  const CliRun c = run("mesh " + model("bear") + " -o " + out + " --target-hex 3000");
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(rep);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["quality"]["inverted_count"].get<long long>(), 0);
  EXPECT_GT(j["quality"]["min_scaled_jacobian"].get<double>(), 0.0);
  EXPECT_NEAR(j["quality"]["hex_count"].get<double>(), 3000.0, 0.3 * 3000);
  // the written mesh is the reported one
  HexMesh m;
  MeshData data;
  ASSERT_TRUE(read_hex_mesh(out, m, &data).ok());
  EXPECT_EQ(m.H.rows(), j["quality"]["hex_count"].get<long long>());
  EXPECT_GT(scaled_jacobian(m).minCoeff(), 0.0);
  ASSERT_NE(data.find_cell("scaled_jacobian"), nullptr);
  ASSERT_NE(data.find_cell("roi"), nullptr);
  // adaptivity: hexes per unit volume in each ROI box over those far from every box is at least
  // half the factor cubed
  ASSERT_EQ(j["adaptivity"]["boxes"].size(), j["rois"].size());
  for (size_t k = 0; k < j["rois"].size(); ++k) {
    const auto& s = j["rois"][k]["scale_used"];
    const double cube = s[0].get<double>() * s[1].get<double>() * s[2].get<double>();
    EXPECT_GE(j["adaptivity"]["boxes"][k]["ratio_to_far"].get<double>(), 0.5 * cube) << "ROI " << j["rois"][k]["id"];
  }
  for (const auto& st : {"segment", "tetrahedralize", "extract grid", "map back", "optimize", "quality"}) {
    bool found = false;
    for (const auto& s : j["stages"]) found = found || s["name"] == st;
    EXPECT_TRUE(found) << st;
  }
}

TEST(CliMesh, NoRoiGivesAUniformMesh) {
  const std::string out = test::tmp_path("bunny_uniform.vtu"), rep = test::tmp_path("bunny_uniform.report.json");
  const CliRun c = run("mesh " + model("bunny00") + " -o " + out + " --target-hex 3000 --roi none");
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(rep);
  EXPECT_EQ(j["rois"].size(), 0u);
  ASSERT_GE(j["adaptivity"]["boxes"].size(), 1u);  // measured in the boxes automatic ROIs would have
  for (const auto& b : j["adaptivity"]["boxes"]) {
    EXPECT_GT(b["ratio_to_far"].get<double>(), 1 / 1.5);
    EXPECT_LT(b["ratio_to_far"].get<double>(), 1.5);
  }
}

// --pillow (experimental): the plate's hole crease circle, oblique to the grid over most of
// its length, runs along boundary edges once the padding is pillowed by surface patch; the
// plain padding cuts it (measured: 1.38 against 9.56 per mille at 4,500 hexes asked).
TEST(CliMesh, PillowingKeepsAnObliqueCrease) {
  const std::string off = test::tmp_path("pillow_plate.off");
  ASSERT_EQ(run("shape plate_with_hole -o " + off + " --set t=0.5").code, 0);
  auto hausdorff = [&](int hexes, const std::string& extra, const std::string& name) {
    const std::string out = test::tmp_path(name + ".vtu");
    const CliRun c = run("mesh " + off + " -o " + out + " --roi none --target-hex " + std::to_string(hexes) +
                         " --grid-axes xyz " + extra);
    EXPECT_EQ(c.code, 0) << c.err;
    const nlohmann::json j = read_json(test::tmp_path(name + ".report.json"));
    EXPECT_EQ(j["quality"]["inverted_count"].get<long long>(), 0);
    EXPECT_GT(j["quality"]["min_scaled_jacobian"].get<double>(), 0.3);
    EXPECT_NEAR(j["quality"]["hex_count"].get<double>(), hexes, 0.15 * hexes) << name;
    return j["quality"]["hausdorff_permille"].get<double>();
  };
  // at 2,250 hexes the plate is under three elements thick and the hole's crease crosses the
  // grid at every angle: the sheets must be built on the moved crease vertices to stay valid
  for (const int n : {4500, 2250}) {
    const std::string tag = "plate_" + std::to_string(n);
    const double plain = hausdorff(n, "", tag + "_plain"), pillowed = hausdorff(n, "--pillow", tag + "_pillowed");
    EXPECT_LT(pillowed, 3.0) << n;
    EXPECT_GT(plain, 2 * pillowed) << n << ": the plain padding cuts the crease";
  }
}

TEST(CliMesh, BadOptionsAreUsageErrors) {
  EXPECT_EQ(run("mesh " + model("bear") + " --extractor octree").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --polycube cube.ply").code, 2) << "--polycube needs --extractor polycube";
  EXPECT_EQ(run("mesh " + model("bear") + " --extractor polycube --polycube-padding 0.6").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --target-hex 5").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " -o x.stl").code, 2);
  const CliRun c = run("mesh " + test::tmp_path("missing.off"));
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("missing.off"), std::string::npos);
}
