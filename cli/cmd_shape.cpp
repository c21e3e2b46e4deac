// hexmag shape NAME -o FILE: the generated shapes that case files name, written as a surface.
#include <cstdio>
#include <iostream>

#include "args.h"
#include "commands.h"
#include "hexmag/io.h"
#include "hexmag/shapes.h"

namespace hexmag::cli {

int cmd_shape(int argc, char** argv) {
  Args args("hexmag shape NAME -o FILE [--set KEY=VALUE ...]",
            "Write a generated closed surface: plate_with_hole (the symmetric quarter of a thick\n"
            "plate with a hole: W a t spacing), l_bracket (arm width t spacing), notched_beam\n"
            "(L H T d w spacing) or sphere_with_cylinder (R r L segments).  --set changes a\n"
            "parameter; the defaults are printed.");
  args.positional("NAME", "shape name")
      .option("output", "FILE", "surface (.off .ply .obj .stl)", "shape.off")
      .option("set", "KEY=VALUE", "a shape parameter (repeatable)");
  if (!args.parse(argc, argv, 2)) return 0;
  check_output_path(args.str("output"));
  std::map<std::string, double> params;
  for (const auto& kv : args.all("set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw UsageError("--set " + kv + ": expected KEY=VALUE");
    char* end = nullptr;
    const std::string val = kv.substr(eq + 1);
    const double v = std::strtod(val.c_str(), &end);
    if (val.empty() || *end != '\0') throw UsageError("--set " + kv + ": '" + val + "' is not a number");
    params[kv.substr(0, eq)] = v;
  }
  TriMesh s;
  Status st = make_shape(args.pos("NAME"), params, s);
  if (st) st = write_surface(args.str("output"), s);
  if (!st) {
    std::cerr << "hexmag shape: " << st.message() << "\n";
    return 1;
  }
  std::map<std::string, double> used = shape_defaults(args.pos("NAME"));
  for (const auto& [k, v] : params) used[k] = v;
  std::printf("%s: %s, %lld vertices, %lld triangles;", args.str("output").c_str(), args.pos("NAME").c_str(),
              static_cast<long long>(s.V.rows()), static_cast<long long>(s.F.rows()));
  for (const auto& [k, v] : used) std::printf(" %s=%g", k.c_str(), v);
  std::printf("\n");
  return 0;
}

}  // namespace hexmag::cli
