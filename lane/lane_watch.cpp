#include "fjr/lane/lane_watch.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "fjr/core/pacing.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

namespace {
constexpr std::size_t kMaxWritersPerRole = 16;  // status writers remembered per role
}  // namespace

struct LaneWatch::Impl {
  Impl(Participant& p, std::uint32_t l, const std::string& scope) : lane(l) {
    for (std::uint8_t role : topics::kNodeRoles)
      status_r.push_back(std::make_unique<Reader<wire::LaneStatusPubSubType>>(
          p, topics::status_of(role), status_partition(scope), TopicClass::status,
          [this, role](const wire::LaneStatus& s, const dds::SampleInfo& i) {
            on_status(s, i, role);
          }));
    ack_r = std::make_unique<Reader<wire::AckPubSubType>>(
        p, topics::ack_controller, lane_partition(l, scope), TopicClass::control,
        [this](const wire::Ack& a, const dds::SampleInfo& i) { on_ack(a, i); });
  }

  struct Expected {
    std::string host;
    std::int32_t pid = 0;
  };

  void on_status(const wire::LaneStatus& s, const dds::SampleInfo& info, std::uint8_t role) {
    if (s.header().lane() != lane) return;
    std::lock_guard<std::mutex> g(mu);
    const std::string w = writer_prefix(info);
    if (s.header().source_role() != role) {
      ++ignored_n;  // the header names another role than the topic's
      return;
    }
    if (auto p = pins.find(role); p != pins.end() && p->second != w) {
      ++ignored_n;
      return;
    }
    const auto e = expected.find(role);
    const bool matches = e != expected.end() && s.pid() == e->second.pid &&
                         s.host().to_string() == status_host(e->second.host);
    if (e != expected.end() && !matches) {
      ++ignored_n;  // not the process the launcher started
      return;
    }
    auto& writers = nodes[role];
    if (!writers.count(w) && writers.size() >= kMaxWritersPerRole) {
      ++ignored_n;
      return;
    }
    const char* r = role_name(role);
    SeenNode& n = writers[w];
    n.role = r;
    n.pid = s.pid();
    n.host = wire_text(s.host());
    n.version = wire_text(s.version());
    n.state = s.state();
    n.last_ns = monotonic_ns();
    ++n.heard;
    n.counters = s.counters();
    n.trusted = pins.count(role) || matches;
    latest[role] = w;
  }

  // Progress acks of the pinned controller: (step, controller's clock) of each new step reached.
  void on_ack(const wire::Ack& a, const dds::SampleInfo& info) {
    const auto& h = a.header();
    if (h.lane() != lane || a.kind() != wire::ACK_PROGRESS || a.code() != 0) return;
    std::lock_guard<std::mutex> g(mu);
    if (nonce == 0 || h.run_nonce() != nonce) return;
    auto p = pins.find(wire::ROLE_CONTROLLER);
    if (h.source_role() != wire::ROLE_CONTROLLER || p == pins.end() ||
        p->second != writer_prefix(info)) {
      ++ignored_n;
      return;
    }
    auto& v = progress[h.episode()];
    if (v.empty() || h.step() > v.back().first) v.emplace_back(h.step(), h.source_time_ns());
  }

  std::uint32_t lane;
  mutable std::mutex mu;
  // Per role: the latest status of each writer, and the writer heard last.
  std::map<std::uint8_t, std::map<std::string, SeenNode>> nodes;
  std::map<std::uint8_t, std::string> latest;
  std::map<std::uint8_t, Expected> expected;
  std::map<std::uint8_t, std::string> pins;  // GUID prefix of each claimed node
  std::uint64_t ignored_n = 0;
  std::uint64_t nonce = 0;
  std::map<std::uint64_t, std::vector<std::pair<std::int64_t, std::int64_t>>> progress;
  // Last: they go first.
  std::vector<std::unique_ptr<Reader<wire::LaneStatusPubSubType>>> status_r;
  std::unique_ptr<Reader<wire::AckPubSubType>> ack_r;
};

LaneWatch::LaneWatch(Participant& p, std::uint32_t lane, const std::string& scope)
    : impl_(std::make_unique<Impl>(p, lane, scope)) {}
LaneWatch::~LaneWatch() = default;

std::optional<SeenNode> LaneWatch::node(const std::string& role) const {
  std::lock_guard<std::mutex> g(impl_->mu);
  for (std::uint8_t r : topics::kNodeRoles) {
    if (role != role_name(r)) continue;
    auto it = impl_->nodes.find(r);
    if (it == impl_->nodes.end()) return std::nullopt;
    // Pinned: that writer only. Otherwise the writer heard last (every stored one matched the
    // expected process, if any).
    std::string w;
    if (auto p = impl_->pins.find(r); p != impl_->pins.end())
      w = p->second;
    else if (auto l = impl_->latest.find(r); l != impl_->latest.end())
      w = l->second;
    auto n = it->second.find(w);
    if (n == it->second.end()) return std::nullopt;
    return n->second;
  }
  return std::nullopt;
}

void LaneWatch::track_nonce(std::uint64_t nonce) {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->nonce = nonce;
}

void LaneWatch::expect(std::uint8_t role, const std::string& host, std::int32_t pid) {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->expected[role] = Impl::Expected{host, pid};
}

void LaneWatch::pin(const std::vector<LanePeer>& peers) {
  std::lock_guard<std::mutex> g(impl_->mu);
  for (const auto& p : peers) {
    impl_->pins[p.role] = p.guid_prefix;
    // Only the pinned writer's status is kept.
    auto& writers = impl_->nodes[p.role];
    for (auto it = writers.begin(); it != writers.end();)
      it = it->first == p.guid_prefix ? std::next(it) : writers.erase(it);
    for (auto& [w, n] : writers) n.trusted = true;
  }
}

std::uint64_t LaneWatch::ignored() const {
  std::lock_guard<std::mutex> g(impl_->mu);
  return impl_->ignored_n;
}

StepTimes LaneWatch::step_times() const {
  std::vector<double> per_step;  // µs
  {
    std::lock_guard<std::mutex> g(impl_->mu);
    for (const auto& [ep, v] : impl_->progress)
      for (std::size_t i = 1; i < v.size(); ++i) {
        const std::int64_t steps = v[i].first - v[i - 1].first;
        if (steps > 0)
          per_step.push_back(static_cast<double>(v[i].second - v[i - 1].second) * 1e-3 /
                             static_cast<double>(steps));
      }
  }
  StepTimes t;
  t.blocks = per_step.size();
  if (per_step.empty()) return t;
  std::sort(per_step.begin(), per_step.end());
  t.median_us = quantile(per_step, 0.5);  // nearest rank (core/fjr/core/pacing.hpp)
  t.p99_us = quantile(per_step, 0.99);
  return t;
}

std::string describe_node(const SeenNode& n, std::uint32_t lane) {
  return n.role + " of lane " + std::to_string(lane) + " (pid " + std::to_string(n.pid) +
         " on host " + (n.host.empty() ? "?" : n.host) + ")";
}

}  // namespace fjr
