#include "sweep_command.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "fjr/config/overrides.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/config/sweep.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/input_error.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/core/text.hpp"
#include "fjr/fmi/fmu_plant.hpp"
#include "fjr/optimizer/evaluator.hpp"
#include "fjr/optimizer/optimize_job.hpp"
#include "fjr/runtime/process.hpp"
#include "paper_command.hpp"
#ifdef FJR_WITH_DDS
#include "fjr/launch/optimize_launcher.hpp"
#include "fjr/launch/sweep_launcher.hpp"
#endif

namespace fjr {
namespace fs = std::filesystem;

namespace {

struct SweepPlan {
  std::vector<SweepAxis> axes;
  std::vector<std::vector<std::string>> points;
  std::vector<Scenario> scenarios;  // one per point, validated (for --optimize: its start)
};

// What --optimize found for a point (its row is the run at these gains).
struct Tuned {
  Gains gains{};
  long evaluations = 0;
};

// One point's row: the run's outcome, and the tuning when --optimize.
struct PointResult {
  EpisodeOutcome out;
  std::optional<Tuned> tuned;
};

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string point_name(std::size_t i, const char* ext) {
  char name[32];
  std::snprintf(name, sizeof name, "%03zu%s", i, ext);
  return name;
}

SweepPlan plan_of(const SweepArgs& a, const Scenario& base) {
  if (a.vary.empty())
    throw InputError("command line", "--vary", "at least one --vary KEY=V1,V2,...", "none");
  if (base.plant_fmu.enabled() && !a.in_process)
    throw InputError("command line", "--in-process",
                     "--in-process with plant: {fmu: ...} (fjr sweep runs an FMU plant in this "
                     "process; its lanes' plant is built in)");
  SweepPlan p;
  for (const std::string& s : a.vary) p.axes.push_back(parse_sweep_axis(s));
  p.points = sweep_points(p.axes, a.zip);
  const std::string text = file_text(a.scenario);
  const Use use = a.optimize ? Use::optimize : Use::run;
  Overrides o;
  if (!a.gains.empty()) o.gains = parse_gains(a.gains);
  for (const auto& pt : p.points) {
    Scenario s = sweep_scenario(text, a.scenario, p.axes, pt, use);
    s.name = base.name;
    s.dds = base.dds;  // the lanes are the sweep's
    s.dds.lanes = a.lanes;
    apply_overrides(s, o, use);
    p.scenarios.push_back(std::move(s));
  }
  return p;
}

// plan.json: what makes two sweeps the same sweep (--resume compares it, and every point's
// resolved scenario).
nlohmann::json plan_json(const SweepArgs& a) {
  return {{"scenario", a.scenario},
          {"vary", a.vary},
          {"zip", a.zip},
          {"gains", a.gains},
          {"optimize", a.optimize}};
}

// Writes the plan and every point's scenario, or (--resume) checks them against the folder's.
void prepare_dir(const SweepArgs& a, const SweepPlan& p, const fs::path& dir) {
  const fs::path pts = dir / "points";
  if (!a.resume.empty()) {
    std::ifstream in(dir / "plan.json");
    nlohmann::json old;
    try {
      old = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
      throw InputError("command line", "--resume", "the folder of an earlier fjr sweep",
                       (dir / "plan.json").string() + ": missing or not JSON");
    }
    const nlohmann::json now = plan_json(a);
    for (const auto& [k, v] : now.items())
      if (!old.contains(k) || old[k] != v)
        throw InputError(
            "command line", "--resume",
            "the same sweep (" + k + " was " + (old.contains(k) ? old[k].dump() : "-") + ")",
            v.dump());
    for (std::size_t i = 0; i < p.scenarios.size(); ++i)
      if (file_text((pts / point_name(i, ".yaml")).string()) != resolved_yaml(p.scenarios[i]))
        throw InputError("command line", "--resume", "the same sweep",
                         "point " + point_name(i, "") + " (" + point_text(p.axes, p.points[i]) +
                             ") resolves differently now");
    return;
  }
  std::error_code ec;
  fs::remove_all(pts, ec);  // an earlier sweep's points (their tunings too) are not this one's
  fs::create_directories(pts, ec);
  if (ec) throw InputError("command line", "--out", "a folder that can be created", a.out);
  for (std::size_t i = 0; i < p.scenarios.size(); ++i)
    std::ofstream(pts / point_name(i, ".yaml")) << resolved_yaml(p.scenarios[i]);
  std::ofstream(dir / "plan.json") << plan_json(a).dump(2) << "\n";
}

std::string csv_double(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

nlohmann::json json_number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
double number_of(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::nan("");
}

Status status_named(const std::string& s) {
  for (Status st : {Status::ok, Status::diverged, Status::timeout, Status::peer_lost,
                    Status::rejected, Status::invalid_input, Status::deadline_missed})
    if (s == to_string(st)) return st;
  return Status::invalid_input;
}

// points/NNN.json: the point's row, written as the point ends (doubles exactly: %.17g in JSON).
nlohmann::json point_json(const SweepPlan& p, std::size_t i, const PointResult& r) {
  const MemberResult& m = r.out.members.at(0);
  nlohmann::json j{
      {"values", p.points[i]},     {"status", to_string(m.status)},     {"J", json_number(m.J)},
      {"J_e", json_number(m.J_e)}, {"tube_s", nlohmann::json::array()}, {"wall_s", r.out.wall_s}};
  for (double t : m.tube_s) j["tube_s"].push_back(json_number(t));
  if (!m.reason.empty()) j["reason"] = safe_text(m.reason);
  const Gains& g = r.tuned ? r.tuned->gains : p.scenarios[i].episode.members.at(0).gains;
  j["gains"] = std::vector<double>(g.begin(), g.end());
  if (r.tuned) j["evaluations"] = r.tuned->evaluations;
  return j;
}

std::optional<PointResult> point_of(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // a point cut short while being written: run again
  }
  PointResult r;
  MemberResult m;
  m.status = status_named(j.value("status", ""));
  m.reason = j.value("reason", "");
  m.J = number_of(j["J"]);
  m.J_e = number_of(j["J_e"]);
  for (std::size_t k = 0; k < 4 && k < j["tube_s"].size(); ++k)
    m.tube_s[k] = number_of(j["tube_s"][k]);
  r.out.members.push_back(m);
  r.out.wall_s = j.value("wall_s", 0.0);
  if (j.contains("evaluations")) {
    Tuned t;
    for (std::size_t k = 0; k < 4; ++k) t.gains[k] = j["gains"].at(k).get<double>();
    t.evaluations = j["evaluations"].get<long>();
    r.tuned = t;
  }
  return r;
}

// Writes points/NNN.json (what --resume keeps).
void write_point(const fs::path& dir, const SweepPlan& p, std::size_t i, const PointResult& r) {
  std::ofstream(dir / "points" / point_name(i, ".json")) << point_json(p, i, r).dump(2);
}

// sweep.csv: one row per point: the axes' values, status, J, J_e, tube times, wall; with
// --optimize also the gains found and the optimiser's evaluations.
void write_csv(const fs::path& file, const SweepArgs& a, const SweepPlan& p,
               const std::vector<PointResult>& rs) {
  std::ofstream f(file, std::ios::trunc);
  for (const auto& ax : p.axes) f << ax.key << ",";
  f << "status,J,J_e,tube_e1,tube_e2,tube_e3,tube_e4,wall_s";
  if (a.optimize) f << ",l1,l2,l3,l4,evaluations";
  f << "\n";
  for (std::size_t i = 0; i < p.points.size(); ++i) {
    for (const auto& v : p.points[i]) f << "\"" << v << "\",";
    const MemberResult& r = rs[i].out.members.at(0);
    f << to_string(r.status) << "," << csv_double(r.J) << "," << csv_double(r.J_e);
    for (double t : r.tube_s) f << "," << csv_double(t);
    f << "," << csv_double(rs[i].out.wall_s);
    if (a.optimize && rs[i].tuned) {
      for (double g : rs[i].tuned->gains) f << "," << csv_double(g);
      f << "," << rs[i].tuned->evaluations;
    } else if (a.optimize) {
      f << ",,,,,";
    }
    f << "\n";
  }
  if (!f.flush()) throw InputError("command line", "--out", "a writable folder", file.string());
}

void write_summary(const fs::path& file, const SweepArgs& a, const SweepPlan& p,
                   const std::vector<PointResult>& rs, double wall_s, int code) {
  nlohmann::json j = plan_json(a);
  j["command"] = "sweep";
  j["mode"] = a.in_process ? "in-process" : "distributed";
  j["lanes"] = a.lanes;
  j["axes"] = nlohmann::json::array();
  for (const auto& ax : p.axes) j["axes"].push_back({{"key", ax.key}, {"values", ax.values}});
  j["points"] = nlohmann::json::array();
  for (std::size_t i = 0; i < p.points.size(); ++i) j["points"].push_back(point_json(p, i, rs[i]));
  j["wall_s"] = wall_s;
  j["exit_code"] = code;
  std::ofstream f(file, std::ios::trunc);
  f << j.dump(2) << "\n";
}

using Report = std::function<void(std::size_t, const EpisodeOutcome&)>;

// Runs the points `todo` of the plan, in batches of `lanes`, calling `report` for each.
void run_points(const SweepArgs& a, const SweepPlan& p, const Scenario& base,
                const std::vector<std::size_t>& todo, const Report& report) {
  std::vector<EpisodeSpec> eps;
  for (std::size_t i : todo) eps.push_back(p.scenarios[i].episode);
  if (eps.empty()) return;
  const Report local = [&](std::size_t k, const EpisodeOutcome& o) { report(todo[k], o); };
  const bool fmu = std::any_of(p.scenarios.begin(), p.scenarios.end(),
                               [](const Scenario& s) { return s.plant_fmu.enabled(); });
  if (a.in_process && fmu) {
    // An FMU plant (docs/fmi.md): each point's own plant, one point after the other.
    for (std::size_t k = 0; k < todo.size() && !stop_requested(); ++k) {
      const Scenario& s = p.scenarios[todo[k]];
      const PlantFactory f =
          s.plant_fmu.enabled() ? fmi::fmu_plant_factory(s.plant_fmu) : PlantFactory{};
      local(k, run_in_process(s.episode, {}, {0}, 1, {}, f));
    }
    return;
  }
  if (a.in_process) {
    InProcessEvaluator ev(a.lanes);
    const std::size_t L = static_cast<std::size_t>(a.lanes);
    for (std::size_t i = 0; i < eps.size() && !stop_requested(); i += L) {
      const std::size_t n = std::min(eps.size() - i, L);
      const auto r =
          ev.run({eps.begin() + static_cast<long>(i), eps.begin() + static_cast<long>(i + n)});
      for (std::size_t j = 0; j < n; ++j) local(i + j, r[j]);
    }
    return;
  }
#ifdef FJR_WITH_DDS
  run_sweep_distributed(base, eps, a.lanes, std::cerr, local);
#else
  (void)base;
  throw InputError("command line", "--in-process", "--in-process (built without DDS)", "none");
#endif
}

// The exit status of an optimisation as a point's status (docs/outputs.md, exit codes).
Status status_of_exit(int code) {
  if (code == exit_code::of(Status::diverged)) return Status::diverged;
  if (code == exit_code::of(Status::deadline_missed)) return Status::deadline_missed;
  if (code == exit_code::of(Status::rejected)) return Status::rejected;
  if (code == exit_code::of(Status::invalid_input)) return Status::invalid_input;
  return Status::peer_lost;
}

// --optimize: a point tuned into DIR/points/NNN/ (its log there); kept when it already ended
// (--resume), continued through its history when it was cut short.
struct Tuning {
  std::optional<Tuned> tuned;
  int code = 0;         // the optimisation's exit code
  std::string failure;  // when it did not end with 0
};

Tuning tune_point(const SweepArgs& a, const Scenario& s, const fs::path& pdir) {
  OptimizeJob job;
  job.dir = pdir.string();
  job.plots = false;
  job.table = false;
  const fs::path summary = pdir / "summary.json";
  bool finished = false;
  if (fs::exists(summary)) {
    try {
      finished = nlohmann::json::parse(std::ifstream(summary)).value("exit_code", -1) == 0;
    } catch (const nlohmann::json::exception&) {
    }
  }
  Tuning t;
  if (!finished) {
    if (s.plant_fmu.enabled()) job.plant_factory = fmi::fmu_plant_factory(s.plant_fmu);
    job.resume = fs::exists(pdir / "history.csv");
    if (job.resume) check_resume_dir(s, job.dir);
    fs::create_directories(pdir);
    std::ofstream log(pdir / "optimize.log", std::ios::app);
    if (a.in_process) {
      InProcessEvaluator ev(a.lanes, job.plant_factory);
      t.code = run_optimize_job(s, ev, job, log);
    } else {
#ifdef FJR_WITH_DDS
      t.code = run_optimize_distributed(s, job, log);
#endif
    }
    if (stop_requested()) {  // cut short: --resume continues it through its history
      fs::remove(summary);
      t.code = exit_code::interrupted_by(stop_signal());
      t.failure = "interrupted";
      return t;
    }
    if (t.code != 0) {
      t.failure = "its optimisation ended with exit code " + std::to_string(t.code) + " (" +
                  (pdir / "optimize.log").string() + ")";
      return t;
    }
  }
  Tuned g;
  g.gains = parse_gains(kBestOfPrefix + pdir.string());
  g.evaluations =
      nlohmann::json::parse(std::ifstream(summary))["optimizer"].value("evaluations", 0L);
  t.tuned = g;
  return t;
}

std::string elapsed_text(std::chrono::steady_clock::time_point t0, std::size_t done,
                         std::size_t total) {
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char b[96];
  std::snprintf(b, sizeof b, "%.1f s elapsed, ETA %.0f s", el,
                done ? el / static_cast<double>(done) * static_cast<double>(total - done) : 0.0);
  return b;
}

std::string gains_text(const Gains& g) {
  std::string s;
  for (double v : g) s += (s.empty() ? "" : ",") + csv_double(v);
  return s;
}

// Tunes every point without a row yet; the gains found go into its scenario, and a point whose
// tuning fails gets its (failed) row at once.
void tune_points(const SweepArgs& a, SweepPlan& p, const fs::path& dir,
                 std::vector<std::optional<PointResult>>& rows,
                 std::vector<std::optional<Tuned>>& tunings) {
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t todo = 0, done = 0;
  for (const auto& r : rows) todo += !r;
  for (std::size_t i = 0; i < p.scenarios.size() && !stop_requested(); ++i) {
    if (rows[i]) continue;
    const Tuning t = tune_point(a, p.scenarios[i], dir / "points" / point_name(i, ""));
    ++done;
    const std::string where = point_text(p.axes, p.points[i]);
    if (!t.tuned) {
      if (stop_requested()) break;  // cut short: --resume continues it
      PointResult r;
      r.out = failed_outcome(1, status_of_exit(t.code), t.failure);
      write_point(dir, p, i, r);
      rows[i] = std::move(r);
      std::fprintf(stderr, "fjr sweep: tuned %zu/%zu [%s]: failed, %s\n", done, todo, where.c_str(),
                   t.failure.c_str());
      continue;
    }
    for (auto& m : p.scenarios[i].episode.members) m.gains = t.tuned->gains;
    tunings[i] = t.tuned;
    std::fprintf(stderr, "fjr sweep: tuned %zu/%zu [%s]: gains %s after %ld evaluations (%s)\n",
                 done, todo, where.c_str(), gains_text(t.tuned->gains).c_str(),
                 t.tuned->evaluations, elapsed_text(t0, done, todo).c_str());
  }
}

// The rows of the points without one, each written to points/NNN.json as it ends.
void run_rows(const SweepArgs& a, const SweepPlan& p, const Scenario& base, const fs::path& dir,
              std::vector<std::optional<PointResult>>& rows,
              const std::vector<std::optional<Tuned>>& tunings) {
  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!rows[i] && (!a.optimize || tunings[i])) todo.push_back(i);
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t done = 0;
  run_points(a, p, base, todo, [&](std::size_t i, const EpisodeOutcome& o) {
    PointResult r;
    r.out = o;
    r.tuned = tunings[i];
    write_point(dir, p, i, r);
    ++done;
    const MemberResult& m = o.members.at(0);
    std::fprintf(stderr, "fjr sweep: %zu/%zu [%s] %s J = %.10g (%s)\n", done, todo.size(),
                 point_text(p.axes, p.points[i]).c_str(), to_string(m.status), m.J,
                 elapsed_text(t0, done, todo.size()).c_str());
    rows[i] = std::move(r);
  });
}

void plot(const SweepArgs& a, const fs::path& dir) {
  if (!a.plot) return;
  const fs::path script = find_data("plot_sweep.py", "scripts/plot_sweep.py");
  const ProgramResult r = script.empty()
                              ? ProgramResult{}
                              : run_program({"python3", script.string(), "--", dir.string()}, 120);
  if (script.empty() || !r.ok()) std::cerr << "fjr sweep: no sweep.png (plot_sweep.py failed)\n";
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, SweepArgs& a) {
  auto* c = app.add_subcommand("sweep", "run a grid of scenario values over the lanes");
  c->add_option("scenario", a.scenario, "scenario YAML file")->required();
  c->add_option("--vary,--set", a.vary, "KEY=V1,V2,...: a scenario key and its values (repeatable)")
      ->required();
  c->add_flag("--zip", a.zip, "pair the --vary lists (point i: the i-th values) instead of a grid");
  c->add_option("--gains", a.gains, "every point's gains: l1,l2,l3,l4 or best-of:DIR");
  c->add_flag("--optimize", a.optimize,
              "tune each point first (fjr optimize), its row at the gains found");
  c->add_option("--lanes", a.lanes, "lanes (node processes) or threads with --in-process")
      ->check(CLI::Range(1, 64));
  c->add_flag("--in-process", a.in_process, "every point in this process");
  c->add_flag("--no-plot{false}", a.plot, "do not write sweep.png");
  auto* out = c->add_option("--out", a.out, "output directory");
  c->add_option("--resume", a.resume, "the folder of an interrupted sweep: run what is left")
      ->excludes(out);
  return c;
}

int cmd_sweep(const SweepArgs& a) {
  install_stop_handlers();  // Ctrl-C ends the sweep with its finished points kept (--resume)
  const Scenario base = load_scenario(a.scenario, a.optimize ? Use::optimize : Use::run);
  SweepPlan p = plan_of(a, base);
  const fs::path dir = a.resume.empty() ? a.out : a.resume;
  prepare_dir(a, p, dir);
  std::vector<std::optional<PointResult>> rows(p.points.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (!a.resume.empty() && (rows[i] = point_of(dir / "points" / point_name(i, ".json")))) ++kept;
  std::fprintf(stderr, "fjr sweep: %zu point(s) of %s%s on %d %s", p.points.size(),
               a.scenario.c_str(), a.optimize ? ", each tuned first," : "", a.lanes,
               a.in_process ? "thread(s)" : "lane(s)");
  if (!a.resume.empty()) std::fprintf(stderr, "; %zu kept from %s", kept, dir.c_str());
  std::fprintf(stderr, "\n");
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::optional<Tuned>> tunings(p.points.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]) tunings[i] = rows[i]->tuned;
  if (a.optimize) tune_points(a, p, dir, rows, tunings);
  if (!stop_requested()) run_rows(a, p, base, dir, rows, tunings);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::size_t missing = 0;
  for (const auto& r : rows) missing += !r;
  if (missing > 0) {  // interrupted: the finished points stay in points/NNN.json
    std::fprintf(stderr,
                 "fjr sweep: stopped with %zu of %zu point(s) left; fjr sweep %s ... --resume %s "
                 "runs them\n",
                 missing, p.points.size(), a.scenario.c_str(), dir.c_str());
    return exit_code::interrupted_by(stop_signal());
  }
  std::vector<PointResult> rs;
  for (auto& r : rows) rs.push_back(std::move(*r));
  int code = exit_code::ok;
  for (const auto& r : rs)
    if (code == exit_code::ok && r.out.members.at(0).status != Status::ok)
      code = exit_code::of(r.out.members.at(0).status);
  write_csv(dir / "sweep.csv", a, p, rs);
  write_summary(dir / "summary.json", a, p, rs, wall, code);
  plot(a, dir);
  std::fprintf(stderr, "fjr sweep: %zu point(s) in %.2f s; wrote %s/sweep.csv (exit code %d)\n",
               p.points.size(), wall, dir.c_str(), code);
  return code;
}

}  // namespace fjr
