// hexmag magnify on public models: the tet map is valid, the report says what was done, runs
// repeat exactly, bad input and bad options fail cleanly.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <vector>

#include <fstream>
#include <sstream>

#include "cli/cli_util.h"
#include "test_util.h"

using namespace hexmag;
using test::CliRun;
using test::model;
using test::read_json;
using test::run;


TEST(CliMagnify, PublicModelsGiveAValidMapAndReportTheFactors) {
  for (const char* name : {"bear", "bunny00", "knot"}) {
    const std::string vtk = test::tmp_path(std::string(name) + "_mag.vtk"), json = test::tmp_path(std::string(name) + "_mag.json");
    const CliRun c = run("magnify " + model(name) + " -o " + vtk + " --json " + json);
    ASSERT_EQ(c.code, 0) << name << ": " << c.err;
    const nlohmann::json j = read_json(json);
    EXPECT_EQ(j["inverted_tets"].get<long long>(), 0) << name;
    EXPECT_EQ(j["self_intersections"].get<long long>(), 0) << name;
    EXPECT_GT(j["tets"].get<long long>(), 10000) << name;
    ASSERT_GE(j["rois"].size(), 1u) << name;
    for (const auto& r : j["rois"]) {
      for (int a = 0; a < 3; ++a) {
        const double asked = r["scale_asked"][a].get<double>(), used = r["scale_used"][a].get<double>();
        EXPECT_GE(used, 1.0) << name;
        EXPECT_LE(used, asked + 1e-12) << name;
      }
      // a magnified ROI's volume grows, and never by more than its factors allow (plus slack for
      // the tets of the band that the box also holds)
      const double s = r["scale_used"][0].get<double>() * r["scale_used"][1].get<double>() * r["scale_used"][2].get<double>();
      const double before = r["volume_before"].get<double>(), after = r["volume_after"].get<double>();
      if (before > 0 && s > 1.2) {
        EXPECT_GT(after / before, 1.0) << name << " ROI " << r["id"];
        EXPECT_LT(after / before, 1.2 * s) << name << " ROI " << r["id"];
      }
    }
    // both meshes written, same connectivity (the cell block is identical text)
    const std::string d = test::read_file(vtk), o = test::read_file(test::tmp_path(std::string(name) + "_mag.original.vtk"));
    ASSERT_FALSE(d.empty());
    ASSERT_FALSE(o.empty());
    auto cells = [](const std::string& t) { return t.substr(t.find("CELLS"), t.find("CELL_DATA") - t.find("CELLS")); };
    EXPECT_EQ(cells(d), cells(o)) << name;
    EXPECT_NE(d.substr(0, d.find("CELLS")), o.substr(0, o.find("CELLS"))) << name << ": the points moved";
  }
}

// The elephant's tusk (segment 10) lies against its trunk (segment 1): magnified apart, they
// grow into each other and both are cut to about 1.15; after three reductions they are merged,
// one similarity for both at 1 + 0.75^3, and the report names the partner of each.
TEST(CliMagnify, TheElephantsTuskAndTrunkAreMagnifiedTogether) {
  auto factors = [](const std::string& extra, const std::string& tag) {
    const std::string json = test::tmp_path("elephant_" + tag + ".json");
    const CliRun c = run("magnify " + model("elephant") + " -o " + test::tmp_path("elephant_" + tag + ".vtk") + " --json " + json + extra);
    EXPECT_EQ(c.code, 0) << c.err;
    std::map<int, std::pair<double, std::vector<int>>> out;
    const nlohmann::json j = read_json(json);
    for (const auto& r : j["rois"])
      out[r["id"].get<int>()] = {r["scale_used"][0].get<double>(), r["together"].get<std::vector<int>>()};
    return out;
  };
  auto merged = factors("", "merged");
  ASSERT_TRUE(merged.count(1) && merged.count(10));
  EXPECT_EQ(merged[1].second, std::vector<int>{10});
  EXPECT_EQ(merged[10].second, std::vector<int>{1});
  EXPECT_NEAR(merged[1].first, 1 + std::pow(0.75, 3), 1e-12);
  EXPECT_EQ(merged[10].first, merged[1].first);
  auto apart = factors(" --merge-after -1", "apart");
  ASSERT_TRUE(apart.count(1) && apart.count(10));
  EXPECT_TRUE(apart[1].second.empty() && apart[10].second.empty());
  EXPECT_LT(apart[1].first, 1.2);
  EXPECT_LT(apart[10].first, 1.2);
}

TEST(CliMagnify, SameInputSameMeshWhateverTheOtherOptions) {
  // --json and --surface only add outputs: the deformed mesh must not change (it did, before the
  // skeleton ran in a deterministic arena).
  const std::string a = test::tmp_path("bunny_a.vtk"), b = test::tmp_path("bunny_b.vtk");
  ASSERT_EQ(run("magnify " + model("bunny00") + " -o " + a).code, 0);
  ASSERT_EQ(run("magnify " + model("bunny00") + " -o " + b + " --json " + test::tmp_path("b.json") +
                " --surface " + test::tmp_path("b.ply")).code, 0);
  EXPECT_EQ(test::read_file(a), test::read_file(b));
}

TEST(CliMagnify, ExplicitScaleIsUsedOrReducedAndSaidSo) {
  const std::string json = test::tmp_path("bunny_scale.json");
  const CliRun c = run("magnify " + model("bunny00") + " --roi none --scale 1=2.5 -o " + test::tmp_path("bs.vtk") + " --json " + json);
  ASSERT_EQ(c.code, 0) << c.err;
  const nlohmann::json j = read_json(json);
  ASSERT_EQ(j["rois"].size(), 1u);
  EXPECT_EQ(j["rois"][0]["id"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(j["rois"][0]["scale_asked"][0].get<double>(), 2.5);
  if (j["reductions"].get<int>() == 0) {
    EXPECT_DOUBLE_EQ(j["rois"][0]["scale_used"][0].get<double>(), 2.5);
  } else {
    EXPECT_LT(j["rois"][0]["scale_used"][0].get<double>(), 2.5);
    EXPECT_NE(c.out.find("factor reduced"), std::string::npos);
  }
}

TEST(CliMagnify, BadInputAndOptionsFailCleanly) {
  const std::string open = test::tmp_path("open_tet.off");
  {
    std::ofstream f(open);
    f << "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n";
  }
  CliRun c = run("magnify " + open + " -o " + test::tmp_path("x.vtk"));
  EXPECT_EQ(c.code, 1);
  EXPECT_NE(c.err.find(open), std::string::npos) << c.err;
  c = run("magnify " + model("bunny00") + " -o " + test::tmp_path("x.vtu"));
  EXPECT_EQ(c.code, 2) << c.err;
  c = run("magnify " + model("bunny00") + " --tet-quality 1.0");
  EXPECT_EQ(c.code, 2) << c.err;
  c = run("magnify " + model("bunny00") + " --scale 99=2");
  EXPECT_EQ(c.code, 1) << c.err;
  EXPECT_NE(c.err.find("99"), std::string::npos) << c.err;
  c = run("magnify " + test::tmp_path("missing.off"));
  EXPECT_EQ(c.code, 1);
}
