// bench/fem: assembly of K and M (10^3 Gauss points per hex), a static solve and a six-mode
// (K, M) solve on boxes and on published organic meshes.  Prints figures; passes or fails nothing.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "hexmag/fem/assemble.h"
#include "hexmag/fem/boundary.h"
#include "hexmag/fem/solve.h"
#include "hexmag/hex_topology.h"
#include "hexmag/io.h"

using namespace hexmag;
using namespace hexmag::fem;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double peak_mib() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

void run(const std::string& name, HexMesh mesh, bool eigs) {
  remove_unreferenced_vertices(mesh);
  if (!orient_cells(mesh).ok()) {
    std::printf("%-22s tangled mesh, skipped\n", name.c_str());
    return;
  }
  Material mat;
  AssemblyParams ap;
  SparseMatrix K, M;
  double t = now();
  if (!assemble(mesh, mat, ap, K, &M).ok()) return;
  const double ta = now() - t;
  // Static: clamp the 3% of nodes with the lowest x; pull the 3% with the highest x down with a
  // total force of 1.
  std::vector<int> order(mesh.V.rows());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return mesh.V(a, 0) < mesh.V(b, 0); });
  const size_t k = std::max<size_t>(4, order.size() * 3 / 100);
  Dirichlet bc;
  bc.fix(std::vector<int>(order.begin(), order.begin() + k));
  Eigen::VectorXd f = Eigen::VectorXd::Zero(K.rows());
  for (size_t i = order.size() - k; i < order.size(); ++i) f[3 * order[i] + 2] = -1.0 / k;
  t = now();
  StaticResult sr;
  const bool sok = solve_static(mesh, K, f, bc, StaticParams{}, sr).ok();
  const double ts = now() - t;
  double te = -1, l1 = 0;
  if (eigs) {
    t = now();
    ModalParams mp;
    ModalResult r;
    if (generalized_eigenvalues(K, M, Dirichlet{}, mp, r).ok()) l1 = r.eigenvalues[0];
    te = now() - t;
  }
  std::printf("%-22s %8lld hex %9lld dof  assemble %7.2f s (%8.0f hex/s)  static %7.2f s%s  6 modes %7.2f s (l1 %.6g)  peak %6.0f MiB\n",
              name.c_str(), static_cast<long long>(mesh.H.rows()), static_cast<long long>(K.rows()), ta,
              mesh.H.rows() / ta, ts, sok ? "" : " (failed)", te, l1, peak_mib());
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string shared = argc > 1 ? argv[1] : "../shared";
  std::printf("bench/fem: K and M with 10^3 Gauss points per hex, CHOLMOD static solve, 6-mode (K, M) shift-invert\n");
  run("box 20^3", box_hexes(20, 20, 20), true);
  for (const char* f : {"l1_kitty.mesh", "fang_knot.vtk"}) {
    HexMesh m;
    if (read_hex_mesh(shared + "/reference/peer_meshes/" + f, m).ok()) run(f, m, true);
  }
  run("box 40^3", box_hexes(40, 40, 40), true);
  return 0;
}
