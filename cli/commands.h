#pragma once
// One function per subcommand; each returns the process exit code (0 ok, 1 bad input or failed
// stage, 2 usage error is thrown as UsageError).
namespace hexmag::cli {
int cmd_info(int argc, char** argv);
int cmd_quality(int argc, char** argv);
int cmd_modal(int argc, char** argv);
int cmd_segment(int argc, char** argv);
int cmd_solve(int argc, char** argv);
int cmd_magnify(int argc, char** argv);
int cmd_mesh(int argc, char** argv);
int cmd_shape(int argc, char** argv);
int cmd_adapt(int argc, char** argv);
int cmd_compare(int argc, char** argv);
int cmd_polycube(int argc, char** argv);
}  // namespace hexmag::cli
