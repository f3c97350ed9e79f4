// fjr-forger (tests only): a hostile participant on a DDS domain. It reads the lane traffic of
// every lane and scope (partition wildcards "fjr.lane.*", "fjr.status*"), copies the headers it
// sees and, for --seconds S, sends
//   --mode shutdown      Control(shutdown) and Control(abort) with the header of every sample seen
//   --mode command       ControlCommand(k) with the header of every PlantState(k) (u = 1000)
//   --mode state         PlantState(k+1) with the header of every ControlCommand(k) (x = 0.5)
//   --mode fake-lane     a whole lane --lane L of its own, as every role it may write: LaneStatus
//                        (pid --pid, host --host) every 100 ms, Ack(claimed) to every claim of
//                        lane L, Ack(ready) to every EpisodeSpec, and to Control(start) an
//                        EpisodeResult whose members all have J = --J (0.123456789)
//   --mode claim-answer  Ack(claimed) "host=H;pid=P" to every claim of lane L, as every role
//   --mode busy          Ack(busy) with detail "evil" to every claim of lane L, as every role
//   --mode status        LaneStatus of lane L, every role, host "evil", pid 1, version "evil",
//                        every 50 ms
//   --mode progress      for every progress ack of a controller, Ack(progress) with its header,
//                        one step later and 5 s later on the controller's clock
// then exits. With --security DIR --role ROLE it joins a secured domain with ROLE's
// certificate; writers its permissions refuse are skipped. It prints its GUID prefix first
// ("fjr-forger: GUID prefix X"), then "fjr-forger: writes T" / "fjr-forger: refused T" per
// topic it tried, then "fjr-forger: ready", and at the end how many samples it sent.
#include <unistd.h>

#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "fjr/dds/dds.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/lane/node_cli.hpp"
#include "fjr/wire/lane_identity.hpp"
#include "fjr/wire/wire_check.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

using namespace fjr;
using SampleInfo = eprosima::fastdds::dds::SampleInfo;
using WriterQos = eprosima::fastdds::dds::DataWriterQos;

namespace {

// One line on stdout in one write(2): Fast DDS's log thread also writes to stdout, and must never
// split a line a test looks for.
void say(const std::string& line) {
  const std::string l = line + "\n";
  std::size_t off = 0;
  while (off < l.size()) {
    const ssize_t n = ::write(1, l.data() + off, l.size() - off);
    if (n <= 0) return;
    off += static_cast<std::size_t>(n);
  }
}

// A writer that may be refused (DDS-Security): null then, and the refusal is printed.
template <class PST>
std::unique_ptr<Writer<PST>> try_writer(Participant& p, const char* topic, const std::string& part,
                                        const WriterQos& qos) {
  try {
    auto w = std::make_unique<Writer<PST>>(p, topic, part, qos);
    say(std::string("fjr-forger: writes ") + topic);
    return w;
  } catch (const DdsError& e) {
    say(std::string("fjr-forger: refused ") + topic + " (" + e.what() + ")");
    return nullptr;
  }
}

template <class PST, class F>
std::unique_ptr<Reader<PST>> try_reader(Participant& p, const char* topic, const std::string& part,
                                        TopicClass c, F cb) {
  try {
    return std::make_unique<Reader<PST>>(p, topic, part, c, cb);
  } catch (const DdsError& e) {
    say(std::string("fjr-forger: refused to read ") + topic + " (" + e.what() + ")");
    return nullptr;
  }
}

}  // namespace

int main(int argc, char** argv) {
  DdsOptions opts;
  std::string mode = "command", host = host_name(), role;
  double seconds = 10, fake_J = 0.123456789;
  std::uint32_t lane = 0;
  std::int32_t pid = static_cast<std::int32_t>(getpid());
  CLI::App app{"fjr-forger: a hostile participant for the trust tests", "fjr-forger"};
  app.add_option("--domain", opts.domain_id, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--mode", mode,
                 "shutdown | command | state | fake-lane | claim-answer | busy | "
                 "status | progress")
      ->check(CLI::IsMember({"shutdown", "command", "state", "fake-lane", "claim-answer", "busy",
                             "status", "progress"}));
  app.add_option("--seconds", seconds, "how long to run")->check(CLI::Range(0.1, 600.0));
  app.add_option("--lane", lane, "the lane it announces or answers for")
      ->check(CLI::Range(0, 1000));
  app.add_option("--pid", pid, "the pid it announces (default: its own)");
  app.add_option("--host", host, "the host it announces (default: its own)");
  app.add_option("--J", fake_J, "fake-lane: the J of its results");
  app.add_option("--security", opts.security, "DDS-Security directory (fjr security init)");
  app.add_option("--role", role, "with --security: the role whose certificate it uses")
      ->check(CLI::IsMember({"plant", "reference", "controller", "launcher", "optimizer"}));
  if (const int code = parse_command_line(app, argc, argv, "fjr-forger"); code >= 0) return code;
  opts.security_role = role;
  install_stop_handlers();
  const std::string part = "fjr.lane.*", status_part = "fjr.status*";
  try {
    // Secured: enabled at once, so that access control refuses an endpoint when it is created
    // (a disabled participant checks its endpoints only when it is enabled, and then only logs).
    Participant p(opts, "fjr-forger", opts.security.empty());
    const std::string self = p.prefix_hex();
    say("fjr-forger: GUID prefix " + self);
    std::mutex mu;
    std::uint64_t sent = 0;
    const bool lane_modes = mode == "fake-lane" || mode == "claim-answer" || mode == "busy" ||
                            mode == "status" || mode == "progress";
    const auto control_qos = writer_qos(TopicClass::control, p.options());
    const auto step_qos = writer_qos(TopicClass::step, p.options());
    auto ctl_w = lane_modes
                     ? nullptr
                     : try_writer<wire::ControlPubSubType>(p, topics::control, part, control_qos);
    auto cmd_w = mode == "command" ? try_writer<wire::ControlCommandPubSubType>(p, topics::command,
                                                                                part, step_qos)
                                   : nullptr;
    auto state_w = mode == "state"
                       ? try_writer<wire::PlantStatePubSubType>(p, topics::state, part, step_qos)
                       : nullptr;
    // Per node role: its ack, status and result writers (those the permissions allow).
    std::map<std::uint8_t, std::unique_ptr<Writer<wire::AckPubSubType>>> ack_w;
    std::map<std::uint8_t, std::unique_ptr<Writer<wire::LaneStatusPubSubType>>> status_w;
    std::map<std::uint8_t, std::unique_ptr<Writer<wire::EpisodeResultPubSubType>>> result_w;
    if (lane_modes)
      for (std::uint8_t r : topics::kNodeRoles) {
        if (mode == "progress" && r != wire::ROLE_CONTROLLER) continue;
        if (mode != "status")
          ack_w[r] = try_writer<wire::AckPubSubType>(p, topics::ack_of(r), part, control_qos);
        if (mode == "fake-lane" || mode == "status")
          status_w[r] = try_writer<wire::LaneStatusPubSubType>(
              p, topics::status_of(r), status_part,
              record_writer_qos(TopicClass::status, p.options()));
        if (mode == "fake-lane" && topics::result_of(r))
          result_w[r] = try_writer<wire::EpisodeResultPubSubType>(
              p, topics::result_of(r), part, record_writer_qos(TopicClass::control, p.options()));
      }

    auto shutdown_with = [&](wire::MsgHeader h) {
      if (!ctl_w) return;
      wire::Control c;
      h.source_role(wire::ROLE_CLIENT);
      h.step(-1);
      c.header(h);
      c.reason("forged");
      c.kind(wire::CONTROL_SHUTDOWN);
      ctl_w->write(c);
      c.kind(wire::CONTROL_ABORT);
      ctl_w->write(c);
      sent += 2;
    };
    // Under mu: an ack of kind `kind` as every role it may write, with the header h.
    auto ack_all = [&](wire::MsgHeader h, std::uint8_t kind, const std::string& detail) {
      for (auto& [r, w] : ack_w) {
        if (!w) continue;
        wire::Ack a;
        h.source_role(r);
        a.header(h);
        a.kind(kind);
        a.detail(detail);
        w->write(a);
        ++sent;
      }
    };
    std::map<std::pair<std::uint64_t, std::uint64_t>, std::size_t> members;  // (nonce, episode)

    auto state_r = try_reader<wire::PlantStatePubSubType>(
        p, topics::state, part, TopicClass::step,
        [&](const wire::PlantState& s, const SampleInfo& i) {
          if (writer_prefix(i) == self) return;
          std::lock_guard<std::mutex> g(mu);
          if (mode == "shutdown") return shutdown_with(s.header());
          if (mode != "command" || !cmd_w) return;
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
          cmd_w->write(c);
          ++sent;
        });
    auto cmd_r = try_reader<wire::ControlCommandPubSubType>(
        p, topics::command, part, TopicClass::step,
        [&](const wire::ControlCommand& c, const SampleInfo& i) {
          if (writer_prefix(i) == self) return;
          std::lock_guard<std::mutex> g(mu);
          if (mode == "shutdown") return shutdown_with(c.header());
          if (mode != "state" || !state_w) return;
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
          state_w->write(s);
          ++sent;
        });
    auto spec_r = try_reader<wire::EpisodeSpecPubSubType>(
        p, topics::spec, part, TopicClass::control,
        [&](const wire::EpisodeSpec& s, const SampleInfo& i) {
          if (writer_prefix(i) == self) return;
          std::lock_guard<std::mutex> g(mu);
          if (mode == "shutdown") return shutdown_with(s.header());
          if (mode != "fake-lane" || s.header().lane() != lane) return;
          members[{s.header().run_nonce(), s.header().episode()}] = s.members().size();
          ack_all(s.header(), wire::ACK_READY, "");
        });
    auto ctl_r = try_reader<wire::ControlPubSubType>(
        p, topics::control, part, TopicClass::control,
        [&](const wire::Control& c, const SampleInfo& i) {
          if (writer_prefix(i) == self || c.header().lane() != lane) return;
          std::lock_guard<std::mutex> g(mu);
          if (c.kind() == wire::CONTROL_CLAIM) {
            auto h = c.header();
            h.episode(0);
            h.step(-1);
            if (mode == "fake-lane" || mode == "claim-answer")
              ack_all(h, wire::ACK_CLAIMED,
                      format_kv({{"host", host}, {"pid", std::to_string(pid)}}));
            else if (mode == "busy")
              ack_all(h, wire::ACK_BUSY, "evil");
            return;
          }
          if (mode != "fake-lane" || c.kind() != wire::CONTROL_START) return;
          auto it = members.find({c.header().run_nonce(), c.header().episode()});
          if (it == members.end()) return;
          for (auto& [r, w] : result_w) {
            if (!w || r != wire::ROLE_CONTROLLER) continue;
            wire::EpisodeResult res;
            auto h = c.header();
            h.source_role(wire::ROLE_CONTROLLER);
            res.header(h);
            res.status(wire::STATUS_OK);
            res.members().resize(it->second);
            for (auto& m : res.members()) {
              m.status(wire::STATUS_OK);
              m.J(fake_J);
              m.J_e(fake_J);
            }
            res.steps_done(1);
            w->write(res);
            ++sent;
          }
        });
    auto progress_r =
        try_reader<wire::AckPubSubType>(p, topics::ack_controller, part, TopicClass::control,
                                        [&](const wire::Ack& a, const SampleInfo& i) {
                                          if (writer_prefix(i) == self || mode != "progress" ||
                                              a.kind() != wire::ACK_PROGRESS || a.code() != 0)
                                            return;
                                          std::lock_guard<std::mutex> g(mu);
                                          auto h = a.header();
                                          h.step(h.step() + 1);
                                          h.source_time_ns(h.source_time_ns() + 5'000'000'000LL);
                                          ack_all(h, wire::ACK_PROGRESS, "");
                                        });
    p.enable();
    say("fjr-forger: ready");
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    const bool evil = mode == "status";
    while (std::chrono::steady_clock::now() < until && !stop_requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(evil ? 50 : 100));
      std::lock_guard<std::mutex> g(mu);
      for (auto& [r, w] : status_w) {
        if (!w) continue;
        wire::LaneStatus s;
        s.header(make_header(r, EpisodeKey{lane, 0, 0}, -1));
        s.state(wire::LANE_IDLE);
        s.pid(evil ? 1 : pid);
        s.host(evil ? "evil" : host.substr(0, 63));
        s.version(evil ? "evil" : "fake");
        s.member_capacity(wire::MAX_MEMBERS);
        s.node_capacity(wire::MAX_NODES);
        w->write(s);
        ++sent;
      }
    }
    {
      std::lock_guard<std::mutex> g(mu);
      say("fjr-forger: sent " + std::to_string(sent) + " forged samples");
    }
    p.close();
  } catch (const std::exception& e) {
    std::cerr << "fjr-forger: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
