// fjr-listen: what a participant without DDS-Security sees of a domain. It joins the domain
// (loopback by default, or the network of --profile), creates a reader on every fjr topic in
// every lane and scope (partitions "fjr.lane.*" and "fjr.status*", the QoS of the nodes' own
// readers), listens for --seconds S or until SIGINT/SIGTERM, and reports per topic the most
// writers it was matched with at once and the samples it received. It never writes anything.
// Against a lane secured with `fjr security init` every count is 0 (the secured participants
// admit no unauthenticated peer); against an unsecured lane they are not (docker/secure.yaml
// runs it as the rogue container).
//
//   fjr-listen [--domain D] [--profile FILE[#NAME]] [network flags] [--seconds S] [--out FILE]
//
// Output (stdout, and FILE with --out): one line per topic, then one summary line, either
// "fjr-listen: discovered nothing: ..." or "fjr-listen: discovered N writer(s) ...".
// Exit codes (fjr/core/exit_codes.hpp): 0 after the report (whatever it says), 2 bad input (a
// flag, a profile, DDS settings Fast DDS refused), 1 an internal error.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "fjr/core/exit_codes.hpp"
#include "fjr/core/stop.hpp"
#include "fjr/dds/dds.hpp"
#include "fjr/lane/node_cli.hpp"
#include "fjr/wire/wire_check.hpp"
#include "fjrPubSubTypes.h"

using namespace fjr;

namespace {

struct Count {
  const char* topic;
  std::atomic<long> samples{0};
  int max_matched = 0;
};

}  // namespace

int main(int argc, char** argv) {
  DdsOptions opts;
  double seconds = 10;
  std::string out;
  CLI::App app{"fjr-listen: what a participant without DDS-Security sees of a domain",
               "fjr-listen"};
  add_dds_flags(app, opts, false);  // no --security: it shows what an outsider sees
  app.add_option("--seconds", seconds, "listen this long at most (SIGINT/SIGTERM end it sooner)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--out", out, "also write the report to this file");
  if (const int code = parse_command_line(app, argc, argv, "fjr-listen"); code >= 0) return code;
  if (const std::string p = dds_flags_problem(app, opts); !p.empty()) {
    std::cerr << "fjr-listen: command line: " << p << "\n";
    return exit_code::usage;
  }
  if (!out.empty()) {
    std::ofstream probe(out, std::ios::app);
    if (!probe) {
      std::cerr << "fjr-listen: command line: --out: cannot write " << out << "\n";
      return exit_code::usage;
    }
  }
  install_stop_handlers();

  const std::vector<const char*>& names = topics::all();
  std::vector<Count> counts(names.size());
  for (std::size_t i = 0; i < counts.size(); ++i) counts[i].topic = names[i];
  const auto start = std::chrono::steady_clock::now();
  double listened = 0;
  try {
    Participant p(opts, "fjr-listen", true);
    const std::string lanes = "fjr.lane.*", status = status_partition() + "*";
    // One reader per topic, of the topic's type, with the QoS of the nodes' own readers.
    std::vector<std::function<int()>> matched;
    std::vector<std::shared_ptr<void>> readers;
    auto add = [&](auto type_tag, std::size_t i, const std::string& part, TopicClass c) {
      using PST = typename decltype(type_tag)::type;
      auto r = std::make_shared<Reader<PST>>(
          p, names[i], part, c,
          [&counts, i](const typename PST::type&, const auto&) { ++counts[i].samples; });
      matched.push_back([r] { return r->matched(); });
      readers.push_back(r);
    };
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::string t = names[i];
      if (t == topics::spec)
        add(std::type_identity<wire::EpisodeSpecPubSubType>{}, i, lanes, TopicClass::control);
      else if (t == topics::control)
        add(std::type_identity<wire::ControlPubSubType>{}, i, lanes, TopicClass::control);
      else if (t.rfind("fjr/ack/", 0) == 0)
        add(std::type_identity<wire::AckPubSubType>{}, i, lanes, TopicClass::control);
      else if (t == topics::state)
        add(std::type_identity<wire::PlantStatePubSubType>{}, i, lanes, TopicClass::step);
      else if (t == topics::command)
        add(std::type_identity<wire::ControlCommandPubSubType>{}, i, lanes, TopicClass::step);
      else if (t == topics::reference)
        add(std::type_identity<wire::ReferenceSamplePubSubType>{}, i, lanes, TopicClass::stream);
      else if (t.rfind("fjr/episode_result/", 0) == 0)
        add(std::type_identity<wire::EpisodeResultPubSubType>{}, i, lanes, TopicClass::control);
      else if (t == topics::trace)
        add(std::type_identity<wire::TraceChunkPubSubType>{}, i, lanes, TopicClass::stream);
      else if (t.rfind("fjr/lane_status/", 0) == 0)
        add(std::type_identity<wire::LaneStatusPubSubType>{}, i, status, TopicClass::status);
      else
        throw DdsError(std::string("fjr-listen does not know the type of topic ") + names[i]);
    }
    p.enable();
    std::cout << "fjr-listen: listening on domain " << opts.domain_id << " without security"
              << (opts.profile.empty() ? "" : " (profile " + opts.profile + ")") << " for at most "
              << seconds << " s" << std::endl;
    const auto until = start + std::chrono::duration<double>(seconds);
    while (!stop_requested() && std::chrono::steady_clock::now() < until) {
      for (std::size_t i = 0; i < counts.size(); ++i)
        counts[i].max_matched = std::max(counts[i].max_matched, matched[i]());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    listened = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    p.close();
  } catch (const DdsError& e) {  // as the node programs: settings Fast DDS refused
    std::cerr << "fjr-listen: " << e.what() << "\n";
    return exit_code::usage;
  } catch (const std::exception& e) {
    std::cerr << "fjr-listen: internal error: " << e.what() << "\n";
    return exit_code::internal_error;
  }

  long writers = 0, samples = 0;
  std::ostringstream r;
  r << "fjr-listen: domain " << opts.domain_id << ", no security, listened " << std::fixed
    << std::setprecision(1) << listened << " s" << (stop_requested() ? " (until stopped)" : "")
    << "\n";
  for (const Count& c : counts) {
    r << "  " << std::left << std::setw(30) << c.topic << " writers matched " << c.max_matched
      << ", samples received " << c.samples.load() << "\n";
    writers += c.max_matched;
    samples += c.samples.load();
  }
  if (writers == 0 && samples == 0)
    r << "fjr-listen: discovered nothing: 0 writers matched, 0 samples received\n";
  else
    r << "fjr-listen: discovered " << writers << " writer(s) and received " << samples
      << " sample(s)\n";
  std::cout << r.str() << std::flush;
  if (!out.empty()) {
    std::ofstream f(out);
    f << r.str();
    if (!f) {
      std::cerr << "fjr-listen: cannot write " << out << "\n";
      return exit_code::usage;
    }
  }
  return exit_code::ok;
}
