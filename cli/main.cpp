// hexmag: adaptive all-hex meshing by ROI magnification, with Q1 elasticity.  One program, one
// subcommand per stage a user runs.
#include <cstring>
#include <exception>
#include <iostream>

#include "args.h"
#include "commands.h"

namespace {

struct Command {
  const char* name;
  int (*run)(int, char**);
  const char* summary;
};

const Command kCommands[] = {
    {"info", hexmag::cli::cmd_info, "read and validate a triangle surface, report its figures"},
    {"quality", hexmag::cli::cmd_quality, "quality report of a hex mesh (SJ, singularities, base complex, Hausdorff)"},
    {"segment", hexmag::cli::cmd_segment, "segment a surface by its skeleton and pick the regions of interest"},
    {"mesh", hexmag::cli::cmd_mesh, "adaptive all-hex mesh of a surface: segment, magnify, extract, map back, optimize"},
    {"magnify", hexmag::cli::cmd_magnify, "magnify the ROIs: deformed surface and the tet map between the two spaces"},
    {"modal", hexmag::cli::cmd_modal, "modal analysis of a hex mesh: eigenvalues of K and of (K, M), mode shapes"},
    {"solve", hexmag::cli::cmd_solve, "static linear elasticity on a hex mesh from a JSON load case"},
    {"adapt", hexmag::cli::cmd_adapt, "error-driven adaptive loop (mesh, solve, estimate, magnify) beside uniform refinement"},
    {"compare", hexmag::cli::cmd_compare, "uniform against adaptive mesh at the same hex count: quality and FEM against a fine reference"},
    {"polycube", hexmag::cli::cmd_polycube, "polycube labelling of a surface (the polycube extractor's first step)"},
    {"shape", hexmag::cli::cmd_shape, "write a generated surface (plate with a hole, L-bracket, notched beam, ...)"},
};

void usage(std::ostream& out) {
  out << "usage: hexmag COMMAND [arguments] [options]\n\ncommands:\n";
  for (const auto& c : kCommands) {
    out << "  " << c.name;
    for (size_t i = std::strlen(c.name); i < 10; ++i) out << ' ';
    out << c.summary << "\n";
  }
  out << "\n'hexmag COMMAND --help' describes a command.\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    usage(std::cerr);
    return 2;
  }
  const std::string cmd = argv[1];
  if (cmd == "-h" || cmd == "--help" || cmd == "help") {
    usage(std::cout);
    return 0;
  }
  if (cmd == "--version") {
    std::cout << "hexmag 0.1\n";
    return 0;
  }
  for (const auto& c : kCommands) {
    if (cmd != c.name) continue;
    try {
      return c.run(argc, argv);
    } catch (const hexmag::cli::UsageError& e) {
      std::cerr << "hexmag " << cmd << ": " << e.what() << "\n";
      return 2;
    } catch (const std::bad_alloc&) {
      std::cerr << "hexmag " << cmd << ": out of memory\n";
      return 1;
    } catch (const std::exception& e) {
      std::cerr << "hexmag " << cmd << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "hexmag: unknown command '" << cmd << "'\n";
  usage(std::cerr);
  return 2;
}
