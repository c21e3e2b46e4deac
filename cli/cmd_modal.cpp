// hexmag modal MESH: modal analysis of any hex mesh (Q1 elasticity): the smallest non-rigid
// eigenvalues of K (the paper's measure) and the lowest eigenpairs of K x = lambda M x.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "fem_setup.h"
#include "hexmag/fem/solve.h"
#include "hexmag/io.h"
#include "report.h"

namespace hexmag::cli {

int cmd_modal(int argc, char** argv) {
  Args args("hexmag modal MESH [options]",
            "Modal analysis of a hex mesh (.mesh .vtk .vtu) with trilinear elements: the smallest\n"
            "non-rigid eigenvalues of the stiffness K (free body: the 6 rigid modes dropped) and\n"
            "the lowest eigenvalues, frequencies and mode shapes of K x = lambda M x (consistent\n"
            "mass).  With --fix the named planes are clamped and no rigid mode exists.");
  args.positional("MESH", "hex mesh");
  declare_material_options(args);
  args.option("modes", "K", "eigenpairs to compute", "6")
      .option("fix", "AXIS=VALUE", "clamp the nodes on a plane, e.g. x=0 (repeatable)")
      .option("output", "FILE", "write the mode shapes as point data (.vtu or .vtk)")
      .option("json", "FILE", "write eigenvalues and frequencies as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "json"}) check_output_path(args.str(o));
  const fem::Material mat = material_from(args);
  fem::AssemblyParams ap;
  ap.quadrature = static_cast<int>(args.integer("quad", 1, 64));
  fem::ModalParams mp;
  mp.modes = static_cast<int>(args.integer("modes", 1, 500));
  std::vector<std::pair<int, double>> planes;
  for (const auto& f : args.all("fix")) planes.push_back(parse_plane(f));

  const std::string path = args.pos("MESH");
  std::vector<StageStats> stages;
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag modal: " << s.message() << "\n";
    return 1;
  };
  StageStats read("read");
  HexMesh mesh;
  Status s = load_fem_mesh(path, mesh, read);
  if (!s) return fail(s);
  stages.push_back(read);

  fem::Dirichlet bc;
  for (auto [axis, value] : planes) {
    const auto nodes = fem::nodes_on_plane(mesh, axis, value, plane_tolerance(mesh));
    if (nodes.empty())
      return fail(Status::error(path + ": --fix " + std::string(1, 'x' + axis) + "=" + std::to_string(value) + " selects no nodes"));
    bc.fix(nodes);
  }
  StageStats asmb("assemble");
  fem::SparseMatrix K, M;
  s = fem::assemble(mesh, mat, ap, K, &M, &asmb);
  if (!s) return fail(Status::error(path + ": " + s.message()));
  stages.push_back(asmb);

  std::fprintf(stderr, "hexmag modal: %lld hexes, %lld dofs; solving eigenproblems...\n",
               static_cast<long long>(mesh.H.rows()), static_cast<long long>(K.rows()));
  StageStats ks("eigs K"), gs("eigs K,M");
  fem::ModalResult kr, gr;
  s = fem::stiffness_eigenvalues(K, bc, mp, kr, &ks);
  if (!s) return fail(Status::error(path + ": " + s.message()));
  stages.push_back(ks);
  s = fem::generalized_eigenvalues(K, M, bc, mp, gr, &gs);
  if (!s) return fail(Status::error(path + ": " + s.message()));
  stages.push_back(gs);

  std::vector<double> kev(kr.eigenvalues.data(), kr.eigenvalues.data() + kr.eigenvalues.size());
  std::vector<double> gev(gr.eigenvalues.data(), gr.eigenvalues.data() + gr.eigenvalues.size());
  std::vector<double> hz;
  const double two_pi = 2 * std::acos(-1.0);
  for (double l : gev) hz.push_back(std::sqrt(std::max(0.0, l)) / two_pi);

  std::printf("%s: %lld hexes, %lld dofs, %s body, E %g nu %g rho %g, %d^3 Gauss points\n", path.c_str(),
              static_cast<long long>(mesh.H.rows()), static_cast<long long>(K.rows()),
              bc.dofs.empty() ? "free" : "clamped", mat.E, mat.nu, mat.rho, ap.quadrature);
  std::printf("  mode   eig(K)            eig(K,M)          frequency [Hz]\n");
  for (size_t i = 0; i < gev.size(); ++i)
    std::printf("  %4zu   %-16.10g  %-16.10g  %-14.8g\n", i + 1, i < kev.size() ? kev[i] : NAN, gev[i], hz[i]);
  std::printf("%s", format_stage_table(stages).c_str());

  if (args.has("output")) {
    MeshData data;
    for (Eigen::Index k = 0; k < gr.vectors.cols(); ++k)
      data.point_data.push_back({"mode_" + std::to_string(k + 1), 3,
                                 std::vector<double>(gr.vectors.col(k).data(), gr.vectors.col(k).data() + gr.vectors.rows())});
    s = write_hex_mesh(args.str("output"), mesh, &data);
    if (!s) return fail(s);
  }
  if (args.has("json")) {
    nlohmann::json j{{"mesh", path},
                     {"hex_count", mesh.H.rows()},
                     {"dofs", K.rows()},
                     {"free_body", bc.dofs.empty()},
                     {"material", {{"E", mat.E}, {"nu", mat.nu}, {"rho", mat.rho}}},
                     {"quadrature", ap.quadrature},
                     {"stiffness_eigenvalues", kev},
                     {"eigenvalues", gev},
                     {"frequencies_hz", hz},
                     {"stages", to_json(stages)}};
    s = write_json(args.str("json"), j);
    if (!s) return fail(s);
  }
  return 0;
}

}  // namespace hexmag::cli
