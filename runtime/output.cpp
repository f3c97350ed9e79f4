// Writers of the result contract: summary.json, the trace CSV, exit codes, the summary table.
#include "fjr/runtime/output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "fjr/core/text.hpp"
#include "fjr/runtime/process.hpp"

namespace fjr {

namespace {

using Json = nlohmann::ordered_json;

Json number_or_null(double v) {
  return std::isfinite(v) ? Json(v) : Json(nullptr);
}

Json per_error(const Vec4& v) {
  return {{"e1", number_or_null(v[0])},
          {"e2", number_or_null(v[1])},
          {"e3", number_or_null(v[2])},
          {"e4", number_or_null(v[3])}};
}

Json plant_json(const PlantParams& p) {
  return {{"k", p.k}, {"Mgl", p.Mgl}, {"Jm", p.Jm}, {"I", p.I}, {"gravity_sign", p.gravity_sign}};
}

// A summary section: its "about" first, then the keys of body in their order.
Json with_about(const char* about, const Json& body) {
  Json j = {{"about", about}};
  for (const auto& [k, v] : body.items()) j[k] = v;
  return j;
}

std::string errno_text() {
  return std::strerror(errno);
}

// The bound of one string of summary.json (a reason naming several peers, a long path).
constexpr std::size_t kMaxSummaryTextBytes = 4096;

// Every string value in j as safe text: the summary never depends on what a peer or a path put
// into it (a byte that is not UTF-8 made nlohmann::json's dump() throw). The keys are fjr's own.
void make_safe(Json& j) {
  if (j.is_string())
    j = safe_text(j.get_ref<const std::string&>(), kMaxSummaryTextBytes);
  else if (j.is_structured())
    for (auto& e : j) make_safe(e);
}

}  // namespace

const char* hold_word(Hold h) {
  return h == Hold::affine ? "affine" : "zoh";
}

Json summary_json(const SummaryInfo& info) {
  // The top level describes the members' runs (docs/summary.schema.json): a continuous run has
  // no hold, and its h_s and steps are the trace's output grid.
  const bool continuous = info.mode == "continuous";
  char h_text[64];
  std::snprintf(h_text, sizeof h_text, "%g ms", info.h_s * 1e3);
  const std::string about =
      !info.about.empty() ? info.about
      : continuous        ? std::string(
                                "members: the law inside CVODE (adaptive steps); h_s and steps: the "
                                       "trace's output grid (h = ") +
                         h_text + ")"
                   : "members: the sampled loop, " + std::string(hold_word(info.hold)) +
                         " hold at the communication step h_s = " + h_text + ", " +
                         std::to_string(info.steps) + " steps";
  Json j;
  j["about"] = about;
  j["mode"] = info.mode;
  j["h_s"] = info.h_s;
  j["steps"] = info.steps;
  j["T_s"] = static_cast<double>(info.steps) * info.h_s;
  j["hold"] = continuous ? "none" : hold_word(info.hold);
  j["status"] = to_string(info.status);
  j["wall_s"] = info.wall_s;
  j["version"] = info.version;
  j["scenario"] = info.scenario;

  Json members = Json::array();
  const std::size_t n = std::max(info.specs.size(), info.results.size());
  for (std::size_t i = 0; i < n; ++i) {
    Json m;
    m["member"] = i;
    if (i < info.specs.size()) {
      const MemberSpec& s = info.specs[i];
      m["gains"] = s.gains;
      m["seed"] = s.seed;
      if (s.plant) m["plant"] = plant_json(*s.plant);
      if (s.model) m["model"] = plant_json(*s.model);
    }
    if (i >= info.results.size()) {
      // No result came back for this member (the episode failed as a whole).
      const Status st = info.status == Status::ok ? Status::invalid_input : info.status;
      m["status"] = to_string(st);
      m["J"] = nullptr;
      m["reason"] = "no result for this member";
      members.push_back(std::move(m));
      continue;
    }
    const MemberResult& r = info.results[i];
    const bool ok = r.status == Status::ok;
    m["status"] = to_string(r.status);
    if (ok && std::isfinite(r.J)) {
      m["J"] = r.J;
      m["J_e"] = number_or_null(r.J_e);
      m["int_du2"] = number_or_null(r.int_du2);
    } else {
      m["J"] = nullptr;
      m["J_e"] = nullptr;
      m["int_du2"] = nullptr;
      std::string reason = r.reason;
      if (reason.empty()) reason = ok ? "J is not finite" : to_string(r.status);
      m["reason"] = reason;
    }
    m["u0"] = number_or_null(r.u0);
    m["tube_s"] = per_error(r.tube_s);
    m["max_e_after"] = per_error(r.max_e_after);
    if (r.diverged_step >= 0) m["diverged_step"] = r.diverged_step;
    members.push_back(std::move(m));
  }
  j["members"] = std::move(members);
  if (info.optimizer) j["optimizer"] = Json(*info.optimizer);
  if (info.continuous_reference) j["continuous_reference"] = Json(*info.continuous_reference);
  if (info.timing) j["timing"] = timing_json(*info.timing);
  if (!info.plots.empty()) j["plots"] = info.plots;
  if (info.transport)
    j["transport"] = with_about(
        "how the distributed run travelled: per lane its hosts, transports, timings "
        "(_s seconds, _us microseconds) and per node its DDS counters",
        Json(*info.transport));
  if (info.uncertainty)
    j["uncertainty"] = with_about(
        "the gains on the sampled plants of `uncertainty:`: distributions of J and of the tube "
        "times (s) over the members",
        Json(*info.uncertainty));
  make_safe(j);
  return j;
}

namespace {
Json scheduling_json(const SchedulingReport& r) {
  Json j;
  j["requested"] = r.requested;
  j["policy_requested"] = to_string(r.policy_requested);
  j["priority_requested"] = r.priority_requested;
  j["policy"] = to_string(r.policy);
  j["priority"] = r.priority;
  j["cpus"] = r.cpus;
  j["lock_memory_requested"] = r.lock_requested;
  j["memory_locked"] = r.memory_locked;
  j["granted"] = r.granted();
  j["warning"] = r.warning.empty() ? Json(nullptr) : Json(r.warning);
  return j;
}
}  // namespace

Json timing_json(const TimingSummary& t) {
  auto us = [](std::int64_t ns) { return static_cast<double>(ns) * 1e-3; };
  Json j;
  j["about"] =
      "real-time pacing of the sampled loop: rates, deadlines and latencies (_us microseconds)";
  j["pacing"] = t.realtime ? "realtime" : "lockstep";
  j["rtf_requested"] = t.rtf_requested;
  j["rtf_achieved"] = t.rtf_achieved;
  j["period_us"] = us(t.period_ns);
  j["deadline_us"] = us(t.deadline_ns);
  j["watchdog_us"] = us(t.watchdog_ns);
  j["on_miss"] = to_string(t.on_miss);
  j["steps"] = t.steps;
  j["wall_s"] = static_cast<double>(t.wall_ns) * 1e-9;
  j["latency_us"] = {{"median", us(t.latency_median_ns)},
                     {"p99", us(t.latency_p99_ns)},
                     {"p99.9", us(t.latency_p999_ns)},
                     {"max", us(t.latency_max_ns)}};
  j["misses"] = t.misses;
  j["miss_rate"] = t.steps > 0 ? static_cast<double>(t.misses) / static_cast<double>(t.steps) : 0.0;
  j["miss_steps"] = t.miss_steps;
  Json late = Json::array();
  for (auto l : t.miss_lateness_ns) late.push_back(l >= 0 ? Json(us(l)) : Json(nullptr));
  j["miss_lateness_us"] = std::move(late);
  Json hist = Json::array();
  for (std::size_t b = 0; b < t.lateness_hist.size(); ++b) {
    Json bin;
    bin["below_us"] = b < kLatenessEdgesUs.size() ? Json(kLatenessEdgesUs[b]) : Json(nullptr);
    bin["count"] = t.lateness_hist[b];
    hist.push_back(std::move(bin));
  }
  j["lateness_histogram"] = std::move(hist);
  j["held_steps"] = t.held_steps;
  j["spin_us"] = us(t.spin_ns);
  j["wake_late_us"] = {
      {"median", us(t.wake_median_ns)}, {"p99", us(t.wake_p99_ns)}, {"max", us(t.wake_max_ns)}};
  j["scheduling"] = scheduling_json(t.scheduling);
  j["controller_scheduling"] = scheduling_json(t.controller_scheduling);
  j["watchdog"] = {
      {"fired", t.watchdog_fired}, {"step", t.watchdog_step}, {"safe_torque", t.safe_torque}};
  j["lockstep_identical"] = t.lockstep_identical();
  j["note"] = t.lockstep_identical()
                  ? "no deadline missed: the same commands as a lock-step run"
                  : "commands were held or replaced: the result is not lock-step-identical";
  return j;
}

void write_latency_csv(const std::string& path, const TimingSummary& t) {
  std::ostringstream o;
  o << "step,latency_us\n";
  for (std::size_t i = 0; i < t.latency_series_ns.size(); ++i) {
    o << static_cast<std::int64_t>(i) * t.series_stride << ",";
    if (t.latency_series_ns[i] >= 0) o << static_cast<double>(t.latency_series_ns[i]) * 1e-3;
    o << "\n";
  }
  write_text_file(path, o.str());
}

void write_text_file(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot write: " + errno_text());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed: " + errno_text());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error(path + ": cannot write: " + ec.message());
  }
}

void write_summary_json(const std::string& path, const SummaryInfo& info) {
  // summary_json() made every string safe; the replacing error handler is the last line of
  // defence, so that no text can stop the summary from being written.
  write_text_file(path,
                  summary_json(info).dump(2, ' ', false, Json::error_handler_t::replace) + "\n");
}

Status overall_status(const std::vector<MemberResult>& results) {
  const Status order[] = {Status::invalid_input, Status::rejected,        Status::peer_lost,
                          Status::timeout,       Status::deadline_missed, Status::diverged};
  for (Status s : order)
    for (const MemberResult& r : results)
      if (r.status == s) return s;
  return Status::ok;
}

// ---------------------------------------------------------------------------------------------

TraceCsvWriter::TraceCsvWriter(const std::string& path) : path_(path) {
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw std::runtime_error(path + ": cannot write the trace: " + errno_text());
  std::fprintf(f_, "%s\n", header());
}

TraceCsvWriter::~TraceCsvWriter() {
  if (f_) std::fclose(f_);
}

void TraceCsvWriter::write(const TraceRow& r) {
  if (!f_) throw std::runtime_error(path_ + ": the trace is closed");
  if (std::fprintf(f_, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                   r.t, r.x[0], r.x[1], r.x[2], r.x[3], r.xd, r.e[0], r.e[1], r.e[2], r.e[3], r.u,
                   r.uss) < 0 &&
      err_ == 0)
    err_ = errno;  // the first failure (a full disk: ENOSPC)
  ++rows_;
}

void TraceCsvWriter::flush() {
  if (f_) std::fflush(f_);
}

void TraceCsvWriter::close() {
  if (!f_) return;
  const bool bad = std::ferror(f_) != 0;
  const bool closed_ok = std::fclose(f_) == 0;
  if (!closed_ok && err_ == 0) err_ = errno;
  f_ = nullptr;
  if (bad || !closed_ok)
    throw std::runtime_error(path_ + ": writing the trace failed: " +
                             (err_ != 0 ? std::strerror(err_) : "unknown error"));
}

// ---------------------------------------------------------------------------------------------

void print_summary_table(std::ostream& os, const std::vector<MemberSpec>& specs,
                         const std::vector<MemberResult>& results) {
  (void)specs;  // the gains are in summary.json; the table stays narrow
  struct Col {
    const char* title;
    int width;
  };
  const Col cols[] = {{"member", 6},   {"status", 13}, {"J", 16},      {"J_e", 13},
                      {"int_du2", 13}, {"u0", 13},     {"tube_e1", 9}, {"tube_e2", 9},
                      {"tube_e3", 9},  {"tube_e4", 9}};
  auto cell = [](double v, int prec) {
    if (!std::isfinite(v)) return std::string("-");
    std::ostringstream s;
    s << std::setprecision(prec) << v;
    return s.str();
  };
  const auto saved_flags = os.flags();
  std::string rule;
  for (std::size_t c = 0; c < std::size(cols); ++c) {
    if (c) {
      os << "  ";
      rule += "  ";
    }
    os << std::right << std::setw(cols[c].width) << cols[c].title;
    rule += std::string(static_cast<std::size_t>(cols[c].width), '-');
  }
  os << '\n' << rule << '\n';
  for (std::size_t i = 0; i < results.size(); ++i) {
    const MemberResult& r = results[i];
    const bool ok = r.status == Status::ok;
    const std::string row[] = {
        std::to_string(i),         to_string(r.status),           ok ? cell(r.J, 12) : "-",
        ok ? cell(r.J_e, 8) : "-", ok ? cell(r.int_du2, 8) : "-", cell(r.u0, 8),
        cell(r.tube_s[0], 4),      cell(r.tube_s[1], 4),          cell(r.tube_s[2], 4),
        cell(r.tube_s[3], 4)};
    for (std::size_t c = 0; c < std::size(cols); ++c)
      os << (c ? "  " : "") << std::right << std::setw(cols[c].width) << row[c];
    os << '\n';
    if (!ok && !r.reason.empty()) os << "       reason: " << safe_text(r.reason) << '\n';
  }
  os.flags(saved_flags);
}

namespace fs = std::filesystem;

// The plot script: installed beside the binary's share/ folder, or in the source tree.
std::string plot_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (const fs::path& p : {exe.parent_path() / "../share/fjr/plot_run.py",
                            fs::path(FJR_SOURCE_ROOT) / "scripts/plot_run.py"})
    if (fs::exists(p, ec)) return p.string();
  return {};
}

PlotResult write_plots(const std::string& dir) {
  const std::string script = plot_script();
  PlotResult r;
  if (script.empty()) {
    r.summary = "failed: plot script plot_run.py not found";
  } else {
    // An argument vector, no shell: `dir` reaches the script exactly as given.
    // "--": a folder named like an option ("-h") is still the folder.
    const ProgramResult p = run_program({"python3", script, "--", dir}, 120.0);
    if (p.ok() && fs::exists(fs::path(dir) / "states.png")) {
      r.ok = true;
      r.summary = "written";
      return r;
    }
    r.summary = "failed: python3 " + script + " " + (p.ok() ? "wrote no PNG" : p.describe());
  }
  std::cerr << "fjr: plotting " << r.summary << "; no PNG written\n";
  return r;
}

bool plot_and_record(const std::string& dir, bool want, SummaryInfo& info) {
  const std::string summary = (fs::path(dir) / "summary.json").string();
  if (!want) {
    info.plots = "skipped (--no-plot)";
    write_summary_json(summary, info);
    return false;
  }
  write_summary_json(summary, info);  // the plot script reads it for the titles
  const PlotResult p = write_plots(dir);
  info.plots = p.summary;
  write_summary_json(summary, info);
  return p.ok;
}

}  // namespace fjr
