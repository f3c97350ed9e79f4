#include "sweep_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fjr/config/resolved.hpp"
#include "fjr/config/sweep.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/input_error.hpp"
#include "fjr/core/text.hpp"
#include "fjr/optimizer/evaluator.hpp"
#include "fjr/runtime/process.hpp"
#include "paper_command.hpp"
#ifdef FJR_WITH_DDS
#include "fjr/launch/sweep_launcher.hpp"
#endif

namespace fjr {
namespace fs = std::filesystem;

namespace {

struct SweepPlan {
  std::vector<SweepAxis> axes;
  std::vector<std::vector<std::string>> points;
  std::vector<Scenario> scenarios;  // one per point, validated
};

SweepPlan plan_of(const SweepArgs& a, const Scenario& base) {
  if (a.sets.empty())
    throw InputError("command line", "--set", "at least one --set KEY=V1,V2,...", "none");
  SweepPlan p;
  for (const std::string& s : a.sets) p.axes.push_back(parse_sweep_axis(s));
  p.points = sweep_points(p.axes);
  std::ifstream in(a.scenario, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  for (const auto& pt : p.points) {
    Scenario s = sweep_scenario(text.str(), a.scenario, p.axes, pt, Use::run);
    s.name = base.name;
    s.dds = base.dds;  // the lanes are the sweep's
    p.scenarios.push_back(std::move(s));
  }
  return p;
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// sweep.csv: one row per point: the axes' values, status, J, J_e, tube times, wall.
void write_csv(const fs::path& file, const SweepPlan& p, const std::vector<EpisodeOutcome>& outs) {
  std::ofstream f(file, std::ios::trunc);
  for (const auto& ax : p.axes) f << ax.key << ",";
  f << "status,J,J_e,tube_e1,tube_e2,tube_e3,tube_e4,wall_s\n";
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    for (const auto& v : p.points[i]) f << "\"" << v << "\",";
    const MemberResult& r = outs[i].members.at(0);
    f << to_string(r.status) << "," << csv_number(r.J) << "," << csv_number(r.J_e);
    for (double t : r.tube_s) f << "," << csv_number(t);
    f << "," << csv_number(outs[i].wall_s) << "\n";
  }
  if (!f.flush()) throw InputError("command line", "--out", "a writable folder", file.string());
}

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

void write_summary(const fs::path& file, const SweepArgs& a, const SweepPlan& p,
                   const std::vector<EpisodeOutcome>& outs, double wall_s, int code) {
  nlohmann::json j;
  j["command"] = "sweep";
  j["scenario"] = a.scenario;
  j["mode"] = a.in_process ? "in-process" : "distributed";
  j["lanes"] = a.lanes;
  j["axes"] = nlohmann::json::array();
  for (const auto& ax : p.axes) j["axes"].push_back({{"key", ax.key}, {"values", ax.values}});
  j["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    const MemberResult& r = outs[i].members.at(0);
    nlohmann::json pt{{"values", p.points[i]},
                      {"status", to_string(r.status)},
                      {"J", json_number(r.J)},
                      {"J_e", json_number(r.J_e)},
                      {"wall_s", outs[i].wall_s}};
    if (!r.reason.empty()) pt["reason"] = safe_text(r.reason);
    j["points"].push_back(pt);
  }
  j["wall_s"] = wall_s;
  j["exit_code"] = code;
  std::ofstream f(file, std::ios::trunc);
  f << j.dump(2) << "\n";
}

// Runs every point, in batches of `lanes`, reporting each on stderr.
std::vector<EpisodeOutcome> run_points(const SweepArgs& a, const SweepPlan& p,
                                       const Scenario& base) {
  std::vector<EpisodeSpec> eps;
  for (const auto& s : p.scenarios) eps.push_back(s.episode);
  std::vector<EpisodeOutcome> outs(eps.size());
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0;
  const auto report = [&](std::size_t i, const EpisodeOutcome& o) {
    outs[i] = o;
    ++done;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const MemberResult& r = o.members.at(0);
    std::fprintf(stderr, "fjr sweep: %zu/%zu [%s] %s J = %.10g (%.1f s elapsed, ETA %.0f s)\n",
                 done, eps.size(), point_text(p.axes, p.points[i]).c_str(), to_string(r.status),
                 r.J, el, el / static_cast<double>(done) * static_cast<double>(eps.size() - done));
  };
  if (a.in_process) {
    InProcessEvaluator ev(a.lanes);
    for (std::size_t i = 0; i < eps.size(); i += static_cast<std::size_t>(a.lanes)) {
      const std::size_t n = std::min(eps.size() - i, static_cast<std::size_t>(a.lanes));
      const auto r =
          ev.run({eps.begin() + static_cast<long>(i), eps.begin() + static_cast<long>(i + n)});
      for (std::size_t j = 0; j < n; ++j) report(i + j, r[j]);
    }
    return outs;
  }
#ifdef FJR_WITH_DDS
  run_sweep_distributed(base, eps, a.lanes, std::cerr, report);
#else
  (void)base;
  throw InputError("command line", "--in-process", "--in-process (built without DDS)", "none");
#endif
  return outs;
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, SweepArgs& a) {
  auto* c = app.add_subcommand("sweep", "run a grid of scenario values over the lanes");
  c->add_option("scenario", a.scenario, "scenario YAML file")->required();
  c->add_option("--set", a.sets, "KEY=V1,V2,...: a scenario key and its values (repeatable)")
      ->required();
  c->add_option("--lanes", a.lanes, "lanes (node processes) or threads with --in-process")
      ->check(CLI::Range(1, 64));
  c->add_flag("--in-process", a.in_process, "every point in this process");
  c->add_flag("--no-plot{false}", a.plot, "do not write sweep.png");
  c->add_option("--out", a.out, "output directory");
  return c;
}

int cmd_sweep(const SweepArgs& a) {
  const Scenario base = load_scenario(a.scenario, Use::run);
  const SweepPlan p = plan_of(a, base);
  std::error_code ec;
  fs::create_directories(fs::path(a.out) / "points", ec);
  if (ec) throw InputError("command line", "--out", "a folder that can be created", a.out);
  for (std::size_t i = 0; i < p.scenarios.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%03zu.yaml", i);
    std::ofstream(fs::path(a.out) / "points" / name) << resolved_yaml(p.scenarios[i]);
  }
  std::fprintf(stderr, "fjr sweep: %zu point(s) of %s on %d %s\n", p.points.size(),
               a.scenario.c_str(), a.lanes, a.in_process ? "thread(s)" : "lane(s)");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<EpisodeOutcome> outs = run_points(a, p, base);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int code = exit_code::ok;
  for (const auto& o : outs)
    if (code == exit_code::ok && o.members.at(0).status != Status::ok)
      code = exit_code::of(o.members.at(0).status);
  write_csv(fs::path(a.out) / "sweep.csv", p, outs);
  write_summary(fs::path(a.out) / "summary.json", a, p, outs, wall, code);
  if (a.plot) {
    const fs::path script = find_data("plot_sweep.py", "scripts/plot_sweep.py");
    const ProgramResult r = script.empty()
                                ? ProgramResult{}
                                : run_program({"python3", script.string(), "--", a.out}, 120);
    if (script.empty() || !r.ok()) std::cerr << "fjr sweep: no sweep.png (plot_sweep.py failed)\n";
  }
  std::fprintf(stderr, "fjr sweep: %zu point(s) in %.2f s; wrote %s/sweep.csv (exit code %d)\n",
               p.points.size(), wall, a.out.c_str(), code);
  return code;
}

}  // namespace fjr
