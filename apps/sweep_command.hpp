#pragma once
// `fjr sweep SCENARIO --vary KEY=V1,V2,... [--vary KEY2=...] [--zip] [--gains G | best-of:DIR]
// [--optimize] [--lanes N] [--in-process] [--out DIR | --resume DIR]`: the grid (or, with --zip,
// the paired lists) of the axes' values, one episode per point (a point may change the plant, the
// effects or the gains, so each is an episode of its own), spread over N lanes (node processes
// over DDS, or threads with --in-process), never stopped by a failed point. With --optimize each
// point is first an optimisation (`fjr optimize` of the point, into DIR/points/NNN/), and its row
// is the run at the gains it found. Writes DIR/sweep.csv, DIR/summary.json, DIR/plan.json,
// DIR/points/NNN.yaml (each point's resolved scenario), DIR/points/NNN.json (each point's
// result, as it ends: what --resume keeps) and DIR/sweep.png (scripts/plot_sweep.py);
// docs/studies.md, "fjr sweep".
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace fjr {

struct SweepArgs {
  std::string scenario;
  std::vector<std::string> vary;  // KEY=V1,V2,...
  bool zip = false;               // point i: the i-th value of every axis
  std::string gains;              // every point's gains: a,b,c,d or best-of:DIR
  bool optimize = false;          // each point tuned first (fjr optimize), its row at those gains
  int lanes = 1;
  bool in_process = false;
  bool plot = true;
  std::string out = "out/sweep";
  std::string resume;  // the folder of an interrupted sweep: its finished points are kept
};

CLI::App* add_sweep_command(CLI::App& app, SweepArgs& a);
// The exit code: 0 when every point is ok, else exit_code::of the first failed point's status
// (docs/outputs.md); 130 / 143 when interrupted (the finished points stay for --resume);
// InputError before anything runs for a bad flag, key or value.
int cmd_sweep(const SweepArgs& a);

}  // namespace fjr
