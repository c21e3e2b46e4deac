// bench/untangle: the untangling and shape optimizer (untangle.h), the stage that takes most of
// `hexmag mesh`'s time.  On a hex grid of about the pipeline's size whose inner vertices are
// displaced at random (seeded), some hexes inverted, and on a TetGen mesh of a sphere pushed
// out of shape the same way: seconds (the best of three runs), L-BFGS iterations and the time per
// iteration and corner.  Prints figures; passes or fails nothing.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "hexmag/hex_topology.h"
#include "hexmag/shapes.h"
#include "hexmag/tetrahedralize.h"
#include "hexmag/untangle.h"

using namespace hexmag;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// Displace every vertex not in `held` by up to `amount` in each coordinate (seeded).
void shake(const std::vector<char>& held, double amount, unsigned seed, Eigen::MatrixX3d& V) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-amount, amount);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    for (int k = 0; k < 3; ++k) {
      const double d = u(rng);
      if (!held[v]) V(v, k) += d;
    }
}

// The best of three runs from the same start.
void run(const char* name, const CornerMesh& cm, const std::vector<char>& held, const UntangleOptions& o, const Eigen::MatrixX3d& start) {
  double s = 1e300;
  UntangleReport r;
  for (int rep = 0; rep < 3; ++rep) {
    Eigen::MatrixX3d V = start;
    const double t0 = now();
    r = untangle(cm, held, o, V);
    s = std::min(s, now() - t0);
  }
  std::printf("%-28s %8lld %8lld %7lld %6d %7lld %8.2f %10.3f\n", name, static_cast<long long>(cm.corners.rows()),
              r.inverted_before, r.inverted_after, r.outer, r.inner, s,
              1e9 * s / std::max(1.0, static_cast<double>(r.inner) * static_cast<double>(cm.corners.rows())));
}

}  // namespace

int main() {
  std::printf("%-28s %8s %8s %7s %6s %7s %8s %10s\n", "case", "corners", "inv_in", "inv_out", "outer", "lbfgs", "seconds",
              "ns/it/crn");
  {
    const int n = 22;  // 10,648 hexes
    HexMesh m = box_hexes(n, n, n);
    std::vector<char> held(m.V.rows(), 0);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v)
      for (int k = 0; k < 3; ++k) held[v] = held[v] || m.V(v, k) < 1e-12 || m.V(v, k) > 1 - 1e-12;
    const CornerMesh cm = hex_corners(m, Eigen::VectorXd::Constant(m.H.rows(), 1.0 / n));
    Eigen::MatrixX3d V = m.V;
    shake(held, 0.45 / n, 1, V);
    run("hex grid 22^3, untangle", cm, held, UntangleOptions{}, V);
    run("hex grid 22^3, shape 10x200", cm, held, shape_options(1.0 / 128, 10, 200), V);
  }
  {
    TetMesh t;
    TetParams p;
    p.max_volume_rel = 2e-6;
    if (!tetrahedralize(uv_sphere(1.0, 32), p, t).ok()) {
      std::printf("tetrahedralize failed\n");
      return 1;
    }
    std::vector<char> held(t.V.rows(), 0);
    for (Eigen::Index v = 0; v < t.V.rows(); ++v) held[v] = t.V.row(v).norm() > 1 - 1e-6;
    const CornerMesh cm = tet_corners(t);
    Eigen::MatrixX3d V = t.V;
    shake(held, 0.08, 2, V);
    run("tet sphere, untangle", cm, held, UntangleOptions{}, V);
    run("tet sphere, shape 10x200", cm, held, shape_options(1.0 / 128, 10, 200), V);
  }
  return 0;
}
