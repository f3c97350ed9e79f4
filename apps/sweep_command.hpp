#pragma once
// `fjr sweep SCENARIO --set KEY=V1,V2,... [--set KEY2=...] [--lanes N] [--in-process]
// [--out DIR]`: the grid of the axes' values, one episode per point (a point may change the
// plant, the effects or the gains, so each is an episode of its own), spread over N lanes (node
// processes over DDS, or threads with --in-process), never stopped by a failed point. Writes
// DIR/sweep.csv, DIR/summary.json, DIR/points/NNN.yaml (each point's resolved scenario) and
// DIR/sweep.png (scripts/plot_sweep.py); docs/studies.md, "fjr sweep".
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace fjr {

struct SweepArgs {
  std::string scenario;
  std::vector<std::string> sets;  // KEY=V1,V2,...
  int lanes = 1;
  bool in_process = false;
  bool plot = true;
  std::string out = "out/sweep";
};

CLI::App* add_sweep_command(CLI::App& app, SweepArgs& a);
// The exit code: 0 when every point is ok, else exit_code::of the first failed point's status
// (docs/outputs.md); InputError before anything runs for a bad flag, key or value.
int cmd_sweep(const SweepArgs& a);

}  // namespace fjr
