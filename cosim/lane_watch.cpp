#include "fjr/cosim/lane_watch.hpp"

#include <algorithm>
#include <cmath>

#include "fjr/cosim/node.hpp"
#include "fjr/cosim/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

struct LaneWatch::Impl {
  Impl(Participant& p, std::uint32_t l, const std::string& scope)
      : lane(l),
        status_r(p, topics::status, status_partition(scope), TopicClass::status,
                 [this](const wire::LaneStatus& s, const dds::SampleInfo&) { on_status(s); }),
        ack_r(p, topics::ack, lane_partition(l, scope), TopicClass::control,
              [this](const wire::Ack& a, const dds::SampleInfo&) { on_ack(a); }) {}

  void on_status(const wire::LaneStatus& s) {
    if (s.header().lane() != lane) return;
    if (!is_node_role(s.header().source_role())) return;
    const char* r = role_name(s.header().source_role());
    std::lock_guard<std::mutex> g(mu);
    SeenNode& n = nodes[r];
    n.role = r;
    n.pid = s.pid();
    n.host = wire_text(s.host());
    n.version = wire_text(s.version());
    n.state = s.state();
    n.last_ns = monotonic_ns();
    ++n.heard;
    n.counters = s.counters();
  }

  // Progress acks of the controller: (step, controller's clock) of each new step reached.
  void on_ack(const wire::Ack& a) {
    const auto& h = a.header();
    if (h.lane() != lane || h.source_role() != wire::ROLE_CONTROLLER ||
        a.kind() != wire::ACK_PROGRESS || a.code() != 0)
      return;
    std::lock_guard<std::mutex> g(mu);
    if (nonce == 0 || h.run_nonce() != nonce) return;
    auto& v = progress[h.episode()];
    if (v.empty() || h.step() > v.back().first) v.emplace_back(h.step(), h.source_time_ns());
  }

  std::uint32_t lane;
  mutable std::mutex mu;
  std::map<std::string, SeenNode> nodes;
  std::uint64_t nonce = 0;
  std::map<std::uint64_t, std::vector<std::pair<std::int64_t, std::int64_t>>> progress;
  Reader<wire::LaneStatusPubSubType> status_r;
  Reader<wire::AckPubSubType> ack_r;
};

LaneWatch::LaneWatch(Participant& p, std::uint32_t lane, const std::string& scope)
    : impl_(std::make_unique<Impl>(p, lane, scope)) {}
LaneWatch::~LaneWatch() = default;

std::optional<SeenNode> LaneWatch::node(const std::string& role) const {
  std::lock_guard<std::mutex> g(impl_->mu);
  auto it = impl_->nodes.find(role);
  if (it == impl_->nodes.end()) return std::nullopt;
  return it->second;
}

void LaneWatch::track_nonce(std::uint64_t nonce) {
  std::lock_guard<std::mutex> g(impl_->mu);
  impl_->nonce = nonce;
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
  // Nearest-rank percentiles: the ceil(q n)-th smallest value.
  auto rank = [&](double q) {
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(per_step.size())));
    return per_step[std::min(per_step.size(), std::max<std::size_t>(k, 1)) - 1];
  };
  t.median_us = rank(0.5);
  t.p99_us = rank(0.99);
  return t;
}

std::string describe_node(const SeenNode& n, std::uint32_t lane) {
  return n.role + " of lane " + std::to_string(lane) + " (pid " + std::to_string(n.pid) +
         " on host " + (n.host.empty() ? "?" : n.host) + ")";
}

}  // namespace fjr
