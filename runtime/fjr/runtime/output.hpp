#pragma once
// Writers of the result contract (docs/outputs.md): DIR/summary.json, the
// trace CSV, the exit codes and a human-readable table of members.
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/core/version.hpp"

namespace fjr {

struct SummaryInfo {
  std::string mode;  // distributed | in-process | continuous
  double h_s = 0.0;
  std::int64_t steps = 0;
  Hold hold = Hold::zoh;
  Status status = Status::ok;  // overall
  double wall_s = 0.0;
  std::string version = kVersion;
  std::string scenario;  // scenario name
  std::vector<MemberSpec> specs;
  std::vector<MemberResult> results;  // same order as specs
  std::optional<nlohmann::json> optimizer;
  // Sampled runs: the same scenario in continuous mode, as "continuous_reference".
  std::optional<nlohmann::json> continuous_reference;
  std::optional<TimingSummary> timing;  // real-time runs: "timing"
  std::string plots;  // "written", "skipped (--no-plot)", "failed: ..."; empty: key omitted
  std::optional<nlohmann::json> transport;    // distributed runs: per lane, written by the launcher
  std::optional<nlohmann::json> uncertainty;  // fjr run of a scenario with `uncertainty:`
  // What the members are ("about"); empty: said from `mode` (a sampled or a continuous run).
  std::string about;
};

const char* hold_word(Hold h);  // "zoh" | "affine"

// The summary as JSON (members[i] from specs[i] and results[i]). A member that is not ok or
// whose J is not finite gets "J": null and a "reason"; other non-finite metrics are null.
nlohmann::ordered_json summary_json(const SummaryInfo& info);  // keys in contract order
// Writes summary_json(info) to `path` (via a temporary file and a rename); throws
// std::runtime_error naming the path on failure.
void write_summary_json(const std::string& path, const SummaryInfo& info);
// Writes `text` to `path` (for DIR/scenario.resolved.yaml); throws std::runtime_error.
void write_text_file(const std::string& path, const std::string& text);

// The overall status of an episode: ok if every member is ok; otherwise a failure of the run
// (invalid_input, rejected, peer_lost, timeout, deadline_missed, in that order) before diverged.
Status overall_status(const std::vector<MemberResult>& results);

// summary.json "timing" of a real-time run.
nlohmann::ordered_json timing_json(const TimingSummary& t);
// DIR/latency.csv: "step,latency_us" (max latency over each stride of steps; empty: no command).
void write_latency_csv(const std::string& path, const TimingSummary& t);

// Trace CSV: header "t,x1,x2,x3,x4,x_d,e1,e2,e3,e4,u,u_ss", doubles as "%.17g".
class TraceCsvWriter {
 public:
  explicit TraceCsvWriter(const std::string& path);  // throws std::runtime_error
  ~TraceCsvWriter();
  TraceCsvWriter(const TraceCsvWriter&) = delete;
  TraceCsvWriter& operator=(const TraceCsvWriter&) = delete;
  void write(const TraceRow& r);
  void flush();
  void close();  // flushes; throws std::runtime_error if a write failed
  std::int64_t rows() const { return rows_; }
  const std::string& path() const { return path_; }
  static const char* header() { return "t,x1,x2,x3,x4,x_d,e1,e2,e3,e4,u,u_ss"; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::int64_t rows_ = 0;
  int err_ = 0;  // errno of the first failed write
};

// An aligned table: member, status, J, J_e, int_du2, u0, tube e1..e4 (one row per member).
void print_summary_table(std::ostream& os, const std::vector<MemberSpec>& specs,
                         const std::vector<MemberResult>& results);

struct PlotResult {
  bool ok = false;
  std::string summary;  // "written" or "failed: <program> <what happened>" (for summary.json)
};
// Runs `python3 scripts/plot_run.py DIR` from an argument vector (no shell; at most 120 s):
// states.png, errors.png, input.png, and convergence.png when DIR/history.csv exists. On failure
// (no script, no python3/matplotlib, the script failed or timed out) says why on stderr.
PlotResult write_plots(const std::string& dir);
// Writes DIR/summary.json from `info`, then (if `want`) the plots, and records the outcome in
// the summary's "plots" key (rewriting it). A plot failure never changes the run's status or
// exit code. Returns whether the plots were written.
bool plot_and_record(const std::string& dir, bool want, SummaryInfo& info);

}  // namespace fjr
