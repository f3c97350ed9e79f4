// fjr-forger (tests only): a hostile participant on a DDS domain. It reads the lane traffic of
// every lane and scope (partition wildcards "fjr.lane.*"), copies the headers it sees and sends
//   --mode shutdown  Control(shutdown) and Control(abort) with the header of every sample seen
//   --mode command   ControlCommand(k) with the header of every PlantState(k) (u = 1000)
//   --mode state     PlantState(k+1) with the header of every ControlCommand(k) (x = 0.5)
// for --seconds S, then exits. It prints its GUID prefix first ("fjr-forger: GUID prefix X").
#include <chrono>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include "fjr/cosim/dds.hpp"
#include "fjr/cosim/node_cli.hpp"
#include "fjr/cosim/wire_check.hpp"
#include "fjrPubSubTypes.h"

using namespace fjr;

int main(int argc, char** argv) {
  DdsOptions opts;
  std::string mode = "command";
  double seconds = 10;
  CLI::App app{"fjr-forger: a hostile participant for the trust tests", "fjr-forger"};
  app.add_option("--domain", opts.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode, "shutdown | command | state")
      ->check(CLI::IsMember({"shutdown", "command", "state"}));
  app.add_option("--seconds", seconds, "how long to run")->check(CLI::Range(0.1, 600.0));
  if (const int code = parse_command_line(app, argc, argv, "fjr-forger"); code >= 0) return code;
  install_stop_handlers();
  const std::string part = "fjr.lane.*";
  Participant p(opts, "fjr-forger", true);
  const std::string self = p.prefix_hex();
  std::mutex mu;
  std::uint64_t sent = 0;
  Writer<wire::ControlPubSubType> ctl_w(p, topics::control, part, TopicClass::control);
  Writer<wire::ControlCommandPubSubType> cmd_w(p, topics::command, part, TopicClass::step);
  Writer<wire::PlantStatePubSubType> state_w(p, topics::state, part, TopicClass::step);
  auto shutdown_with = [&](wire::MsgHeader h) {
    wire::Control c;
    h.source_role(wire::ROLE_CLIENT);
    h.step(-1);
    c.header(h);
    c.reason("forged");
    c.kind(wire::CONTROL_SHUTDOWN);
    ctl_w.write(c);
    c.kind(wire::CONTROL_ABORT);
    ctl_w.write(c);
    sent += 2;
  };
  Reader<wire::PlantStatePubSubType> state_r(
      p, topics::state, part, TopicClass::step,
      [&](const wire::PlantState& s, const eprosima::fastdds::dds::SampleInfo& i) {
        if (writer_prefix(i) == self) return;
        std::lock_guard<std::mutex> g(mu);
        if (mode == "shutdown") return shutdown_with(s.header());
        if (mode != "command") return;
        wire::ControlCommand c;
        auto h = s.header();
        h.source_role(wire::ROLE_CONTROLLER);
        c.header(h);
        c.members().resize(s.members().size());
        for (std::size_t m = 0; m < s.members().size(); ++m) {
          c.members()[m].status(wire::STATUS_OK);
          c.members()[m].u(1000.0);
          c.members()[m].x_ref(s.members()[m].y());
        }
        cmd_w.write(c);
        ++sent;
      });
  Reader<wire::ControlCommandPubSubType> cmd_r(
      p, topics::command, part, TopicClass::step,
      [&](const wire::ControlCommand& c, const eprosima::fastdds::dds::SampleInfo& i) {
        if (writer_prefix(i) == self) return;
        std::lock_guard<std::mutex> g(mu);
        if (mode == "shutdown") return shutdown_with(c.header());
        if (mode != "state") return;
        wire::PlantState s;
        auto h = c.header();
        h.source_role(wire::ROLE_PLANT);
        h.step(h.step() + 1);
        s.header(h);
        s.members().resize(c.members().size());
        for (auto& m : s.members()) {
          m.status(wire::STATUS_OK);
          m.x({0.5, 0, 0, 0});
          m.y({0.5, 0, 0, 0});
          m.nodes().assign(4, 0.5);
        }
        state_w.write(s);
        ++sent;
      });
  Reader<wire::EpisodeSpecPubSubType> spec_r(
      p, topics::spec, part, TopicClass::control,
      [&](const wire::EpisodeSpec& s, const eprosima::fastdds::dds::SampleInfo&) {
        std::lock_guard<std::mutex> g(mu);
        if (mode == "shutdown") shutdown_with(s.header());
      });
  p.enable();
  std::cout << "fjr-forger: GUID prefix " << self << "\n" << std::flush;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until && !stop_requested())
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  {
    std::lock_guard<std::mutex> g(mu);
    std::cout << "fjr-forger: sent " << sent << " forged samples\n" << std::flush;
  }
  p.close();
  return 0;
}
