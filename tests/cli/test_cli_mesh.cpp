// hexmag mesh end to end on public models at a small size (checks that can fail).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "cli/cli_util.h"
#include "hexmag/io.h"
#include "hexmag/quality.h"
#include "test_util.h"

using namespace hexmag;
using test::CliRun;
using test::model;
using test::read_json;
using test::run;

namespace {

// `hexmag mesh INPUT -o <tmp>/NAME.vtu OPTIONS`, which must exit 0; its report (empty when the
// run failed).  `c`: nullptr, or the run, for its output.
nlohmann::json mesh_report(const std::string& name, const std::string& input, const std::string& options, CliRun* c = nullptr) {
  const CliRun r = run("mesh " + input + " " + options + " -o " + test::tmp_path(name + ".vtu"));
  EXPECT_EQ(r.code, 0) << r.err;
  if (c) *c = r;
  return r.code == 0 ? read_json(test::tmp_path(name + ".report.json")) : nlohmann::json::object();
}

// Issue 8's bounds on a mesh the polycube made: no hex inverted, least and average scaled
// Jacobian at least 0.2 and 0.85, fewer base-complex components than `components`.
void expect_issue8_polycube_mesh(const nlohmann::json& j, long long components) {
  ASSERT_TRUE(j.contains("quality"));
  ASSERT_EQ(j["extractor"].get<std::string>(), "polycube") << j["polycube_failure"];
  EXPECT_TRUE(j["success"].get<bool>());
  const auto& q = j["quality"];
  EXPECT_EQ(q["inverted_count"].get<long long>(), 0);
  EXPECT_GE(q["min_scaled_jacobian"].get<double>(), 0.2);
  EXPECT_GE(q["avg_scaled_jacobian"].get<double>(), 0.85);
  EXPECT_LT(q["base_complex_components"].get<long long>(), components);
}

}  // namespace

TEST(CliMesh, BearIsValidAndItsRoisHoldSmallerHexes) {
  const std::string out = test::tmp_path("bear_mesh.vtu"), rep = test::tmp_path("bear_mesh.report.json");
  const CliRun c = run("mesh " + model("bear") + " -o " + out + " --target-hex 3000");
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(rep);
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(j["quality"]["inverted_count"].get<long long>(), 0);
  EXPECT_GT(j["quality"]["min_scaled_jacobian"].get<double>(), 0.0);
  EXPECT_NEAR(j["quality"]["hex_count"].get<double>(), 3000.0, 0.05 * 3000);
  // it fills the input: no hexes over one another, little of the volume missing (0.975)
  EXPECT_GT(j["quality"]["volume_ratio"].get<double>(), 0.95);
  EXPECT_LT(j["quality"]["volume_ratio"].get<double>(), 1.005);
  // the written mesh is the reported one
  HexMesh m;
  MeshData data;
  ASSERT_TRUE(read_hex_mesh(out, m, &data).ok());
  EXPECT_EQ(m.H.rows(), j["quality"]["hex_count"].get<long long>());
  EXPECT_GT(scaled_jacobian(m).minCoeff(), 0.0);
  ASSERT_NE(data.find_cell("scaled_jacobian"), nullptr);
  ASSERT_NE(data.find_cell("roi"), nullptr);
  // where the boundary misses the surface, hex by hex: its largest is the Hausdorff distance
  const DataArray* dist = data.find_cell("surface_distance");
  ASSERT_NE(dist, nullptr);
  ASSERT_EQ(dist->values.size(), static_cast<size_t>(m.H.rows()));
  EXPECT_NEAR(*std::max_element(dist->values.begin(), dist->values.end()),
              j["quality"]["hausdorff_mesh_to_ref_permille"].get<double>(), 1e-6);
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

// --core-fill reaches the grid extractor: its stage counts the cells filled and the vertices
// pulled in, and the mesh is valid; without it the stage has no such figure.
TEST(CliMesh, CoreFillClosesTheCoresStepsOnlyWhenAsked) {
  for (const bool fill : {false, true}) {
    const nlohmann::json j = mesh_report(fill ? "bear_fill" : "bear_nofill", model("bear"),
                                         std::string("--target-hex 3000 --roi none --refine-distance 0") + (fill ? " --core-fill 0.2" : ""));
    ASSERT_TRUE(j.contains("quality"));
    EXPECT_TRUE(j["success"].get<bool>());
    EXPECT_EQ(j["quality"]["inverted_count"].get<long long>(), 0);
    const auto stage = std::find_if(j["stages"].begin(), j["stages"].end(), [](const nlohmann::json& s) { return s["name"] == "extract grid"; });
    ASSERT_NE(stage, j["stages"].end());
    const auto& sizes = (*stage)["sizes"];
    EXPECT_EQ(sizes.contains("filled_cells"), fill);
    if (fill) {
      EXPECT_GT(sizes["filled_cells"].get<double>(), 0);
      EXPECT_GT(sizes["pulled_in"].get<double>(), 0);
    }
  }
}

// --fill-below 1: every valid grid mesh is made again with the core's concave steps closed, and
// the one kept is the better (the report's core_fill names it); --fill-below 0: no second mesh.
TEST(CliMesh, TheClosedCoresMeshIsKeptOnlyWhenItIsBetter) {
  for (const char* below : {"0", "1"}) {
    SCOPED_TRACE(std::string("--fill-below ") + below);
    const nlohmann::json j = mesh_report(std::string("bear_fill_below_") + below, model("bear"),
                                         std::string("--target-hex 2000 --roi none --refine-distance 0 --fill-below ") + below);
    ASSERT_TRUE(j.contains("quality"));
    EXPECT_TRUE(j["success"].get<bool>());
    std::vector<double> mean, least;
    double filled = -1;
    for (const auto& st : j["stages"]) {
      if (st["name"] == "extract grid (closed core)") filled = st["sizes"]["filled_cells"].get<double>();
      if (st["name"] == "optimize" || st["name"] == "optimize (closed core)") {
        mean.push_back(st["sizes"]["avg_sj"].get<double>());
        least.push_back(st["sizes"]["min_sj"].get<double>());
      }
    }
    const double avg = j["quality"]["avg_scaled_jacobian"].get<double>();
    if (below[0] == '0') {
      EXPECT_EQ(filled, -1) << "a closed core made with --fill-below 0";
      ASSERT_EQ(mean.size(), 1u);
      EXPECT_EQ(j["core_fill"].get<double>(), -1);
      continue;
    }
    EXPECT_GT(filled, 0);
    ASSERT_EQ(mean.size(), 2u);
    const bool closed = j["core_fill"].get<double>() == 0.2;
    EXPECT_NEAR(avg, mean[closed ? 1 : 0], 1e-9) << "the report's core_fill names the mesh kept";
    EXPECT_GE(avg, mean[0]);
    if (closed) {
      EXPECT_GE(least[1], std::min(least[0], 0.3));
    }
    RecordProperty("first_avg_sj", std::to_string(mean[0]));
    RecordProperty("closed_avg_sj", std::to_string(mean[1]));
  }
}

// --retry-below 1: every valid mesh is followed by the shifted lattice's, and the one with the
// greater least scaled Jacobian is kept.
TEST(CliMesh, TheShiftedLatticesMeshIsKeptOnlyWhenItIsBetter) {
  const std::string out = test::tmp_path("bear_retry.vtu"), rep = test::tmp_path("bear_retry.report.json");
  const CliRun c = run("mesh " + model("bear") + " -o " + out + " --target-hex 2000 --roi none --retry-below 1 --refine-distance 0");
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(rep);
  std::vector<double> shifts, least;
  for (const auto& st : j["stages"]) {
    if (st["name"] == "extract grid") shifts.push_back(st["sizes"]["shift"].get<double>());
    if (st["name"] == "optimize") least.push_back(st["sizes"]["min_sj"].get<double>());
  }
  ASSERT_EQ(shifts.size(), 2u);
  EXPECT_EQ(shifts[0], 0.0);
  EXPECT_EQ(shifts[1], 0.5);
  ASSERT_EQ(least.size(), 2u);
  EXPECT_NEAR(j["quality"]["min_scaled_jacobian"].get<double>(), std::max(least[0], least[1]), 1e-9);
  EXPECT_EQ(j["lattice_shift"].get<double>(), least[1] > least[0] ? 0.5 : 0.0) << "the report names the lattice kept";
  EXPECT_EQ(j["hex_count_asked"].get<long long>(), 2000);
}

// The remeshing where the boundary misses the surface (adapt/distance.h): its first mesh is
// the mesh --refine-distance 0 gives, and the remeshed one is kept only when it is closer to the
// input and its scaled Jacobian stays within issue 5's bounds.  Measured on the bear at 7,000
// hexes: 18.5 per mille, then 6.5 (0.500 / 0.870).
TEST(CliMesh, TheRemeshingWhereTheBoundaryMissesTheSurfaceIsKeptOnlyWhenCloser) {
  auto mesh = [](const std::string& name, const std::string& opts) {
    const CliRun c = run("mesh " + model("bear") + " -o " + test::tmp_path(name + ".vtu") + " " + opts);
    EXPECT_EQ(c.code, 0) << c.err;
    return read_json(test::tmp_path(name + ".report.json"));
  };
  const nlohmann::json j = mesh("bear_refine", "--target-hex 7000");
  const auto& r = j["distance_refinement"];
  EXPECT_EQ(r["target_permille"].get<double>(), 3.0);
  EXPECT_EQ(r["rounds"].get<int>(), 1);
  EXPECT_EQ(r["kept"].get<int>(), 1) << "the bear's remeshing is closer";
  const double before = r["hausdorff_before"].get<double>(), after = r["hausdorff_after"].get<double>();
  EXPECT_LT(after, 0.9 * before);
  EXPECT_NEAR(j["quality"]["hausdorff_mesh_to_ref_permille"].get<double>(), after, 1e-9) << "the report's mesh is the one kept";
  EXPECT_GE(j["quality"]["min_scaled_jacobian"].get<double>(), 0.3);
  EXPECT_GE(j["quality"]["avg_scaled_jacobian"].get<double>(), 0.85);
  EXPECT_NEAR(j["quality"]["hex_count"].get<double>(), 7000.0, 0.05 * 7000);
  int remeshed = 0;
  for (const auto& st : j["stages"]) remeshed += st["name"] == "magnify by distance (refined 1)" || st["name"] == "extract grid (refined 1)";
  EXPECT_GE(remeshed, 2);
  // without the remeshing: the first mesh, and no stage of a second
  const nlohmann::json j0 = mesh("bear_refine0", "--target-hex 7000 --refine-distance 0");
  EXPECT_NEAR(j0["quality"]["hausdorff_mesh_to_ref_permille"].get<double>(), before, 1e-9);
  EXPECT_EQ(j0["distance_refinement"]["rounds"].get<int>(), 0);
  for (const auto& st : j0["stages"]) EXPECT_EQ(st["name"].get<std::string>().find("refined"), std::string::npos);
  // factors capped at 1: the volume is not magnified again, the remeshing gives the same
  // distance, which is no gain, and the first mesh stays
  const nlohmann::json j1 = mesh("bear_refine1", "--target-hex 7000 --refine-max 1");
  EXPECT_EQ(j1["distance_refinement"]["rounds"].get<int>(), 1);
  EXPECT_EQ(j1["distance_refinement"]["kept"].get<int>(), 0);
  EXPECT_NEAR(j1["quality"]["hausdorff_mesh_to_ref_permille"].get<double>(), before, 1e-9);
  // A second round magnifies the first magnified volume by the first round's factors times
  // those its mesh asks for (measured: 6.5 -> 5.9, largest factor 2.36 over --refine-max 1.8).
  const nlohmann::json j2 = mesh("bear_refine2", "--target-hex 7000 --refine-rounds 2");
  EXPECT_EQ(j2["distance_refinement"]["rounds"].get<int>(), 2);
  EXPECT_EQ(j2["distance_refinement"]["kept"].get<int>(), 2);
  EXPECT_LT(j2["distance_refinement"]["hausdorff_after"].get<double>(), after);
  EXPECT_GE(j2["quality"]["min_scaled_jacobian"].get<double>(), 0.3);
  EXPECT_GE(j2["quality"]["avg_scaled_jacobian"].get<double>(), 0.85);
  double second_max = 0;
  for (const auto& st : j2["stages"])
    if (st["name"] == "magnify by distance (refined 2)") second_max = st["sizes"]["max_scale"].get<double>();
  EXPECT_GT(second_max, 1.8) << "the rounds' factors multiply";
  EXPECT_LE(second_max, 3.0) << "--refine-total-max";
  // A failed polycube (as in AFailedPolycubeFallsBackToTheGridAndSaysWhy) leaves the grid's
  // mesh, whose remeshing is kept as above; the report still says why the polycube failed (it
  // lost that when the remeshing was kept).
  const nlohmann::json jp =
      mesh("bear_refine_pc", "--target-hex 7000 --extractor polycube --polycube-compactness 0 --polycube-fallback-split 1");
  EXPECT_EQ(jp["extractor"].get<std::string>(), "grid");
  EXPECT_EQ(jp["distance_refinement"]["kept"].get<int>(), 1);
  EXPECT_NEAR(jp["quality"]["hausdorff_mesh_to_ref_permille"].get<double>(), after, 1e-9) << "the grid's mesh";
  EXPECT_NE(jp["polycube_failure"].get<std::string>().find("polycube deformation"), std::string::npos)
      << jp["polycube_failure"].get<std::string>();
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
  EXPECT_EQ(run("mesh " + model("bear") + " --extractor polycube --polycube-compactness -1").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --polycube-align 8").code, 2) << "--polycube-align needs --extractor polycube";
  EXPECT_EQ(run("mesh " + model("bear") + " --extractor polycube --polycube-align -1").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --polycube-retry-align 6").code, 2) << "needs --extractor polycube";
  EXPECT_EQ(run("mesh " + model("bear") + " --polycube-retry-below 0.3").code, 2) << "needs --extractor polycube";
  EXPECT_EQ(run("mesh " + model("bear") + " --extractor polycube --polycube-retry-below 2").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --min-bulge 2").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --target-hex 5").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --lattice-shift 0.7").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --retry-below nan").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --merge-after -2").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --merge-after 1.5").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " -o x.stl").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --refine-distance -1").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --refine-max 0.5").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --refine-rounds -1").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --core-fill 2").code, 2);
  EXPECT_EQ(run("mesh " + model("bear") + " --core-fill nan").code, 2);
  const CliRun c = run("mesh " + test::tmp_path("missing.off"));
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find("missing.off"), std::string::npos);
}

TEST(CliMesh, OutputsThatCannotBeWrittenAreRefusedBeforeAnyWork) {
  // Before, `-o nodir/bear.vtu` ran the whole pipeline (10 s on the bear) and then failed to
  // write.  Now each command checks its outputs first: no "segmenting" progress line is printed.
  const std::string nodir = test::tmp_path("no_such_dir") + "/bear.vtu", dir = test::tmp_path("a_dir.vtu");
  std::filesystem::create_directories(dir);
  for (const std::string& opts : {"-o " + nodir, "--report " + test::tmp_path("no_such_dir") + "/r.json", "-o " + dir}) {
    const CliRun c = run("mesh " + model("bear") + " " + opts);
    EXPECT_EQ(c.code, 2) << opts;
    EXPECT_EQ(c.err.find("segmenting"), std::string::npos) << opts << ": " << c.err;
    EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
  }
  EXPECT_NE(run("mesh " + model("bear") + " -o " + nodir).err.find("no_such_dir"), std::string::npos);
  EXPECT_NE(run("mesh " + model("bear") + " -o " + dir).err.find("is a directory"), std::string::npos);
  EXPECT_EQ(run("segment " + model("bear") + " --json " + test::tmp_path("no_such_dir") + "/s.json").code, 2);
  EXPECT_EQ(run("magnify " + model("bear") + " --surface " + test::tmp_path("no_such_dir") + "/s.ply").code, 2);
}

TEST(CliMesh, PolycubeMeshOfTheSphereWithCylinderIsSimpleAndFitsTheSurface) {
  // The polycube's lattice follows the surface instead of cutting it into a staircase: at about
  // 3,000 hexes 43 base-complex components against the grid's 3,292, Hausdorff 2.6 per mille
  // against 15.7 (measured).  The cap is not padded (its rim is a crease), and the guarded sliding
  // rounds spread the polycube's corners on the sphere: min scaled Jacobian 0.293 (0.069 with
  // every chart padded and the boundary held); the worst hexes are the padding's at the concave
  // corners around the cylinder's foot.
  const std::string off = test::tmp_path("swc_pc.off");
  ASSERT_EQ(run("shape sphere_with_cylinder -o " + off).code, 0);
  nlohmann::json j[2];
  std::string printed[2];
  const char* ex[2] = {"polycube", "grid"};
  for (int k = 0; k < 2; ++k) {
    const std::string out = test::tmp_path(std::string("swc_") + ex[k] + ".vtu");
    const CliRun c = run("mesh " + off + " --roi none --target-hex 3000 --extractor " + ex[k] + " -o " + out);
    ASSERT_EQ(c.code, 0) << c.err;
    printed[k] = c.out;
    j[k] = read_json(test::tmp_path(std::string("swc_") + ex[k] + ".report.json"));
    EXPECT_EQ(j[k]["extractor"].get<std::string>(), ex[k]);
    EXPECT_TRUE(j[k]["success"].get<bool>());
  }
  const auto& q = j[0]["quality"];
  EXPECT_EQ(q["inverted_count"].get<long long>(), 0);
  EXPECT_GT(q["min_scaled_jacobian"].get<double>(), 0.2);  // issue 8's bound
  EXPECT_GT(q["avg_scaled_jacobian"].get<double>(), 0.85);
  EXPECT_NEAR(q["hex_count"].get<double>(), 3000.0, 0.25 * 3000);
  EXPECT_LT(5 * q["base_complex_components"].get<long long>(), j[1]["quality"]["base_complex_components"].get<long long>());
  EXPECT_LT(q["hausdorff_mesh_to_ref_permille"].get<double>(), 3.0);
  EXPECT_LT(2 * q["hausdorff_mesh_to_ref_permille"].get<double>(), j[1]["quality"]["hausdorff_mesh_to_ref_permille"].get<double>());
  // The stage table prints the polycube's stage, whose figures run over 500 characters, on a
  // line of its own, with every figure (a fixed buffer once cut it and ran the next stage on).
  const std::string& table = printed[0];
  const size_t line = table.find("\n  extract polycube ");
  ASSERT_NE(line, std::string::npos) << table;
  const std::string pc_line = table.substr(line + 1, table.find('\n', line + 1) - line - 1);
  EXPECT_GT(pc_line.size(), 500u) << pc_line;
  EXPECT_EQ(pc_line.find("optimize"), std::string::npos) << pc_line;
  EXPECT_NE(pc_line.find("padding_hexes "), std::string::npos) << pc_line;
  // deterministic: the same input and options give the same mesh, byte for byte
  const std::string again = test::tmp_path("swc_polycube_again.vtu");
  ASSERT_EQ(run("mesh " + off + " --roi none --target-hex 3000 --extractor polycube -o " + again).code, 0);
  EXPECT_EQ(test::read_file(again), test::read_file(test::tmp_path("swc_polycube.vtu")));
}

TEST(CliMesh, TheMagnifiedBearsPolycubeMeshMeetsIssue8) {
  // bench/table1's bear_auto row at its 10,000 hexes (36 s there): 0.333 / 0.902 with 147
  // base-complex components.  Sliding on the fitting surface it fell to 0.145 unnoticed for a
  // session (bench/README.md, session 27); at 5,000 hexes its polycube fails, so this runs at
  // the table's size.
  const nlohmann::json j = mesh_report("bear_pc_auto", model("bear"), "--extractor polycube");
  expect_issue8_polycube_mesh(j, 500);
  EXPECT_FALSE(j["rois"].empty()) << "magnified";
}

TEST(CliMesh, TheMagnifiedBunny00sPolycubeKeepsAFewFoldsAndMeetsIssue8) {
  // bench/table1's bunny00_auto row (about 70 s).  The deformation leaves 10 of the 24,722 tets
  // inverted, the quantization 17 (the four other spacings no fewer); within
  // --polycube-max-inverted (0.001 of the tets) they are kept as folds.  The hexes through them
  // come out folded in the magnified space and are untangled there: 10,802 hexes, 0.306 /
  // 0.888, 60 base-complex components (the grid's mesh: 10,057).  Before, the polycube failed
  // and the grid ran instead.
  CliRun c{};
  const nlohmann::json j = mesh_report("bunny_pc_auto", model("bunny00"), "--extractor polycube", &c);
  expect_issue8_polycube_mesh(j, 2 * 77);  // within 2x of the paper's bunny
  EXPECT_FALSE(j["rois"].empty()) << "magnified";
  double folds = -1, tets = 0;
  for (const auto& st : j["stages"])
    if (st["name"] == "extract polycube") {
      folds = st["sizes"]["quantized_inverted_tets"].get<double>();
      tets = st["sizes"]["tets"].get<double>();
    }
  EXPECT_GT(folds, 0) << "the case this test is for: a polycube with a few inverted tets";
  EXPECT_LE(folds, 0.001 * tets) << "within the fraction";
  EXPECT_NE(c.out.find("tets stay inverted in the polycube"), std::string::npos) << c.out;
}

TEST(CliMesh, WithNoFoldAllowedTheMagnifiedBunny00sPolycubeFails) {
  // The same run with --polycube-max-inverted 0: the deformation's 10 inverted tets are an
  // error again, and the grid makes the mesh (about 70 s).
  CliRun c{};
  const nlohmann::json j = mesh_report("bunny_pc_strict", model("bunny00"), "--extractor polycube --polycube-max-inverted 0", &c);
  ASSERT_TRUE(j.contains("extractor"));
  EXPECT_EQ(j["extractor"].get<std::string>(), "grid");
  EXPECT_NE(j["polycube_failure"].get<std::string>().find("tets stay inverted in the polycube"), std::string::npos)
      << j["polycube_failure"].get<std::string>();
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_EQ(c.out.find("within the fraction tolerated"), std::string::npos) << c.out;
}

TEST(CliMesh, TheSecondPolycubeIsKeptOnlyWhenItsMeshIsBetter) {
  // Asked to retry under 0.99, the pipeline makes the sphere with cylinder's polycube twice,
  // the second after alignment rounds, and keeps the mesh of the greater least scaled Jacobian.
  const std::string off = test::tmp_path("swc_retry.off"), out = test::tmp_path("swc_retry.vtu");
  ASSERT_EQ(run("shape sphere_with_cylinder -o " + off).code, 0);
  const CliRun c = run("mesh " + off + " --roi none --target-hex 1000 --faces 3000 --extractor polycube --polycube-retry-below 0.99 -o " + out);
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(test::tmp_path("swc_retry.report.json"));
  ASSERT_EQ(j["extractor"].get<std::string>(), "polycube") << j["polycube_failure"];
  // the two polycubes' stages, each followed by its optimizers'
  std::vector<double> rounds, least;
  for (const auto& st : j["stages"]) {
    if (st["name"] == "extract polycube") rounds.push_back(st["sizes"]["align_rounds"].get<double>());
    if (st["name"] == "optimize") least.push_back(st["sizes"]["min_sj"].get<double>());
  }
  ASSERT_EQ(rounds, (std::vector<double>{0, 6})) << c.out;
  ASSERT_EQ(least.size(), 2u) << c.out;
  const size_t kept = least[1] > least[0] ? 1 : 0;
  EXPECT_EQ(j["polycube_align_rounds"].get<int>(), static_cast<int>(rounds[kept]));
  EXPECT_NEAR(j["quality"]["min_scaled_jacobian"].get<double>(), least[kept], 1e-9);
  EXPECT_NE(c.out.find(kept ? "the aligned polycube's mesh is kept" : "the first polycube's mesh is kept"), std::string::npos) << c.out;
  EXPECT_TRUE(j["success"].get<bool>());
}

TEST(CliMesh, ThePolycubeMagnifiesWithItsOwnBand) {
  // The grid's magnification frees a band of 1.0 round each ROI, the polycube's 0.5
  // (PipelineParams::polycube_band): its free vertices are those of the grid at --band 0.5.
  const std::string off = test::tmp_path("swc_band.off");
  ASSERT_EQ(run("shape sphere_with_cylinder -o " + off).code, 0);
  auto free_vertices = [&](const std::string& options, const std::string& name) {
    const CliRun c = run("mesh " + off + " --target-hex 1000 --faces 3000 " + options + " -o " + test::tmp_path(name + ".vtu"));
    EXPECT_EQ(c.code, 0) << c.err;
    const nlohmann::json j = read_json(test::tmp_path(name + ".report.json"));
    for (const auto& st : j["stages"])
      if (st["name"] == "magnify surface") return st["sizes"]["free_vertices"].get<double>();
    ADD_FAILURE() << "no magnify surface stage: " << c.out;
    return -1.0;
  };
  const double grid = free_vertices("", "swc_band_grid"), narrow = free_vertices("--band 0.5", "swc_band_narrow"),
               polycube = free_vertices("--extractor polycube", "swc_band_pc");
  EXPECT_GT(grid, narrow);
  EXPECT_GT(narrow, 0);
  EXPECT_EQ(polycube, narrow);
}

// Unmagnified, the knot deforms into its polycube with no tet inverted, but the polycube's
// rings pass through one another: the paper's overlap (section 3.4; its Figure 8 is a knot).
// A lattice cell there is in the polycube twice, once in each part, and each part's hexes have
// their own vertices, sent to the volume through that part's tets.  Measured (session 29):
// 9,424 hexes, 0.387 / 0.906, 160 base-complex components against the grid's 9,742, 560 cells
// in two parts.
TEST(CliMesh, TheKnotsPolycubeOverlapsItselfAndIsMeshedPartByPart) {
  const CliRun c = run("mesh " + model("knot") + " --extractor polycube --roi none -o " + test::tmp_path("knot_pc.vtu"));
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(test::tmp_path("knot_pc.report.json"));
  EXPECT_EQ(j["extractor"].get<std::string>(), "polycube") << j["polycube_failure"];
  const auto& q = j["quality"];
  EXPECT_EQ(q["inverted_count"].get<long long>(), 0);
  EXPECT_GE(q["min_scaled_jacobian"].get<double>(), 0.2);  // issue 8's bounds
  EXPECT_GE(q["avg_scaled_jacobian"].get<double>(), 0.85);
  EXPECT_LE(q["base_complex_components"].get<long long>(), 400);
  EXPECT_NEAR(q["hex_count"].get<double>(), 10000, 1000);
  EXPECT_EQ(q["boundary_genus"].get<long long>(), 1) << "the knot's tube stays a tube";
  EXPECT_GT(q["volume_ratio"].get<double>(), 0.95);
  double overlap = -1;
  for (const auto& st : j["stages"])
    if (st["name"] == "extract polycube") overlap = st["sizes"]["overlap_cells"].get<double>();
  EXPECT_GT(overlap, 100) << "the polycube's parts overlap";
}

// With 3,000 faces the knot's polycube keeps tets inverted, and at 3,000 hexes its grid core
// falls apart: the one-line error names both failures (the stage table with the polycube's
// warning is not printed when the pipeline stops).
TEST(CliMesh, WhenTheGridFailsAfterThePolycubeTheErrorNamesBoth) {
  const CliRun c =
      run("mesh " + model("knot") + " --extractor polycube --roi none --faces 3000 --target-hex 3000 -o " + test::tmp_path("knot_pc2.vtu"));
  EXPECT_EQ(c.code, 1);
  std::string line = c.err.substr(0, c.err.find_last_not_of('\n') + 1);  // the error, after the progress lines
  line = line.substr(line.rfind('\n') + 1);
  EXPECT_NE(line.find("knot.off: the polycube extractor failed (polycube extractor: polycube deformation: "), std::string::npos)
      << c.err;
  EXPECT_NE(line.find("), then the grid extractor: grid extraction: at h = "), std::string::npos) << c.err;
  EXPECT_NE(line.find("the core falls into"), std::string::npos) << c.err;
}

TEST(CliMesh, AFailedPolycubeFallsBackToTheGridAndSaysWhy) {
  // Without the graph cut's compactness the magnified bear's labelling keeps charts of
  // opposite labels side by side through its greedy repairs. The search then makes it valid
  // (session 16), but its 40 charts do not deform: 32 tets stay inverted. (With the default
  // compactness the polycube succeeds on the bear.) The grid makes the mesh, and the report
  // names the polycube's failure.
  const std::string out = test::tmp_path("bear_pc.vtu");
  const CliRun c = run("mesh " + model("bear") + " --extractor polycube --polycube-compactness 0 --target-hex 3000 -o " + out);
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(test::tmp_path("bear_pc.report.json"));
  EXPECT_EQ(j["extractor_asked"].get<std::string>(), "polycube");
  EXPECT_EQ(j["extractor"].get<std::string>(), "grid");
  EXPECT_NE(j["polycube_failure"].get<std::string>().find("polycube deformation"), std::string::npos)
      << j["polycube_failure"].get<std::string>();
  EXPECT_TRUE(j["success"].get<bool>());
  EXPECT_NE(c.out.find("the grid extractor runs instead, its hexes split by 2"), std::string::npos) << c.out;
  // At 3,000 hexes the split grid's lattice (375 cells asked) is too coarse for the bear: its
  // core falls apart, and the grid runs again unsplit.
  EXPECT_NE(c.out.find("the grid with its hexes split by 2 failed (grid extraction: at h = "), std::string::npos) << c.out;
  EXPECT_NE(c.out.find("the grid runs again unsplit"), std::string::npos) << c.out;
  EXPECT_EQ(j["grid_split"].get<int>(), 1);
  // The grid runs on its own magnification (band 1, not the polycube's 0.5), so the mesh is the
  // one `--extractor grid` gives.
  const std::string grid = test::tmp_path("bear_pc_grid.vtu");
  ASSERT_EQ(run("mesh " + model("bear") + " --target-hex 3000 -o " + grid).code, 0);
  const nlohmann::json g = read_json(test::tmp_path("bear_pc_grid.report.json"));
  for (const char* k : {"hex_count", "min_scaled_jacobian", "avg_scaled_jacobian"})
    EXPECT_EQ(j["quality"][k], g["quality"][k]) << k;
  EXPECT_EQ(test::read_file(out), test::read_file(grid));
  // Both magnifications are in the stage table, the grid's named by its band.
  std::vector<std::string> names;
  for (const auto& st : j["stages"]) names.push_back(st["name"].get<std::string>());
  for (const char* n : {"tetrahedralize", "interior", "tetrahedralize (band 1)", "interior (band 1)"})
    EXPECT_EQ(std::count(names.begin(), names.end(), n), 1) << n;
}

TEST(CliMeshSlow, Bunny00ThroughThePolycubeWithoutMagnification) {
  // Issue 8's bunny00 --roi none at the default 10,000 hexes (about 3.5 minutes).  The first
  // polycube's mesh is valid but under issue 8's 0.2 (10,084 hexes, 0.166 / 0.873, 54
  // base-complex components), so a second polycube is made after 6 alignment rounds, and its
  // mesh is kept: 10,336 hexes, 0.232 / 0.879, 62 components (the grid's: 11,358).  The
  // Hausdorff distance is about 73 per mille, since the unmagnified ears are thinner than the
  // elements and the polycube squeezes them.
  const nlohmann::json j = mesh_report("bunny_pc", model("bunny00"), "--extractor polycube --roi none");
  expect_issue8_polycube_mesh(j, 100);
  EXPECT_EQ(j["polycube_align_rounds"].get<int>(), 6);
}

// Issue 8's elephant without magnification: its polycube keeps 262 tets inverted, and the grid
// that runs instead splits its hexes by 2 (--polycube-fallback-split), so the mesh keeps a base
// complex about 8 times simpler than the plain grid's (measured: 10,384 hexes, 0.445 / 0.902,
// 1,260 components against the plain grid's 9,674; about 2 minutes).  The thin parts the
// coarse lattice cannot hold are missing (the genus 0 against the input's 3).
TEST(CliMeshSlow, TheElephantsFailedPolycubeGivesWayToASplitGridOfSimpleStructure) {
  const nlohmann::json j = mesh_report("elephant_pc", model("elephant"), "--extractor polycube --roi none");
  ASSERT_TRUE(j.contains("quality"));
  EXPECT_EQ(j["extractor"].get<std::string>(), "grid");
  EXPECT_NE(j["polycube_failure"].get<std::string>().find("polycube deformation"), std::string::npos);
  EXPECT_EQ(j["grid_split"].get<int>(), 2);
  EXPECT_TRUE(j["success"].get<bool>());
  const auto& q = j["quality"];
  EXPECT_EQ(q["inverted_count"].get<long long>(), 0);
  EXPECT_GE(q["min_scaled_jacobian"].get<double>(), 0.2);
  EXPECT_GE(q["avg_scaled_jacobian"].get<double>(), 0.85);
  EXPECT_NEAR(q["hex_count"].get<double>(), 10000, 500);
  EXPECT_LT(q["base_complex_components"].get<long long>(), 9674 / 5) << "issue 8: 5 times fewer than the grid's";
}
