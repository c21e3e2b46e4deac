#pragma once
// What hexmag modal and hexmag solve share: reading and orienting the mesh, the material and
// quadrature options, supports given as "AXIS=VALUE" or in a case file, and the JSON case format.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "args.h"
#include "hexmag/fem/assemble.h"
#include "hexmag/fem/boundary.h"
#include "hexmag/fem/material.h"
#include "hexmag/types.h"

namespace hexmag::cli {

/// Read a hex mesh, drop nodes in no cell and orient the cells; time and warnings go to stats.
Status load_fem_mesh(const std::string& path, HexMesh& mesh, StageStats& stats);

/// Declare --E --nu --rho --quad on a command.
void declare_material_options(Args& args);
fem::Material material_from(const Args& args);

/// Plane tolerance for node selection: 1e-6 of the bounding-box diagonal.
double plane_tolerance(const HexMesh& mesh);

/// "x=0" -> axis 0, value 0.  Throws UsageError on anything else.
std::pair<int, double> parse_plane(const std::string& spec);

/// A static load case read from JSON (see cases/README.md for the format).
struct LoadCase {
  fem::Material material;
  int quadrature = 10;
  std::string solver = "auto";
  fem::Dirichlet supports;
  Eigen::VectorXd loads;  ///< 3#V
  std::vector<std::string> notes;  ///< what each support and load selected
};

/// Build supports and loads for the mesh from the case JSON; errors name the entry.
Status load_case(const nlohmann::json& j, const HexMesh& mesh, LoadCase& c);

}  // namespace hexmag::cli
