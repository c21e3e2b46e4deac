// Adapter: OpenMesh's file readers feeding a raw vertex/face list (no halfedge structure, so that
// non-manifold or open inputs reach check_surface intact instead of being silently repaired).
// The only file that includes OpenMesh headers.
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cmath>
#include <stdexcept>
#include <sstream>
#include <vector>

#include "openmesh_adapters.h"

namespace hexmag {
namespace {

using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::VertexHandle;

// Collects what a reader reports.  reserve() is ignored on purpose: counts in a file header are
// claims, not facts, and must not decide an allocation.
class RawImporter final : public OpenMesh::IO::BaseImporter {
 public:
  std::vector<double> xyz;
  std::vector<int> tris;
  long long polygons = 0;       // faces with more than 3 corners, split into fans
  long long faces_read = 0;     // add_face calls
  long long bad_faces = 0;      // faces with fewer than 3 corners or invalid handles
  long long max_vertices = 0, max_faces = 0;  // beyond these the reader is stopped

  VertexHandle add_vertex(const OpenMesh::Vec3f& p) override {
    return push(p[0], p[1], p[2]);
  }
  VertexHandle add_vertex(const OpenMesh::Vec3d& p) override { return push(p[0], p[1], p[2]); }
  VertexHandle add_vertex() override { return push(0, 0, 0); }
  HalfedgeHandle add_edge(VertexHandle, VertexHandle) override { return HalfedgeHandle(); }
  FaceHandle add_face(const VHandles& idx) override {
    ++faces_read;
    const int nv = static_cast<int>(xyz.size() / 3);
    if (idx.size() < 3) {
      ++bad_faces;
      return FaceHandle();
    }
    if (static_cast<int>(idx.size()) > nv) throw std::length_error("a face with more corners than vertices");
    for (const auto& h : idx)
      if (!h.is_valid() || h.idx() >= nv) {
        ++bad_faces;
        return FaceHandle();
      }
    if (idx.size() > 3) ++polygons;
    if (static_cast<long long>(tris.size() / 3 + idx.size()) > max_faces)
      throw std::length_error("more faces than the file can hold");
    for (size_t k = 1; k + 1 < idx.size(); ++k) {
      tris.push_back(idx[0].idx());
      tris.push_back(idx[k].idx());
      tris.push_back(idx[k + 1].idx());
    }
    return FaceHandle(static_cast<int>(tris.size() / 3) - 1);
  }
  FaceHandle add_face(HalfedgeHandle) override { return FaceHandle(); }
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec2f>&) override {}
  void add_face_texcoords(FaceHandle, VertexHandle, const std::vector<OpenMesh::Vec3f>&) override {}
  void set_face_texindex(FaceHandle, int) override {}
  void set_point(VertexHandle h, const OpenMesh::Vec3f& p) override {
    if (h.is_valid() && static_cast<size_t>(h.idx()) * 3 + 2 < xyz.size())
      for (int k = 0; k < 3; ++k) xyz[3 * h.idx() + k] = p[k];
  }
  void set_halfedge(VertexHandle, HalfedgeHandle) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(VertexHandle, const OpenMesh::Vec3d&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_color(VertexHandle, const OpenMesh::Vec4f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec2f&) override {}
  void set_status(VertexHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(HalfedgeHandle, HalfedgeHandle) override {}
  void set_face(HalfedgeHandle, FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec2f&) override {}
  void set_texcoord(VertexHandle, const OpenMesh::Vec3f&) override {}
  void set_texcoord(HalfedgeHandle, const OpenMesh::Vec3f&) override {}
  void set_status(HalfedgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_normal(FaceHandle, const OpenMesh::Vec3d&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec3f&) override {}
  void set_color(FaceHandle, const OpenMesh::Vec4f&) override {}
  void set_status(FaceHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}
  bool is_triangle_mesh() const override { return false; }
  void reserve(unsigned int, unsigned int, unsigned int) override {}
  size_t n_vertices() const override { return xyz.size() / 3; }
  size_t n_faces() const override { return tris.size() / 3; }
  size_t n_edges() const override { return 0; }

 private:
  VertexHandle push(double x, double y, double z) {
    if (static_cast<long long>(xyz.size() / 3) >= max_vertices)
      throw std::length_error("more vertices than the file can hold");
    xyz.push_back(x);
    xyz.push_back(y);
    xyz.push_back(z);
    return VertexHandle(static_cast<int>(xyz.size() / 3) - 1);
  }
};

}  // namespace

namespace openmesh {

Status read_surface(const std::string& content, const std::string& ext, const std::string& name,
                    TriMesh& surf, long long& polygons) {
  // OpenMesh reports problems on its own streams; ours are the Status messages.
  omerr().disable();
  omlog().disable();
  omout().disable();
  RawImporter imp;
  // No file holds more vertices than half its bytes or more triangles than its bytes.
  imp.max_vertices = static_cast<long long>(content.size()) / 2 + 3;
  imp.max_faces = static_cast<long long>(content.size()) + 1;
  OpenMesh::IO::Options opt;
  bool ok = false;
  try {
    std::istringstream in(content, std::ios::in | std::ios::binary);
    if (ext == ".stl") {
      // Binary STL: 80-byte header, uint32 count, 50 bytes per triangle.  Anything that is not
      // exactly that size is read as ASCII.
      bool binary = false;
      if (content.size() >= 84) {
        uint32_t n = 0;
        for (int k = 0; k < 4; ++k) n |= static_cast<uint32_t>(static_cast<unsigned char>(content[80 + k])) << (8 * k);
        binary = content.size() == 84 + 50ull * n;
      }
      if (binary) opt += OpenMesh::IO::Options::Binary;
    }
    ok = OpenMesh::IO::IOManager().read(in, ext.substr(1), imp, opt);
  } catch (const std::exception& e) {
    return Status::error(name + ": unreadable (" + e.what() + ")");
  } catch (...) {
    return Status::error(name + ": unreadable");
  }
  if (!ok) return Status::error(name + ": unreadable or malformed " + ext.substr(1) + " file");
  if (imp.xyz.empty()) return Status::error(name + ": no vertices");
  if (imp.tris.empty()) return Status::error(name + ": no faces");
  if (imp.bad_faces > 0)
    return Status::error(name + ": " + std::to_string(imp.bad_faces) +
                         " faces with fewer than 3 corners or vertex indices out of range");
  const Eigen::Index nv = static_cast<Eigen::Index>(imp.xyz.size() / 3);
  const Eigen::Index nf = static_cast<Eigen::Index>(imp.tris.size() / 3);
  surf.V = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(imp.xyz.data(), nv, 3);
  surf.F = Eigen::Map<const Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>>(imp.tris.data(), nf, 3);
  polygons = imp.polygons;
  return {};
}

}  // namespace openmesh

}  // namespace hexmag
