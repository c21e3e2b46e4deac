#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

#include "hexmag/io.h"
#include "test_util.h"

using namespace hexmag;

namespace {

HexMesh perturbed_grid() {
  HexMesh m = test::grid(3, 2, 2, 3.0, 2.0, 2.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  for (Eigen::Index i = 0; i < m.V.rows(); ++i)
    for (int k = 0; k < 3; ++k) m.V(i, k) += u(rng) * 1e-3 + 1e-17 * i;  // awkward binary values
  return m;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& s) { std::ofstream(path) << s; }

}  // namespace

class HexRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(HexRoundTrip, PreservesEveryCoordinateAndIndex) {
  const HexMesh m = perturbed_grid();
  MeshData data;
  data.cell_data.push_back({"scaled_jacobian", 1, std::vector<double>(m.H.rows(), 0.125), false});
  std::vector<double> region(m.H.rows());
  for (size_t i = 0; i < region.size(); ++i) region[i] = static_cast<double>(i % 3);
  data.cell_data.push_back({"region", 1, region, true});
  std::vector<double> disp(3 * m.V.rows());
  for (size_t i = 0; i < disp.size(); ++i) disp[i] = 1.0 / (1.0 + i);
  data.point_data.push_back({"displacement", 3, disp, false});

  const std::string path = test::tmp_path("roundtrip" + GetParam());
  ASSERT_TRUE(write_hex_mesh(path, m, &data).ok());
  HexMesh r;
  MeshData rd;
  const Status s = read_hex_mesh(path, r, &rd);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(r.V.rows(), m.V.rows());
  ASSERT_EQ(r.H.rows(), m.H.rows());
  EXPECT_TRUE((r.V.array() == m.V.array()).all()) << "coordinates changed";
  EXPECT_TRUE((r.H.array() == m.H.array()).all()) << "indices changed";
  if (GetParam() != ".mesh") {
    const DataArray* sj = rd.find_cell("scaled_jacobian");
    const DataArray* reg = rd.find_cell("region");
    const DataArray* d = rd.find_point("displacement");
    ASSERT_TRUE(sj && reg && d);
    EXPECT_EQ(sj->values, data.cell_data[0].values);
    EXPECT_EQ(reg->values, region);
    EXPECT_EQ(d->components, 3);
    EXPECT_EQ(d->values, disp);
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, HexRoundTrip, ::testing::Values(".mesh", ".vtk", ".vtu"));

TEST(HexIO, ReadsVtk5OffsetsLayoutAndSkipsLowerDimensionalCells) {
  const std::string vtk =
      "# vtk DataFile Version 5.1\nvtk output\nASCII\nDATASET UNSTRUCTURED_GRID\n"
      "POINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0\n0 0 1 1 0 1 1 1 1 0 1 1\n"
      "CELLS 3 12\nOFFSETS vtktypeint64\n0 8 12\nCONNECTIVITY vtktypeint64\n"
      "0 1 2 3 4 5 6 7\n0 1 2 3\nCELL_TYPES 2\n12\n9\n"
      "CELL_DATA 2\nSCALARS q double 1\nLOOKUP_TABLE default\n0.5 7\n";
  HexMesh m;
  MeshData d;
  StageStats st;
  const Status s = read_hex_mesh_from_string(vtk, ".vtk", "t.vtk", m, &d, &st);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(m.H.rows(), 1);
  EXPECT_EQ(m.V.rows(), 8);
  ASSERT_NE(d.find_cell("q"), nullptr);
  EXPECT_EQ(d.find_cell("q")->values, std::vector<double>{0.5});  // the quad's value dropped
  EXPECT_EQ(st.warnings.size(), 1u);
}

TEST(HexIO, WritesGmsh41) {
  const HexMesh m = test::grid(2, 1, 1);
  const std::string path = test::tmp_path("grid.msh");
  ASSERT_TRUE(write_hex_mesh(path, m).ok());
  const std::string s = slurp(path);
  EXPECT_EQ(s.rfind("$MeshFormat\n4.1 0 8\n$EndMeshFormat\n", 0), 0u);
  EXPECT_NE(s.find("$Nodes\n1 12 1 12\n3 1 0 12\n"), std::string::npos);
  EXPECT_NE(s.find("$Elements\n1 2 1 2\n3 1 5 2\n1 1 2 5 4 7 8 11 10\n"), std::string::npos);
}

TEST(HexIO, WritesTetMeshes) {
  TetMesh t;
  t.V.resize(4, 3);
  t.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  t.T.resize(1, 4);
  t.T << 0, 1, 2, 3;
  ASSERT_TRUE(write_tet_mesh(test::tmp_path("t.vtk"), t).ok());
  ASSERT_TRUE(write_tet_mesh(test::tmp_path("t.mesh"), t).ok());
  EXPECT_NE(slurp(test::tmp_path("t.vtk")).find("CELL_TYPES 1\n10\n"), std::string::npos);
  EXPECT_NE(slurp(test::tmp_path("t.mesh")).find("Tetrahedra\n1\n1 2 3 4 1\n"), std::string::npos);
  EXPECT_FALSE(write_tet_mesh(test::tmp_path("t.xyz"), t).ok());
}

struct BadHex {
  const char* ext;
  const char* text;
  const char* expect;  // part of the message
};

class HexBadInput : public ::testing::TestWithParam<BadHex> {};

TEST_P(HexBadInput, ClearError) {
  HexMesh m;
  const Status s = read_hex_mesh_from_string(GetParam().text, GetParam().ext, "bad" + std::string(GetParam().ext), m);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("bad" + std::string(GetParam().ext) + ": "), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(GetParam().expect), std::string::npos) << s.message();
}

INSTANTIATE_TEST_SUITE_P(
    Malformed, HexBadInput,
    ::testing::Values(
        BadHex{".mesh", "", "empty"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n", "truncated"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n99999999999\n", "bad count"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 x 0\n", "garbled"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n1\n1 2 3 4 5 6 7 8 0\nEnd\n", "outside"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nTetrahedra\n1\n1 1 1 1 0\nEnd\n", "only all-hex"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 2\n", "3-dimensional"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n1\nnan 0 0 0\nHexahedra\n1\n1 1 1 1 1 1 1 1 0\nEnd\n", "NaN"},
        BadHex{".mesh", "MeshVersionFormatted 2\nDimension 3\nVertices\n0\nEnd\n", "no hexahedra"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nBINARY\n", "binary"},
        BadHex{".vtk", "hello\nx\nASCII\n", "not a legacy VTK"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n", "UNSTRUCTURED_GRID"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 3 float\n0 0 0\n", "POINTS"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 9\n8 0 0 0 0 0 0 0 5\nCELL_TYPES 1\n12\n", "outside"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 1 5\n4 0 0 0 0\nCELL_TYPES 1\n10\n", "only all-hex"},
        BadHex{".vtk", "# vtk DataFile Version 3.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 1 float\n0 0 0\nCELLS 2000000000 9\n", "truncated"},
        BadHex{".vtu", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"1\" NumberOfCells=\"1\"><Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">AAAA</DataArray></Points></Piece></UnstructuredGrid></VTKFile>", "not supported"},
        BadHex{".vtu", "<VTKFile type=\"PolyData\">", "UnstructuredGrid"},
        BadHex{".vtu", "<VTKFile type=\"UnstructuredGrid\"><Piece NumberOfPoints=\"2\" NumberOfCells=\"0\"><Points><DataArray NumberOfComponents=\"3\" format=\"ascii\">0 0 0</DataArray></Points></Piece></VTKFile>", "Points array"},
        BadHex{".xyz", "1 2 3", "unknown hex mesh format"}),
    [](const ::testing::TestParamInfo<BadHex>& info) {
      return std::string(info.param.ext + 1) + "_" + std::to_string(info.index);
    });

TEST(HexIO, MissingFileNamesIt) {
  HexMesh m;
  const Status s = read_hex_mesh("/nonexistent/dir/m.vtk", m);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "/nonexistent/dir/m.vtk: cannot open file for reading");
}

// ---- surfaces ----

TEST(SurfaceIO, ReadsEveryFormat) {
  const TriMesh box = test::box_surface(2, 1, 1);
  const std::string off = test::tmp_path("box.off"), ply = test::tmp_path("box.ply");
  ASSERT_TRUE(write_surface(off, box).ok());
  ASSERT_TRUE(write_surface(ply, box).ok());
  // OBJ and ASCII / binary STL written here by hand.
  std::string obj, stl = "solid box\n";
  for (Eigen::Index i = 0; i < box.V.rows(); ++i)
    obj += "v " + std::to_string(box.V(i, 0)) + " " + std::to_string(box.V(i, 1)) + " " + std::to_string(box.V(i, 2)) + "\n";
  std::string bin(80, ' ');
  const uint32_t n = static_cast<uint32_t>(box.F.rows());
  bin.append(reinterpret_cast<const char*>(&n), 4);
  for (Eigen::Index f = 0; f < box.F.rows(); ++f) {
    obj += "f " + std::to_string(box.F(f, 0) + 1) + " " + std::to_string(box.F(f, 1) + 1) + " " + std::to_string(box.F(f, 2) + 1) + "\n";
    stl += "facet normal 0 0 0\nouter loop\n";
    float rec[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      stl += "vertex " + std::to_string(box.V(box.F(f, k), 0)) + " " + std::to_string(box.V(box.F(f, k), 1)) + " " + std::to_string(box.V(box.F(f, k), 2)) + "\n";
      for (int c = 0; c < 3; ++c) rec[3 + 3 * k + c] = static_cast<float>(box.V(box.F(f, k), c));
    }
    stl += "endloop\nendfacet\n";
    bin.append(reinterpret_cast<const char*>(rec), 48);
    bin.append(2, '\0');
  }
  stl += "endsolid box\n";
  spit(test::tmp_path("box.obj"), obj);
  spit(test::tmp_path("box_ascii.stl"), stl);
  spit(test::tmp_path("box_binary.stl"), bin);
  for (const char* name : {"box.off", "box.ply", "box.obj", "box_ascii.stl", "box_binary.stl"}) {
    TriMesh s;
    const Status st = read_surface(test::tmp_path(name), s);
    ASSERT_TRUE(st.ok()) << name << ": " << st.message();
    EXPECT_EQ(s.V.rows(), 8) << name;  // STL readers merge the corners
    EXPECT_EQ(s.F.rows(), 12) << name;
    EXPECT_NEAR((s.V.colwise().maxCoeff() - s.V.colwise().minCoeff()).norm(), std::sqrt(6.0), 1e-6) << name;
  }
}

TEST(SurfaceIO, WritesFaceColours) {
  const TriMesh box = test::box_surface();
  Eigen::MatrixX3i colors = Eigen::MatrixX3i::Constant(12, 3, 200);
  colors(1, 0) = 17;  // face 1 is 0 3 2
  ASSERT_TRUE(write_surface(test::tmp_path("c.ply"), box, &colors).ok());
  ASSERT_TRUE(write_surface(test::tmp_path("c.off"), box, &colors).ok());
  const std::string ply = slurp(test::tmp_path("c.ply"));
  EXPECT_NE(ply.find("property uchar red"), std::string::npos);
  EXPECT_NE(ply.find("3 0 3 2 17 200 200\n"), std::string::npos);
  EXPECT_NE(slurp(test::tmp_path("c.off")).find("3 0 3 2 17 200 200\n"), std::string::npos);
  TriMesh back;
  ASSERT_TRUE(read_surface(test::tmp_path("c.ply"), back).ok());
  EXPECT_EQ(back.F.rows(), 12);
  EXPECT_FALSE(write_surface(test::tmp_path("c.stl"), box).ok());
}

TEST(SurfaceIO, BadFiles) {
  TriMesh s;
  EXPECT_NE(read_surface("/nonexistent/a.off", s).message().find("cannot open"), std::string::npos);
  EXPECT_NE(read_surface_from_string("", ".off", "e.off", s).message(), "");
  EXPECT_NE(read_surface_from_string("  \n", ".off", "e.off", s).message().find("empty"), std::string::npos);
  EXPECT_NE(read_surface_from_string("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", ".off", "r.off", s)
                .message().find("r.off: "), std::string::npos);
  EXPECT_NE(read_surface_from_string("OFF\n3 1 0\n0 0 0\n", ".off", "t.off", s).message().find("t.off"), std::string::npos);
  EXPECT_NE(read_surface_from_string("xyz", ".dxf", "a.dxf", s).message().find("unknown surface format"), std::string::npos);
}
