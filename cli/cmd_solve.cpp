// hexmag solve MESH --case FILE: a static linear-elastic load case on any hex mesh.
#include <cstdio>
#include <fstream>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "fem_setup.h"
#include "hexmag/fem/solve.h"
#include "hexmag/fem/stress.h"
#include "hexmag/io.h"
#include "report.h"

namespace hexmag::cli {

int cmd_solve(int argc, char** argv) {
  Args args("hexmag solve MESH --case FILE [options]",
            "Static linear elasticity on a hex mesh (.mesh .vtk .vtu) with trilinear elements.\n"
            "The case file (JSON) gives the material, supports and loads; see cases/README.md.\n"
            "Writes displacement and von Mises stress as point data with -o.");
  args.positional("MESH", "hex mesh")
      .option("case", "FILE", "load case (JSON): material, supports, loads")
      .option("output", "FILE", "write displacement and stress (.vtu or .vtk)")
      .option("json", "FILE", "write the results as JSON");
  if (!args.parse(argc, argv, 2)) return 0;
  for (const char* o : {"output", "json"}) check_output_path(args.str(o));
  if (!args.has("case")) throw UsageError("--case FILE is required (see --help)");
  const std::string path = args.pos("MESH"), case_path = args.str("case");
  auto fail = [&](const Status& s) {
    std::cerr << "hexmag solve: " << s.message() << "\n";
    return 1;
  };
  nlohmann::json cj;
  {
    std::ifstream in(case_path);
    if (!in) return fail(Status::error(case_path + ": cannot open file for reading"));
    try {
      in >> cj;
    } catch (const std::exception& e) {
      return fail(Status::error(case_path + ": not valid JSON (" + std::string(e.what()) + ")"));
    }
  }
  std::vector<StageStats> stages;
  StageStats read("read");
  HexMesh mesh;
  Status s = load_fem_mesh(path, mesh, read);
  if (!s) return fail(s);
  stages.push_back(read);
  LoadCase lc;
  try {
    s = load_case(cj, mesh, lc);
  } catch (const nlohmann::json::exception& e) {
    s = Status::error(std::string("wrong type of value (") + e.what() + ")");
  }
  if (!s) return fail(Status::error(case_path + ": " + s.message()));

  StageStats asmb("assemble"), solve("solve");
  fem::AssemblyParams ap;
  ap.quadrature = lc.quadrature;
  fem::SparseMatrix K;
  s = fem::assemble(mesh, lc.material, ap, K, nullptr, &asmb);
  if (!s) return fail(Status::error(path + ": " + s.message()));
  stages.push_back(asmb);
  fem::StaticParams sp;
  sp.solver = lc.solver;
  fem::StaticResult r;
  s = fem::solve_static(mesh, K, lc.loads, lc.supports, sp, r, &solve);
  if (!s) return fail(Status::error(path + ": " + s.message()));
  stages.push_back(solve);
  const Eigen::MatrixXd S = fem::nodal_stress(mesh, lc.material, r.u);
  const Eigen::VectorXd vm = fem::von_mises(S);

  std::printf("%s with %s: %lld hexes, %lld dofs, solver %s\n", path.c_str(), case_path.c_str(),
              static_cast<long long>(mesh.H.rows()), static_cast<long long>(K.rows()), r.solver.c_str());
  for (const auto& n : lc.notes) std::printf("  %s\n", n.c_str());
  std::printf("  max |u| per component   %.10g %.10g %.10g\n", r.max_abs_displacement[0],
              r.max_abs_displacement[1], r.max_abs_displacement[2]);
  std::printf("  strain energy           %.10g\n  max von Mises (nodal)   %.6g\n", r.strain_energy, vm.maxCoeff());
  std::printf("%s", format_stage_table(stages).c_str());

  if (args.has("output")) {
    MeshData data;
    data.point_data.push_back({"displacement", 3, std::vector<double>(r.u.data(), r.u.data() + r.u.size())});
    data.point_data.push_back({"von_mises", 1, std::vector<double>(vm.data(), vm.data() + vm.size())});
    Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> Sr = S;
    data.point_data.push_back({"stress", 6, std::vector<double>(Sr.data(), Sr.data() + Sr.size())});
    s = write_hex_mesh(args.str("output"), mesh, &data);
    if (!s) return fail(s);
  }
  if (args.has("json")) {
    nlohmann::json j{{"mesh", path},
                     {"case", case_path},
                     {"hex_count", mesh.H.rows()},
                     {"dofs", K.rows()},
                     {"solver", r.solver},
                     {"max_abs_displacement", {r.max_abs_displacement[0], r.max_abs_displacement[1], r.max_abs_displacement[2]}},
                     {"strain_energy", r.strain_energy},
                     {"max_von_mises", vm.maxCoeff()},
                     {"stages", to_json(stages)}};
    s = write_json(args.str("json"), j);
    if (!s) return fail(s);
  }
  return 0;
}

}  // namespace hexmag::cli
