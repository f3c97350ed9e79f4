// fjr-optimizer: the optimiser node. Discovers the live lanes of a DDS domain from their status
// announcements, runs the `fjr optimize` job (GainOptimizer over a DistributedEvaluator) and
// writes the same outputs as `fjr optimize --in-process`. `fjr optimize` starts it with the
// lanes; it can also be started by hand against lanes started elsewhere.
//
//   fjr-optimizer --scenario FILE --out DIR [--resume] [--domain D] [--lanes N]
//                 [--discovery-timeout S] [--no-plot] [--keep-lanes] [--split]
//
// `fjr optimize` passes the resolved scenario in a temporary file and the user's file as --origin.
//
// Exit codes: 0 ok, 2 bad input, 3 a failed run (no live lane, interrupted), 4 diverged.
#include <charconv>
#include <cstdlib>
#include <iostream>
#include <string>

#include "fjr/cosim/children.hpp"
#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/distributed_evaluator.hpp"
#include "fjr/optimizer/optimize_job.hpp"
#include "fjr/runtime/scenario.hpp"

using namespace fjr;

namespace {

void usage(std::ostream& os) {
  os << "usage: fjr-optimizer --scenario FILE --out DIR [--resume] [--domain D] [--lanes N]\n"
        "                     [--discovery-timeout S] [--no-plot] [--keep-lanes] [--split]\n"
        "  --scenario FILE        scenario YAML (e.g. the resolved scenario of a run)\n"
        "  --origin PATH          the file FILE was resolved from (named in the outputs)\n"
        "  --out DIR              output directory (history.csv, summary.json, ...)\n"
        "  --resume               continue the interrupted run in DIR through its history\n"
        "  --domain D             DDS domain id (default: the scenario's dds.domain)\n"
        "  --lanes N              lanes to wait for (default: the scenario's dds.lanes)\n"
        "  --discovery-timeout S  wait at most S s for them, then go on with the live ones\n"
        "  --no-plot              do not write PNG plots\n"
        "  --keep-lanes           do not ask the lanes to shut down at the end\n"
        "  --split                spread one ensemble's members over several idle lanes\n"
        "                         (also: FJR_SPLIT=1 in the environment); FJR_MAX_MEMBERS=N\n"
        "                         caps the members per episode (1: B = 1, for benchmarks)\n";
}

long parse_int(const std::string& flag, const std::string& v, long lo, long hi) {
  long x = 0;
  const auto r = std::from_chars(v.data(), v.data() + v.size(), x);
  if (v.empty() || r.ec != std::errc() || r.ptr != v.data() + v.size() || x < lo || x > hi)
    throw InputError("command line", flag,
                     "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
  return x;
}

}  // namespace

int main(int argc, char** argv) {
  install_stop_handlers();
  std::string scenario, out, origin;
  bool resume = false, plots = true, keep_lanes = false;
  // $FJR_SPLIT=1 (inherited from `fjr optimize`) is the same as --split.
  bool split = std::getenv("FJR_SPLIT") && std::string(std::getenv("FJR_SPLIT")) == "1";
  std::optional<int> domain, lanes;
  double discovery_timeout = -1.0;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw InputError("command line", a, "a value");
        return argv[++i];
      };
      if (a == "--scenario")
        scenario = value();
      else if (a == "--origin")
        origin = value();
      else if (a == "--out")
        out = value();
      else if (a == "--resume")
        resume = true;
      else if (a == "--domain")
        domain = static_cast<int>(parse_int(a, value(), 0, 232));
      else if (a == "--lanes")
        lanes = static_cast<int>(parse_int(a, value(), 1, 64));
      else if (a == "--discovery-timeout") {
        const std::string v = value();
        char* end = nullptr;
        discovery_timeout = std::strtod(v.c_str(), &end);
        if (v.empty() || *end != '\0' || !(discovery_timeout > 0) || discovery_timeout > 3600)
          throw InputError("command line", a, "seconds in (0, 3600]", v);
      } else if (a == "--no-plot")
        plots = false;
      else if (a == "--keep-lanes")
        keep_lanes = true;
      else if (a == "--split")
        split = true;
      else if (a == "--help" || a == "-h") {
        usage(std::cout);
        return 0;
      } else {
        throw InputError("command line", a, "one of the flags in --help", "unknown flag");
      }
    }
    if (scenario.empty()) throw InputError("command line", "--scenario", "a scenario file");
    if (out.empty()) throw InputError("command line", "--out", "an output directory");

    Scenario s = load_scenario(scenario);
    // The file the scenario came from (its resolved copy names it: --resume compares them).
    if (!origin.empty()) s.path = origin;
    Overrides o;
    o.domain_id = domain;
    o.lanes = lanes;
    if (domain || lanes) apply_overrides(s, o);
    const DdsOptions dds = dds_options_of(s);

    DistributedEvaluatorOptions eo;
    eo.expected_lanes = s.dds.lanes;
    eo.discovery_timeout_s =
        discovery_timeout > 0 ? discovery_timeout : std::max(15.0, s.dds.ready_timeout_s + 5.0);
    eo.ready_timeout_s = s.dds.ready_timeout_s;
    eo.step_timeout_s = s.dds.step_timeout_s;
    eo.log = &std::cerr;
    eo.split_ensembles = split;
    // $FJR_MAX_MEMBERS=N: at most N members per episode (1: B = 1, for benchmarks).
    if (const char* mm = std::getenv("FJR_MAX_MEMBERS"); mm && *mm)
      eo.max_members_per_episode = static_cast<int>(parse_int("FJR_MAX_MEMBERS", mm, 0, 64));
    for (int l = 0; l < s.dds.lanes; ++l) eo.prepare_lanes.push_back(static_cast<std::uint32_t>(l));

    OptimizeJob job;
    job.dir = out;
    job.resume = resume;
    job.plots = plots;

    int code = 3;
    {
      DistributedEvaluator ev(dds, eo);
      try {
        ev.discover();
        code = run_optimize_job(s, ev, job, std::cerr);
        std::cerr << "fjr-optimizer: " << ev.episodes_run() << " episode run(s) on lanes, "
                  << ev.reruns() << " re-run(s) after a lane failure; " << ev.timing_text() << "\n";
      } catch (...) {
        if (!keep_lanes) ev.shutdown_lanes(0.5);
        throw;
      }
      if (!keep_lanes) ev.shutdown_lanes(1.0);
    }  // the participant goes here (no /dev/shm leftovers)
    if (stop_requested() && code == 0) code = 3;
    return code;
  } catch (const InputError& e) {
    std::cerr << "fjr-optimizer: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "fjr-optimizer: error: " << e.what() << "\n";
    return 3;
  }
}
