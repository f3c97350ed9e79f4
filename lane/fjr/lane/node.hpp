#pragma once
// The node side of the lane protocol (see lane.hpp for the message sequence): what every role
// node does the same way. A Node owns the participant, answers EpisodeSpec (accept or refuse,
// then Ack(ready) once its endpoints are matched: the ready barrier), obeys Control (start,
// stop, abort, shutdown), announces itself on the status topic every 250 ms and runs the role's
// tick while an episode steps. The role adapters (plant_node.cpp, reference_node.cpp,
// controller_node.cpp) add their per-step endpoints and the role's logic.
//
// Trust (docs/wire.md, "Who a lane obeys"): EpisodeSpec and every Control, SHUTDOWN
// included, are obeyed only when their writer's participant is the owner (--owner, or the
// client whose claim made it the owner); per-step samples only when their writer is the
// participant pinned for its role by Control(start). A sample with a matching header from any
// other writer is forged: counted, and the episode ends `rejected` naming that writer.
//
// Threads: the reader callbacks (Fast DDS receive threads) and the node's loop share the
// state below under mu_; the adapters' callbacks lock it too.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "fjr.h"
#include "fjr/core/spec.hpp"
#include "fjr/core/text.hpp"  // secs
#include "fjr/dds/dds.hpp"
#include "fjr/lane/lane.hpp"
#include "fjr/lane/timeouts.hpp"
#include "fjr/wire/lane_identity.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

std::uint8_t wire_role(NodeRole r);
const char* role_name(std::uint8_t wire_role);  // "plant", ..., "client", "unknown role"
// True for the three node roles (plant, reference, controller).
bool is_node_role(std::uint8_t wire_role);
std::string host_name();
// A host name as LaneStatus.host carries it (string<64>: at most 63 bytes are sent, cut at a
// character boundary by safe_text, so that a comparison with what arrives matches).
inline std::string status_host(const std::string& host) {
  return safe_text(host, 63);
}

class Node {
 public:
  Node(NodeRole role, const NodeOptions& opt);
  virtual ~Node() = default;
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  // Serves episodes until Control(shutdown) or a stop signal; returns the exit code: 0 after
  // the owner's shutdown, stopped_exit_code(signal) (128 + signal) after a stop signal.
  int run();

 protected:
  virtual bool connected() const = 0;  // the role's endpoints are matched: ready may be sent
  virtual std::string match_text() const = 0;
  virtual void on_new_episode(const wire::EpisodeSpec& w) = 0;  // may throw: refused
  virtual void on_start(std::int64_t now) = 0;
  virtual void tick(std::int64_t now) = 0;  // every ms while the episode steps
  virtual void on_abort() {}
  // A forged sample (message names it): by default Ack(aborted, code 1) to the client, which
  // ends the episode `rejected`, and the node drops the episode.
  virtual void on_forged(const std::string& message);

  // A per-step sample of this episode (header already accepted) from `info`'s writer: true
  // when that writer is the participant pinned for `role`. Before Control(start) brings the
  // pins, the writer is noted and checked then. Otherwise the sample is forged (on_forged).
  // topic and step name the sample in the message ("ControlCommand", 12).
  bool from_peer(std::uint8_t role, const dds::SampleInfo& info, const char* topic,
                 std::int64_t step);
  // After Control(start): true when `info`'s writer is the participant pinned for `role`.
  // Otherwise the sample is counted as forged (LaneStatus.header.flags) and ignored, the first
  // of the episode named in the log, and the episode goes on: for an input no result depends
  // on (the reference's Ack(progress) only paces its stream), so that a forgery cannot stop a
  // run through it.
  bool pinned_peer(std::uint8_t role, const dds::SampleInfo& info, const char* topic,
                   std::int64_t step);

  void log(const std::string& m) const;
  // Common checks of a per-episode sample; counts and returns false when it is not ours.
  bool accept_header(const wire::MsgHeader& h);
  void send_ack(std::uint8_t kind, const EpisodeKey& key, std::int64_t step, std::int64_t code,
                const std::string& detail);
  void end_episode() { finished_ = true; }
  // cnt_ with the samples every reader of the participant dropped undecoded (dds.hpp) added
  // to malformed. Called with mu_ held.
  wire::CounterSet counters_now() const;
  std::string lane_text() const { return "lane " + std::to_string(opt_.lane); }

  NodeOptions opt_;
  NodeRole role_;
  std::uint8_t wrole_;
  Timeouts timeouts_;  // step_s from the episode's spec
  Participant p_;
  std::string part_;
  std::mutex mu_;
  wire::CounterSet cnt_;
  EpisodeKey key_{};
  bool have_episode_ = false, ready_sent_ = false, started_ = false, finished_ = false;
  bool shutdown_ = false;
  std::int64_t last_diag_ = 0;
  EpisodeSpec spec_;
  std::vector<std::uint32_t> trace_members_;
  int trace_every_ = 0;
  int observers_ = 0;  // foreign recorders our step/trace writers must also match (docs/wire.md)
  Writer<wire::AckPubSubType> ack_w_;
  Writer<wire::LaneStatusPubSubType> status_w_;

 private:
  void try_ready();
  void on_spec(const wire::EpisodeSpec& w, const dds::SampleInfo& info);
  void on_control(const wire::Control& c, const dds::SampleInfo& info);
  void on_claim(const wire::Control& c, const dds::SampleInfo& info);
  void on_owner_unmatched(const std::string& prefix);
  void publish_status(std::uint8_t forced);
  const std::string& pin_of(std::uint8_t role) const;

  // Ownership.
  std::string owner_;         // GUID prefix (hex) of the owning client; empty: free
  bool owner_fixed_ = false;  // --owner: never freed, never changes
  std::string owner_text_;    // "client nonce N (host H, pid P, GUID prefix X)"
  // Pinned peers of the running episode (from Control(start)).
  LanePins pins_;
  bool pinned_ = false;
  struct Unverified {
    std::uint8_t role;
    std::string prefix, guid, what;
  };
  std::vector<Unverified> unverified_;  // per-step writers seen before the pins
  std::uint64_t forged_ = 0;
  bool forged_logged_ = false;  // pinned_peer: one log line per episode

  std::unique_ptr<Reader<wire::EpisodeSpecPubSubType>> spec_r_;
  std::unique_ptr<Reader<wire::ControlPubSubType>> ctl_r_;
};

// The role adapters.
std::unique_ptr<Node> make_plant_node(const NodeOptions& o);
std::unique_ptr<Node> make_reference_node(const NodeOptions& o);
std::unique_ptr<Node> make_controller_node(const NodeOptions& o);

}  // namespace fjr
