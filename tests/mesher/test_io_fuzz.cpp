// Seeded mutation fuzzing of every reader: each must return an error or a valid mesh for any
// input, never crash, hang or allocate what a file merely claims.  12,500 inputs per reader
// (100,000 in all) by default; HEXMAG_FUZZ_PER_READER overrides.  Runs in the sanitizer build.
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "hexmag/io.h"
#include "test_util.h"

using namespace hexmag;

namespace {

std::string file_text(const std::string& path) {
  std::string s;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return s;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

// Sample files written by our own writers, plus hand-made variants of other layouts.
std::string sample(const std::string& ext) {
  const HexMesh m = test::grid(2, 2, 1);
  MeshData d;
  d.cell_data.push_back({"q", 1, std::vector<double>(4, 0.5), false});
  d.point_data.push_back({"u", 3, std::vector<double>(3 * 18, 0.25), false});
  const std::string p = test::tmp_path("fuzz_sample" + ext);
  if (ext == ".vtk5") {
    return "# vtk DataFile Version 5.1\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n"
           "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\nCELLS 3 12\nOFFSETS vtktypeint64\n"
           "0 8 12\nCONNECTIVITY vtktypeint64\n0 1 2 3 4 5 6 7 0 1 2 3\nCELL_TYPES 2\n12 9\n"
           "CELL_DATA 2\nSCALARS q double 1\nLOOKUP_TABLE default\n0.5 7\nPOINT_DATA 8\n"
           "VECTORS v float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n";
  }
  if (ext == ".mesh" || ext == ".vtk" || ext == ".vtu") {
    EXPECT_TRUE(write_hex_mesh(p, m, &d).ok());
    return file_text(p);
  }
  const TriMesh box = test::box_surface(2, 1, 1);
  if (ext == ".off" || ext == ".ply") {
    EXPECT_TRUE(write_surface(p, box).ok());
    return file_text(p);
  }
  if (ext == ".obj") {
    std::string s = "# box\n";
    for (Eigen::Index i = 0; i < box.V.rows(); ++i)
      s += "v " + std::to_string(box.V(i, 0)) + " " + std::to_string(box.V(i, 1)) + " " + std::to_string(box.V(i, 2)) + "\n";
    for (Eigen::Index f = 0; f < box.F.rows(); ++f)
      s += "f " + std::to_string(box.F(f, 0) + 1) + " " + std::to_string(box.F(f, 1) + 1) + " " + std::to_string(box.F(f, 2) + 1) + "\n";
    return s;
  }
  if (ext == ".stl") {
    std::string s = "solid b\n";
    for (Eigen::Index f = 0; f < box.F.rows(); ++f) {
      s += "facet normal 0 0 1\nouter loop\n";
      for (int k = 0; k < 3; ++k)
        s += "vertex " + std::to_string(box.V(box.F(f, k), 0)) + " " + std::to_string(box.V(box.F(f, k), 1)) + " " + std::to_string(box.V(box.F(f, k), 2)) + "\n";
      s += "endloop\nendfacet\n";
    }
    return s + "endsolid b\n";
  }
  return "";
}

const char* const kTokens[] = {"0", "-1", "1", "7", "999999999999", "2147483647", "-2147483648", "4294967296",
                               "nan", "inf", "-inf", "1e308", "1e-320", "x", "\n", " ", "#", "<", ">", "\"",
                               "12", "8", "3", "End", "Vertices", "Hexahedra", "CELLS", "POINTS",
                               "OFFSETS", "</DataArray>", "<DataArray format=\"ascii\">", "facet", "f", "v"};

std::string mutate(const std::string& in, std::mt19937& rng) {
  std::string s = in;
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits; ++e) {
    if (s.empty()) s = "0";
    const size_t pos = rng() % s.size();
    switch (rng() % 7) {
      case 0:  // flip a byte
        s[pos] = static_cast<char>(rng() & 0xff);
        break;
      case 1:  // truncate
        s.resize(pos);
        break;
      case 2:  // delete a range
        s.erase(pos, 1 + rng() % 16);
        break;
      case 3:  // insert a token
        s.insert(pos, std::string(" ") + kTokens[rng() % (sizeof kTokens / sizeof *kTokens)] + " ");
        break;
      case 4: {  // replace a number-like token with another
        size_t b = s.find_first_of("0123456789", pos);
        if (b == std::string::npos) break;
        size_t end = s.find_first_not_of("0123456789.-e", b);
        s.replace(b, (end == std::string::npos ? s.size() : end) - b, kTokens[rng() % 8]);
        break;
      }
      case 5: {  // duplicate a range
        const size_t len = 1 + rng() % 64;
        s.insert(pos, s.substr(pos, len));
        break;
      }
      default:  // swap two bytes
        std::swap(s[pos], s[rng() % s.size()]);
    }
  }
  return s;
}

int per_reader() {
  const char* e = std::getenv("HEXMAG_FUZZ_PER_READER");
  return e ? std::max(1, std::atoi(e)) : 12500;
}

void fuzz_hex(const std::string& ext, const std::string& seed_text, unsigned seed) {
  std::mt19937 rng(seed);
  int ok = 0;
  for (int i = 0; i < per_reader(); ++i) {
    const std::string input = i == 0 ? seed_text : mutate(seed_text, rng);
    HexMesh m;
    MeshData d;
    const Status s = read_hex_mesh_from_string(input, ext, "fuzz", m, &d);
    if (s.ok()) {
      ++ok;
      ASSERT_GT(m.H.rows(), 0);
      ASSERT_TRUE(m.V.allFinite());
      ASSERT_TRUE((m.H.array() >= 0).all() && (m.H.array() < m.V.rows()).all());
      for (const auto& a : d.cell_data) ASSERT_EQ(a.values.size(), static_cast<size_t>(m.H.rows() * a.components));
      for (const auto& a : d.point_data) ASSERT_EQ(a.values.size(), static_cast<size_t>(m.V.rows() * a.components));
    } else {
      ASSERT_EQ(s.message().rfind("fuzz: ", 0), 0u) << s.message();
    }
  }
  EXPECT_GT(ok, 0) << "the unmutated sample must read";
  ::testing::Test::RecordProperty("accepted", ok);
}

void fuzz_surface(const std::string& ext, const std::string& seed_text, unsigned seed) {
  std::mt19937 rng(seed);
  int ok = 0;
  for (int i = 0; i < per_reader(); ++i) {
    const std::string input = i == 0 ? seed_text : mutate(seed_text, rng);
    if (std::getenv("HEXMAG_FUZZ_DUMP")) {
      FILE* f = std::fopen(std::getenv("HEXMAG_FUZZ_DUMP"), "wb");
      std::fwrite(input.data(), 1, input.size(), f);
      std::fclose(f);
    }
    TriMesh t;
    const Status s = read_surface_from_string(input, ext, "fuzz", t);
    if (s.ok()) {
      ++ok;
      ASSERT_GT(t.F.rows(), 0);
      ASSERT_TRUE((t.F.array() >= 0).all() && (t.F.array() < t.V.rows()).all());
      ASSERT_LE(t.V.rows(), static_cast<Eigen::Index>(input.size()));
    } else {
      ASSERT_EQ(s.message().rfind("fuzz: ", 0), 0u) << s.message();
    }
  }
  EXPECT_GT(ok, 0) << "the unmutated sample must read";
}

}  // namespace

TEST(FuzzReaders, Medit) { fuzz_hex(".mesh", sample(".mesh"), 1); }
TEST(FuzzReaders, LegacyVtk) { fuzz_hex(".vtk", sample(".vtk"), 2); }
TEST(FuzzReaders, LegacyVtk5Layout) { fuzz_hex(".vtk", sample(".vtk5"), 3); }
TEST(FuzzReaders, Vtu) { fuzz_hex(".vtu", sample(".vtu"), 4); }
TEST(FuzzReaders, Off) { fuzz_surface(".off", sample(".off"), 5); }
TEST(FuzzReaders, Obj) { fuzz_surface(".obj", sample(".obj"), 6); }
TEST(FuzzReaders, Ply) { fuzz_surface(".ply", sample(".ply"), 7); }
TEST(FuzzReaders, AsciiStl) { fuzz_surface(".stl", sample(".stl"), 8); }
