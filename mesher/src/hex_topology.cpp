#include "hexmag/hex_topology.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>

namespace hexmag {

const std::array<std::array<int, 4>, 6> kHexFaces = {{
    {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};

const std::array<std::array<int, 2>, 12> kHexEdges = {{
    {0, 1}, {3, 2}, {4, 5}, {7, 6},   // along x
    {0, 3}, {1, 2}, {4, 7}, {5, 6},   // along y
    {0, 4}, {1, 5}, {2, 6}, {3, 7}}};  // along z

const std::array<std::array<int, 3>, 8> kHexCornerNeighbors = {{
    {1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};

const std::array<std::array<int, 2>, 12> kHexEdgeFaces = {{
    {0, 2}, {0, 4}, {1, 2}, {1, 4}, {0, 5}, {0, 3}, {1, 5}, {1, 3}, {2, 5}, {2, 3}, {3, 4}, {4, 5}}};

Eigen::VectorXd hex_mean_edge_lengths(const HexMesh& mesh) {
  Eigen::VectorXd h(mesh.H.rows());
  for (Eigen::Index e = 0; e < mesh.H.rows(); ++e) {
    double s = 0;
    for (const auto& ed : kHexEdges) s += (mesh.V.row(mesh.H(e, ed[0])) - mesh.V.row(mesh.H(e, ed[1]))).norm();
    h[e] = s / 12;
  }
  return h;
}

long long remove_unreferenced_vertices(HexMesh& mesh) {
  std::vector<int> map(mesh.V.rows(), -1);
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h)
    for (int k = 0; k < 8; ++k) map[mesh.H(h, k)] = 0;
  int n = 0;
  for (int& m : map)
    if (m == 0) m = n++;
  const long long removed = mesh.V.rows() - n;
  if (removed == 0) return 0;
  Eigen::MatrixX3d V(n, 3);
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (map[v] >= 0) V.row(map[v]) = mesh.V.row(v);
  mesh.V.swap(V);
  for (Eigen::Index h = 0; h < mesh.H.rows(); ++h)
    for (int k = 0; k < 8; ++k) mesh.H(h, k) = map[mesh.H(h, k)];
  return removed;
}

HexTopology hex_topology(const HexMesh& mesh) {
  HexTopology t;
  const int nh = static_cast<int>(mesh.H.rows());
  const int nv = static_cast<int>(mesh.V.rows());

  // Faces: sort (sorted key, hex, local face) records and group equal keys.
  struct FaceRec {
    std::array<int, 4> key;
    int hex, local;
  };
  std::vector<FaceRec> fr;
  fr.reserve(static_cast<size_t>(nh) * 6);
  for (int h = 0; h < nh; ++h)
    for (int f = 0; f < 6; ++f) {
      FaceRec r;
      for (int k = 0; k < 4; ++k) r.key[k] = mesh.H(h, kHexFaces[f][k]);
      std::sort(r.key.begin(), r.key.end());
      r.hex = h;
      r.local = f;
      fr.push_back(r);
    }
  std::sort(fr.begin(), fr.end(), [](const FaceRec& a, const FaceRec& b) {
    return a.key != b.key ? a.key < b.key : a.hex < b.hex;
  });
  t.hex_faces.assign(nh, {-1, -1, -1, -1, -1, -1});
  for (size_t i = 0; i < fr.size();) {
    size_t j = i;
    while (j < fr.size() && fr[j].key == fr[i].key) ++j;
    const int q = static_cast<int>(t.faces.size());
    std::array<int, 4> verts;
    for (int k = 0; k < 4; ++k) verts[k] = mesh.H(fr[i].hex, kHexFaces[fr[i].local][k]);
    t.faces.push_back(verts);
    t.face_hex.push_back({fr[i].hex, j - i >= 2 ? fr[i + 1].hex : -1});
    t.face_local.push_back(fr[i].local);
    if (j - i > 2) t.nonmanifold_faces.push_back(q);
    for (size_t k = i; k < j; ++k) t.hex_faces[fr[k].hex][fr[k].local] = q;
    i = j;
  }
  for (int q = 0; q < static_cast<int>(t.faces.size()); ++q)
    if (t.face_hex[q][1] < 0) t.boundary_faces.push_back(q);

  // Edges: encode the sorted pair in 64 bits, sort, group.
  std::vector<std::pair<uint64_t, int>> er;  // (key, hex*12 + local)
  er.reserve(static_cast<size_t>(nh) * 12);
  for (int h = 0; h < nh; ++h)
    for (int e = 0; e < 12; ++e) {
      uint64_t a = static_cast<uint32_t>(mesh.H(h, kHexEdges[e][0]));
      uint64_t b = static_cast<uint32_t>(mesh.H(h, kHexEdges[e][1]));
      if (a > b) std::swap(a, b);
      er.emplace_back((a << 32) | b, h * 12 + e);
    }
  std::sort(er.begin(), er.end());
  t.hex_edges.assign(nh, {});
  for (size_t i = 0; i < er.size();) {
    size_t j = i;
    while (j < er.size() && er[j].first == er[i].first) ++j;
    const int id = static_cast<int>(t.edges.size());
    t.edges.push_back({static_cast<int>(er[i].first >> 32),
                       static_cast<int>(er[i].first & 0xffffffffu)});
    t.edge_valence.push_back(static_cast<int>(j - i));
    for (size_t k = i; k < j; ++k) t.hex_edges[er[k].second / 12][er[k].second % 12] = id;
    i = j;
  }

  t.edge_on_boundary.assign(t.edges.size(), 0);
  t.vertex_on_boundary.assign(nv, 0);
  for (int q : t.boundary_faces) {
    for (int e : hex_face_edges(t, q)) t.edge_on_boundary[e] = 1;
    for (int v : t.faces[q]) t.vertex_on_boundary[v] = 1;
  }
  return t;
}

std::array<int, 4> hex_face_edges(const HexTopology& t, int q) {
  const int h = t.face_hex[q][0], local = t.face_local[q];
  std::array<int, 4> out{};
  int n = 0;
  for (int k = 0; k < 12; ++k)
    if (kHexEdgeFaces[k][0] == local || kHexEdgeFaces[k][1] == local) out[n++] = t.hex_edges[h][k];
  return out;
}

HexSplit split_hexes(const HexMesh& coarse, int k) {
  HexSplit out;
  k = std::max(k, 1);
  const Eigen::Index nv = coarse.V.rows(), nh = coarse.H.rows();
  // A lattice point of a hex is named by the coarse vertices of nonzero trilinear weight with
  // those weights times k^3 (integers): the same point of a shared face or edge gets the same
  // name from either hex, whatever their local orientations.
  using Name = std::vector<std::pair<int, int>>;
  std::map<Name, int> made;
  std::vector<Eigen::Vector3d> pts;
  for (Eigen::Index v = 0; v < nv; ++v) {
    pts.push_back(coarse.V.row(v).transpose());
    out.support.push_back({static_cast<int>(v)});
  }
  const int n = k + 1;
  std::vector<int> lattice(static_cast<size_t>(n) * n * n);
  out.mesh.H.resize(nh * k * k * k, 8);
  Eigen::Index child = 0;
  for (Eigen::Index e = 0; e < nh; ++e) {
    for (int c = 0; c < n; ++c)
      for (int b = 0; b < n; ++b)
        for (int a = 0; a < n; ++a) {
          Name name;
          const int at[3] = {a, b, c};
          for (int m = 0; m < 8; ++m) {
            int w = 1;
            for (int d = 0; d < 3; ++d) w *= kLatticeCorner[m][d] ? at[d] : k - at[d];
            if (w > 0) name.emplace_back(coarse.H(e, m), w);
          }
          std::sort(name.begin(), name.end());
          int& id = lattice[a + n * (b + n * c)];
          if (name.size() == 1) {
            id = name[0].first;
            continue;
          }
          const auto [it, fresh] = made.try_emplace(name, static_cast<int>(pts.size()));
          id = it->second;
          if (!fresh) continue;
          Eigen::Vector3d x = Eigen::Vector3d::Zero();
          std::vector<int> from;
          for (const auto& [v, w] : name) {
            x += static_cast<double>(w) * coarse.V.row(v).transpose();
            from.push_back(v);
          }
          pts.push_back(x / static_cast<double>(k * k * k));
          out.support.push_back(std::move(from));
        }
    for (int c = 0; c < k; ++c)
      for (int b = 0; b < k; ++b)
        for (int a = 0; a < k; ++a, ++child)
          for (int m = 0; m < 8; ++m) {
            const int* o = kLatticeCorner[m];
            out.mesh.H(child, m) = lattice[(a + o[0]) + n * ((b + o[1]) + n * (c + o[2]))];
          }
  }
  out.mesh.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
  for (size_t i = 0; i < pts.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return out;
}

HexMesh box_hexes(int nx, int ny, int nz, double sx, double sy, double sz) {
  HexMesh m;
  auto id = [&](int i, int j, int k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  m.V.resize((nx + 1) * (ny + 1) * (nz + 1), 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.V.row(id(i, j, k)) << sx * i / nx, sy * j / ny, sz * k / nz;
  m.H.resize(nx * ny * nz, 8);
  int h = 0;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        m.H.row(h++) << id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
            id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1);
  return m;
}

}  // namespace hexmag
