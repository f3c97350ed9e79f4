// fjr: the command line. `fjr run` runs one episode (distributed over DDS by default, or
// --in-process / --continuous), `fjr validate` prints a resolved scenario.
#include <CLI/CLI.hpp>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>

#include "fjr/output.hpp"
#include "fjr/runners.hpp"
#include "fjr/scenario.hpp"
#include "fjr/version.hpp"
#ifdef FJR_WITH_DDS
#include "fjr/launcher.hpp"
#endif

namespace fs = std::filesystem;
using namespace fjr;

namespace {

struct RunArgs {
  std::string scenario, out = "out";
  bool continuous = false, in_process = false, no_plot = false, trace_all = false;
  std::string gains, hold;
  std::optional<double> R, h;
  std::optional<std::uint64_t> seed;
  std::optional<int> nodes, domain;
  int trace_every = 0;
};

Overrides overrides_of(const RunArgs& a) {
  Overrides o;
  if (!a.gains.empty()) o.gains = parse_gains(a.gains);
  if (!a.hold.empty()) o.hold = parse_hold(a.hold, "command line", "--hold");
  o.R = a.R;
  o.h = a.h;
  o.seed = a.seed;
  o.nodes = a.nodes;
  o.domain_id = a.domain;
  return o;
}

// The plot script: installed beside the binary's share/ folder, or in the source tree.
std::string plot_script() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  for (const fs::path& p : {exe.parent_path() / "../share/fjr/plot_run.py",
                            fs::path(FJR_SOURCE_ROOT) / "scripts/plot_run.py"})
    if (fs::exists(p, ec)) return p.string();
  return {};
}

bool make_plots(const std::string& dir) {
  const std::string script = plot_script();
  if (script.empty()) {
    std::cerr << "fjr: plot script not found; no PNG written\n";
    return false;
  }
  const std::string cmd = "timeout 120 python3 '" + script + "' '" + dir + "' >/dev/null";
  if (std::system(cmd.c_str()) != 0) {
    std::cerr << "fjr: plotting failed (see " << script << "); no PNG written\n";
    return false;
  }
  return true;
}

int cmd_run(const RunArgs& a) {
  Scenario s = load_scenario(a.scenario);
  apply_overrides(s, overrides_of(a));
  if (a.trace_every > 0) s.trace_every = a.trace_every;
  std::error_code ec;
  fs::create_directories(a.out, ec);
  if (ec || !fs::is_directory(a.out))
    throw InputError("command line", "--out", "a directory that can be created", a.out);

  const std::size_t B = s.episode.members.size();
  std::vector<std::uint32_t> traced{0};
  if (a.trace_all)
    for (std::uint32_t m = 1; m < B; ++m) traced.push_back(m);
  std::map<std::uint32_t, std::unique_ptr<TraceCsvWriter>> writers;
  for (auto m : traced)
    writers[m] = std::make_unique<TraceCsvWriter>(
        (fs::path(a.out) / (m == 0 ? "trace.csv" : "trace_member_" + std::to_string(m) + ".csv"))
            .string());
  const TraceSink sink = [&](std::uint32_t m, const TraceRow& r) { writers.at(m)->write(r); };

  std::string mode;
  EpisodeOutcome out;
  if (a.continuous) {
    mode = "continuous";
    out = run_continuous(s.episode, s.continuous, sink, traced, s.trace_every);
  } else if (a.in_process) {
    mode = "in-process";
    out = run_in_process(s.episode, sink, traced, s.trace_every);
  } else {
    mode = "distributed";
#ifdef FJR_WITH_DDS
    out = run_distributed(s, sink, traced, s.trace_every, std::cerr);
#else
    throw InputError("command line", "mode",
                     "--in-process or --continuous (this fjr was built without Fast DDS)");
#endif
  }
  for (auto& [m, w] : writers) w->close();

  SummaryInfo info;
  info.mode = mode;
  info.h_s = s.episode.h();
  info.steps = s.episode.steps;
  info.hold = s.episode.hold;
  info.status = overall_status(out.members);
  info.wall_s = out.wall_s;
  info.scenario = s.name;
  info.specs = s.episode.members;
  info.results = out.members;
  write_summary_json((fs::path(a.out) / "summary.json").string(), info);
  write_text_file((fs::path(a.out) / "scenario.resolved.yaml").string(), resolved_yaml(s));
  std::cout << "fjr run " << s.name << " (" << mode << ", h = " << s.episode.h() * 1e3
            << " ms, " << hold_word(s.episode.hold) << ", B = " << B << "): " << to_string(info.status)
            << " in " << out.wall_s << " s\n";
  print_summary_table(std::cout, info.specs, info.results);
  const bool plotted = !a.no_plot && make_plots(a.out);
  std::cout << "wrote " << a.out << "/summary.json, scenario.resolved.yaml, trace.csv"
            << (plotted ? ", states.png, errors.png, input.png" : "") << "\n";
  return exit_code_for(info.status);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fjr: design and tune flexible-joint robot controllers by co-simulation"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(kVersion));
  RunArgs ra;
  auto* run = app.add_subcommand("run", "run one episode of a scenario");
  run->add_option("scenario", ra.scenario, "scenario YAML file")->required();
  run->add_option("--out", ra.out, "output directory (default: out)");
  auto* c = run->add_flag("--continuous", ra.continuous, "the law inside CVODE (no sampling)");
  auto* ip = run->add_flag("--in-process", ra.in_process, "the sampled loop in one process");
  c->excludes(ip);
  run->add_option("--gains", ra.gains, "l1,l2,l3,l4 for every member");
  run->add_option("--R", ra.R, "input weight R");
  run->add_option("--h", ra.h, "communication step [s]");
  run->add_option("--hold", ra.hold, "zoh | affine");
  run->add_option("--seed", ra.seed, "noise seed (member m gets seed + m)");
  run->add_option("--nodes", ra.nodes, "Gauss-Legendre nodes per step (1..8)");
  run->add_option("--domain", ra.domain, "DDS domain id");
  run->add_option("--trace-every", ra.trace_every, "write every n-th step to the trace");
  run->add_flag("--trace-all", ra.trace_all, "also write trace_member_<m>.csv for members m > 0");
  run->add_flag("--no-plot", ra.no_plot, "do not write PNG plots");

  std::string vpath;
  auto* val = app.add_subcommand("validate", "check a scenario and print it resolved");
  val->add_option("scenario", vpath, "scenario YAML file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "fjr: command line: " << e.what() << "\n";
    return 2;
  }
  try {
    if (*run) return cmd_run(ra);
    if (*val) {
      std::cout << resolved_yaml(load_scenario(vpath));
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "fjr: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fjr: error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
