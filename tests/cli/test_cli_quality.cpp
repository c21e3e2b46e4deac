// The hexmag program end to end: quality figures of published meshes against an independent
// evaluator (shared/reference/peer_meshes/README.md), and one clear error line per bad input.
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

struct Peer {
  const char* file;
  long long hexes;
  double msj, asj;
  long long singular, val3, val5, curves, components;
};

}  // namespace

class PeerMesh : public ::testing::TestWithParam<Peer> {};

TEST_P(PeerMesh, ReproducesTheReferenceEvaluator) {
  const Peer& p = GetParam();
  const std::string json = test::tmp_path(std::string(p.file) + ".json");
  const CliRun r = run("quality " + test::shared_dir() + "/reference/peer_meshes/" + p.file + " --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  EXPECT_EQ(j["hex_count"].get<long long>(), p.hexes);
  EXPECT_NEAR(j["min_scaled_jacobian"].get<double>(), p.msj, 1e-4);
  EXPECT_NEAR(j["avg_scaled_jacobian"].get<double>(), p.asj, 1e-4);
  EXPECT_EQ(j["inverted_count"].get<long long>(), 0);
  EXPECT_EQ(j["singular_edges_interior"].get<long long>() + j["singular_edges_boundary"].get<long long>(), p.singular);
  EXPECT_EQ(j["singular_valence_interior"].value("3", 0LL), p.val3);
  EXPECT_EQ(j["singular_valence_interior"].value("5", 0LL), p.val5);
  EXPECT_EQ(j["singular_curves"].get<long long>(), p.curves);
  EXPECT_EQ(j["base_complex_components"].get<long long>(), p.components);
  for (const char* key : {"volume", "singular_edges_boundary"}) EXPECT_TRUE(j.contains(key)) << key;
}

INSTANTIATE_TEST_SUITE_P(
    Published, PeerMesh,
    ::testing::Values(Peer{"l1_kitty.mesh", 7083, 0.4244, 0.9101, 422, 357, 65, 75, 121},
                      Peer{"l1_rod.vtk", 11092, 0.4181, 0.9290, 568, 468, 100, 80, 122},
                      Peer{"fang_knot.vtk", 23616, 0.3594, 0.9214, 1084, 1034, 50, 50, 50},
                      Peer{"gs_kitten_2.mesh", 3445, 0.2571, 0.8663, 212, 212, 0, 4, 5}),
    [](const ::testing::TestParamInfo<Peer>& info) {
      std::string n = info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(CliQuality, HausdorffAgainstTheSweptKitten) {
  // The reference gives surface -> hex 67.3 per mille.  For hex -> surface it gives 32.1; dense
  // sampling of the bilinear boundary faces finds 40.7 there, so the reference's sampling was
  // coarser: we hold that direction to its lower bound only.
  const std::string dir = test::shared_dir() + "/reference/peer_meshes/";
  const std::string json = test::tmp_path("kitten_h.json");
  const CliRun r = run("quality " + dir + "gs_kitten_2.mesh --surface " + dir + "gs_tri_kitten.off --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  EXPECT_NEAR(j["hausdorff_ref_to_mesh_permille"].get<double>(), 67.3, 0.5);
  EXPECT_GE(j["hausdorff_mesh_to_ref_permille"].get<double>(), 32.1);
  EXPECT_NEAR(j["hausdorff_permille"].get<double>(), 67.3, 0.5);
}

TEST(CliQuality, InvertedMeshIsNotASuccess) {
  HexMesh m = test::grid(2, 1, 1);
  std::swap(m.H(0, 0), m.H(0, 4));  // fold one element
  std::swap(m.H(0, 1), m.H(0, 5));
  std::swap(m.H(0, 2), m.H(0, 6));
  std::swap(m.H(0, 3), m.H(0, 7));
  const std::string path = test::tmp_path("inverted.vtk");
  ASSERT_TRUE(write_hex_mesh(path, m).ok());
  const CliRun r = run("quality " + path);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("1 inverted element"), std::string::npos) << r.err;
}

struct BadFile {
  const char* name;
  const char* content;
  const char* expect;
};

class CliBadSurface : public ::testing::TestWithParam<BadFile> {};

TEST_P(CliBadSurface, OneLineNamingTheFileAndNonZeroExit) {
  const std::string path = test::tmp_path(GetParam().name);
  std::ofstream(path) << GetParam().content;
  const CliRun r = run("info " + path);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(path + ": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(GetParam().expect), std::string::npos) << r.err;
}

// A unit cube as OFF text, with edits.
#define CUBE_V "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
#define CUBE_F "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n3 3 4 7\n"

INSTANTIATE_TEST_SUITE_P(
    Classes, CliBadSurface,
    ::testing::Values(
        BadFile{"empty.off", "", "empty"},
        BadFile{"garbage.off", "hello world\n", "not an OFF file"},
        BadFile{"open.off", "OFF\n8 11 0\n" CUBE_V "3 0 2 1\n3 0 3 2\n3 4 5 6\n3 4 6 7\n3 0 1 5\n3 0 5 4\n3 1 2 6\n3 1 6 5\n3 2 3 7\n3 2 7 6\n3 3 0 4\n", "not closed: 3 border edges"},
        BadFile{"nonmanifold.off", "OFF\n9 13 0\n" CUBE_V "0.5 -1 -1\n" CUBE_F "3 0 1 8\n", "non-manifold edge"},
        BadFile{"nan.off", "OFF\n8 12 0\n0 0 nan\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n" CUBE_F, "NaN"},
        BadFile{"degenerate.off", "OFF\n8 12 0\n0 0 0\n0 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n" CUBE_F, "degenerate"},
        BadFile{"index.off", "OFF\n8 1 0\n" CUBE_V "3 0 2 9\n", "out of range"},
        BadFile{"truncated.off", "OFF\n8 12 0\n" CUBE_V "3 0 2 1\n", "truncated"},
        BadFile{"huge.off", "OFF\n800000000 12 0\n" CUBE_V, "exceed what the file holds"},
        BadFile{"folded.off", "OFF\n8 12 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 0.1\n1 0 0.1\n0.6 0.6 -0.5\n0 1 0.1\n" CUBE_F, "self-intersecting"},
        BadFile{"model.xyz", "1 2 3\n", "unknown surface format"}),
    [](const ::testing::TestParamInfo<BadFile>& info) {
      std::string n = info.param.name;
      return n.substr(0, n.find('.'));
    });

TEST(CliInfo, MissingFileAndComponents) {
  CliRun r = run("info /nonexistent/x.off");
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err, "hexmag info: /nonexistent/x.off: cannot open file for reading\n");
  const std::string two = test::tmp_path("two.off");
  std::ofstream(two) << "OFF\n8 8 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n5 0 0\n6 0 0\n5 1 0\n5 0 1\n"
                        "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n";
  r = run("info " + two);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("2 components"), std::string::npos) << r.err;
}

TEST(CliInfo, ReportsAPublicModel) {
  const std::string json = test::tmp_path("bunny.json");
  const CliRun r = run("info " + test::data_dir() + "/meshes/bunny00.off --json " + json);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = read_json(json);
  EXPECT_EQ(j["surface"]["faces"].get<long long>(), 75408);
  EXPECT_EQ(j["surface"]["components"].get<long long>(), 1);
  EXPECT_GT(j["surface"]["volume"].get<double>(), 0.19);
}

TEST(CliUsage, AbsurdOptionsAndHelp) {
  EXPECT_EQ(run("quality --help").code, 0);
  EXPECT_EQ(run("--help").code, 0);
  const std::string mesh = test::shared_dir() + "/reference/peer_meshes/gs_kitten_2.mesh";
  CliRun r = run("quality " + mesh + " --bins 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--bins"), std::string::npos) << r.err;
  EXPECT_EQ(run("quality " + mesh + " --bins abc").code, 2);
  EXPECT_EQ(run("quality " + mesh + " --frobnicate").code, 2);
  EXPECT_EQ(run("quality").code, 2);
  EXPECT_EQ(run("nosuchcommand").code, 2);
}
