#pragma once
// `fjr fmu export` and `fjr fmu run` (docs/fmi.md): a scenario's controller or plant as a
// Co-Simulation FMU, and the plain masters: a controller FMU against a plant FMU, or any FMUs
// connected by --connect FMU.OUTPUT=FMU.INPUT.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace fjr {

struct FmuArgs {
  // export
  std::string scenario, role, out = "out/fmu";
  int fmi = 2;
  // run: a controller and a plant FMU (the pair master), or any FMUs with --connect
  std::vector<std::string> fmus, connect;
  std::string trace = "out/fmu/fmu_trace.csv";
  double step = 0.0, stop = 0.0;
};

// Adds `fmu` with its two subcommands; returns {export, run}.
std::pair<CLI::App*, CLI::App*> add_fmu_command(CLI::App& app, FmuArgs& a);
// Exit code 0; throws InputError for bad arguments (exit 2 in main).
int cmd_fmu_export(const FmuArgs& a);
// Exit code 0, or 4 when an FMU call fails (the FMU's message on stderr).
int cmd_fmu_run(const FmuArgs& a);

}  // namespace fjr
