#pragma once
// `fjr paper --out DIR`: runs what the paper shows (continuous R = 10 and R = 0.1, the
// disturbance case, the sampled loop in process and over DDS, the optimum from the paper's
// gains), each as a child `fjr` in DIR/<case>/, then writes DIR/report.md and DIR/report.html
// with the paper's Figs. 2-11 redrawn (scripts/paper_report.py).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <optional>
#include <string>

namespace fjr {

// The default output folder of every command: out/<command> (out/run, out/optimize,
// out/paper), relative to the working directory (docs/outputs.md).
inline std::string default_out(const std::string& command) {
  return "out/" + command;
}

// share/fjr/<installed> beside the binary, else the source tree's <source>; empty when neither.
std::filesystem::path find_data(const std::string& installed, const std::string& source);

struct PaperArgs {
  std::string out = default_out("paper");
  std::string scenarios;      // folder with paper_r10.yaml & co.; empty: installed or source tree
  std::optional<int> domain;  // DDS domain of the distributed case
  bool distributed = true;    // --no-distributed: skip the DDS case
};

CLI::App* add_paper_command(CLI::App& app, PaperArgs& a);
// Returns the exit code: 0 when every case and the report succeeded, else the first failing
// case's code (its name and log file on stderr). Throws InputError for bad arguments.
int cmd_paper(const PaperArgs& a);

}  // namespace fjr
