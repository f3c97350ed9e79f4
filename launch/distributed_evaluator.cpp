#include "fjr/launch/distributed_evaluator.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <set>
#include <sstream>
#include <thread>

#include "fjr/core/pacing.hpp"
#include "fjr/lane/node.hpp"
#include "fjr/wire/wire_convert.hpp"
#include "fjrPubSubTypes.h"

namespace fjr {

namespace {

constexpr std::array<std::uint8_t, 3> kRoles = {wire::ROLE_PLANT, wire::ROLE_REFERENCE,
                                                wire::ROLE_CONTROLLER};

std::string interrupted_reason() {
  const int sig = stop_signal();
  const char* n = sig ? sigabbrev_np(sig) : nullptr;
  return "interrupted by signal " + std::to_string(sig) + (n ? std::string(" (SIG") + n + ")" : "");
}

// A failure of the lane (not of the gains): the episode may succeed elsewhere.
bool lane_failure(const EpisodeOutcome& o, std::string* reason) {
  for (const auto& m : o.members)
    if (m.status == Status::peer_lost || m.status == Status::timeout ||
        m.status == Status::rejected) {
      if (reason) *reason = m.reason;
      return true;
    }
  return false;
}

}  // namespace

struct DistributedEvaluator::Impl {
  struct Seen {
    std::int64_t last_ns = 0;
    std::int32_t pid = 0;
    std::uint8_t state = wire::LANE_IDLE;
  };
  struct Lane {
    std::uint32_t id = 0;
    std::unique_ptr<LaneClient> client;
    bool dead = false;
    std::int64_t dead_since_ns = 0;
    std::string dead_reason;
  };

  Impl(const DdsOptions& dds, const DistributedEvaluatorOptions& o)
      : opt(o), p(dds, "fjr-optimizer", true) {
    for (std::uint8_t role : kRoles)
      status_r.push_back(std::make_unique<Reader<wire::LaneStatusPubSubType>>(
          p, topics::status_of(role), status_partition(opt.scope), TopicClass::status,
          [this, role](const wire::LaneStatus& s, const dds::SampleInfo& i) {
            on_status(s, i, role);
          }));
    for (auto id : opt.prepare_lanes)
      if (in_range(id)) add_lane(id);
    p.enable();  // every endpoint exists: announce them all at once
  }
  ~Impl() {
    // Entities first (their listeners live in the readers below), then the readers.
    p.close();
  }

  DistributedEvaluatorOptions opt;
  Participant p;
  std::vector<std::unique_ptr<Reader<wire::LaneStatusPubSubType>>> status_r;

  mutable std::mutex seen_mu;  // guards seen, pinned and the status counts below
  std::map<std::uint32_t, std::map<std::uint8_t, Seen>> seen;
  // The claimed participants of each lane (LaneClient::on_claimed): their status only.
  std::map<std::uint32_t, std::map<std::uint8_t, std::string>> pinned;
  std::uint64_t status_out_of_range = 0;  // a lane id the optimiser did not ask for
  std::uint64_t status_foreign = 0;       // not the started process, not the pinned participant
  std::uint64_t status_wrong_role = 0;    // a header naming another role than the topic's
  std::set<std::string> logged;           // (lane, writer) already named in the log

  mutable std::mutex lanes_mu;  // guards lanes' dead flags and the counters
  std::map<std::uint32_t, Lane> lanes;
  std::uint64_t runs = 0, reruns = 0;
  double sum_ready_s = 0, sum_loop_s = 0, sum_wall_s = 0;  // over all runs
  std::vector<std::int64_t> step_median_ns;                // each run's median step
  std::size_t rr = 0;  // round-robin offset over the usable lanes

  void log(const std::string& m) const {
    if (opt.log) *opt.log << "fjr-optimizer: " << m << "\n" << std::flush;
  }

  bool in_range(std::uint32_t lane) const {
    return lane < static_cast<std::uint32_t>(std::max(1, opt.expected_lanes));
  }

  // Under seen_mu: names an ignored writer in the log, once per lane and writer, at most 8.
  void log_ignored(std::uint32_t lane, std::uint8_t role, const dds::SampleInfo& info,
                   const std::string& why) {
    const std::string key = std::to_string(lane) + "/" + writer_guid_text(info);
    if (logged.size() >= 8 || !logged.insert(key).second) return;
    log("ignoring the lane status of the " + std::string(role_name(role)) + " of lane " +
        std::to_string(lane) + " from writer " + writer_guid_text(info) + ": " + why);
  }

  void on_status(const wire::LaneStatus& s, const dds::SampleInfo& info, std::uint8_t role) {
    const std::uint32_t lane = s.header().lane();
    std::lock_guard<std::mutex> g(seen_mu);
    if (s.header().source_role() != role) {
      ++status_wrong_role;
      return;
    }
    if (!in_range(lane)) {
      ++status_out_of_range;
      log_ignored(lane, role, info,
                  "not a lane this optimiser asked for (lanes 0.." +
                      std::to_string(std::max(1, opt.expected_lanes) - 1) + ")");
      return;
    }
    if (auto pl = pinned.find(lane); pl != pinned.end()) {
      if (auto pr = pl->second.find(role);
          pr != pl->second.end() && pr->second != writer_prefix(info)) {
        ++status_foreign;
        log_ignored(lane, role, info, "not the participant claimed for it (" + pr->second + ")");
        return;
      }
    } else if (auto el = opt.expected_nodes.find(lane); el != opt.expected_nodes.end()) {
      if (auto er = el->second.find(role);
          er != el->second.end() &&
          (s.pid() != er->second.pid || s.host().to_string() != status_host(er->second.host))) {
        ++status_foreign;
        log_ignored(lane, role, info,
                    "not the process started for it (pid " + std::to_string(er->second.pid) +
                        " on " + er->second.host + ")");
        return;
      }
    }
    Seen& e = seen[lane][role];
    e.last_ns = monotonic_ns();
    e.pid = s.pid();
    e.state = s.state();
  }

  // Empty when all three nodes of the lane announced themselves (not stopping) since `since`
  // and within status_loss_s; else what is missing.
  std::string lane_missing(std::uint32_t id, std::int64_t since = 0) const {
    const std::int64_t now = monotonic_ns();
    std::lock_guard<std::mutex> g(seen_mu);
    auto it = seen.find(id);
    std::string missing;
    for (auto r : kRoles) {
      std::string why;
      if (it == seen.end() || !it->second.count(r)) {
        why = "never announced";
      } else {
        const Seen& e = it->second.at(r);
        if (e.state == wire::LANE_STOPPING)
          why = "stopping";
        else if (static_cast<double>(now - e.last_ns) * 1e-9 > opt.timeouts.status_loss_s)
          why = "(pid " + std::to_string(e.pid) + ") silent on the status topic for " +
                std::to_string(static_cast<double>(now - e.last_ns) * 1e-9).substr(0, 4) + " s";
        else if (e.last_ns <= since)
          why = "(pid " + std::to_string(e.pid) + ") not heard again";
      }
      if (!why.empty())
        missing += std::string(missing.empty() ? "" : "; ") + role_name(r) + " of lane " +
                   std::to_string(id) + " " + why;
    }
    return missing;
  }

  std::vector<std::uint32_t> announced_live() const {
    std::vector<std::uint32_t> ids;
    {
      std::lock_guard<std::mutex> g(seen_mu);
      for (const auto& [id, roles] : seen) ids.push_back(id);
    }
    std::vector<std::uint32_t> live;
    for (auto id : ids)
      if (lane_missing(id).empty()) live.push_back(id);
    return live;
  }

  // Caller's thread only (creates entities).
  Lane& add_lane(std::uint32_t id) {
    auto it = lanes.find(id);
    if (it != lanes.end()) return it->second;
    Lane l;
    l.id = id;
    l.client = std::make_unique<LaneClient>(p, id, opt.scope);
    if (auto e = opt.expected_nodes.find(id); e != opt.expected_nodes.end())
      for (const auto& [role, node] : e->second) l.client->expect(role, node);
    // From the claim on, the lane's status counts only from its pinned participants.
    l.client->on_claimed([this, id](const std::vector<LanePeer>& peers) {
      std::lock_guard<std::mutex> g(seen_mu);
      auto& pins = pinned[id];
      for (const auto& pr : peers) pins[pr.role] = pr.guid_prefix;
    });
    return lanes.emplace(id, std::move(l)).first->second;
  }

  // Creates clients for newly live lanes; returns the lanes to use now.
  std::vector<Lane*> usable_lanes() {
    for (auto id : announced_live()) {
      if (!in_range(id)) continue;  // (on_status keeps them out of `seen` already)
      std::lock_guard<std::mutex> g(lanes_mu);
      if (!lanes.count(id)) {
        add_lane(id);
        log("lane " + std::to_string(id) + " is live");
      }
    }
    std::vector<Lane*> use;
    std::lock_guard<std::mutex> g(lanes_mu);
    for (auto& [id, l] : lanes)
      if (!l.dead && lane_missing(id).empty()) use.push_back(&l);
    return use;
  }

  // The last resort: a dead lane whose three nodes all announced themselves after the failure.
  Lane* revivable_lane() {
    const auto until = std::chrono::steady_clock::now() +
                       std::chrono::duration<double>(opt.timeouts.status_loss_s);
    while (std::chrono::steady_clock::now() < until && !stop_requested()) {
      {
        std::lock_guard<std::mutex> g(lanes_mu);
        for (auto& [id, l] : lanes)
          if (l.dead && lane_missing(id, l.dead_since_ns).empty()) {
            l.dead = false;
            log("lane " + std::to_string(id) +
                " announces all its nodes again: trying it once more");
            return &l;
          }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return nullptr;
  }

  int live_count() const {
    std::lock_guard<std::mutex> g(lanes_mu);
    int n = 0;
    for (const auto& [id, l] : lanes)
      if (!l.dead && lane_missing(id).empty()) ++n;
    return n;
  }

  ClientRunOptions run_options(std::uint32_t lane) const {
    ClientRunOptions co;
    co.timeouts = opt.timeouts;
    co.trace_every = 0;
    co.check = [this, lane](Status& st) -> std::string {
      if (stop_requested()) {
        st = Status::timeout;
        return interrupted_reason();
      }
      // A node that stopped announcing itself (killed, or stopping) ends the episode early,
      // also during the ready barrier, where the lane client itself would wait for its timeout.
      std::string missing = lane_missing(lane);
      if (!missing.empty()) {
        st = Status::peer_lost;
        return missing;
      }
      return "";
    };
    return co;
  }

  // One unit of work: members [first, first + spec.members.size()) of episode `ep`.
  struct Part {
    std::size_t ep = 0, first = 0;
    EpisodeSpec spec;
  };

  // Splits the batch into parts: where there are more usable lanes than episodes, an
  // ensemble's members are spread over several lanes (a member's bits do not depend on which
  // members share its episode: each has its own integrator and random streams keyed by its seed).
  std::vector<Part> make_parts(const std::vector<EpisodeSpec>& eps, std::size_t lanes_n) const {
    std::vector<Part> parts;
    const std::size_t n = eps.size();
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t B = eps[i].members.size();
      std::size_t k = 1;
      if (opt.split_ensembles && lanes_n > n && B > 1)
        k = std::min<std::size_t>(B, std::max<std::size_t>(1, lanes_n / n));
      if (opt.max_members_per_episode > 0) {
        const auto cap = static_cast<std::size_t>(opt.max_members_per_episode);
        k = std::max(k, (B + cap - 1) / cap);
      }
      std::size_t first = 0;
      for (std::size_t j = 0; j < k; ++j) {
        const std::size_t cnt = B / k + (j < B % k ? 1 : 0);
        Part p;
        p.ep = i;
        p.first = first;
        p.spec = eps[i];
        if (k > 1)
          p.spec.members.assign(eps[i].members.begin() + static_cast<std::ptrdiff_t>(first),
                                eps[i].members.begin() + static_cast<std::ptrdiff_t>(first + cnt));
        parts.push_back(std::move(p));
        first += cnt;
      }
    }
    return parts;
  }

  // One run of a lane's client: the timing sums.
  void count_run(const ClientRunStats& cs, const EpisodeOutcome& o, bool rerun) {
    std::lock_guard<std::mutex> g(lanes_mu);
    ++runs;
    if (rerun) ++reruns;
    sum_ready_s += cs.ready_s;
    sum_loop_s += cs.loop_wall_s;
    if (cs.step_median_ns > 0) step_median_ns.push_back(cs.step_median_ns);
    sum_wall_s += o.wall_s;
  }
  void mark_dead(Lane& lane, const std::string& why) {
    std::lock_guard<std::mutex> g(lanes_mu);
    lane.dead = true;
    lane.dead_since_ns = monotonic_ns();
    lane.dead_reason = why;
  }

  std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& eps) {
    const std::size_t n = eps.size();
    std::vector<EpisodeOutcome> out(n);
    if (n == 0) return out;
    std::vector<Lane*> use = usable_lanes();
    const std::vector<Part> parts = make_parts(eps, use.size());
    const std::size_t np = parts.size();
    std::vector<EpisodeOutcome> pout(np);
    std::vector<bool> done(np, false);
    std::vector<int> attempts(np, 0);
    std::vector<std::string> last_reason(np);
    std::deque<std::size_t> pending;
    for (std::size_t i = 0; i < np; ++i) pending.push_back(i);

    std::mutex mu;
    std::condition_variable cv;
    int inflight = 0;
    bool interrupted = false;

    auto worker = [&](Lane* lane) {
      std::unique_lock<std::mutex> lk(mu);
      for (;;) {
        cv.wait(lk, [&] { return !pending.empty() || inflight == 0 || interrupted; });
        if (pending.empty() || interrupted) return;
        const std::size_t i = pending.front();
        pending.pop_front();
        ++inflight;
        ++attempts[i];
        const bool rerun = attempts[i] > 1;
        lk.unlock();
        if (rerun)
          log("re-running an episode on lane " + std::to_string(lane->id) + " (run " +
              std::to_string(attempts[i]) + " of at most " + std::to_string(opt.max_attempts) +
              ")");
        ClientRunStats cs;
        EpisodeOutcome o = lane->client->run(parts[i].spec, {}, run_options(lane->id), &cs);
        count_run(cs, o, rerun);
        lk.lock();
        --inflight;
        std::string why;
        const std::size_t B = parts[i].spec.members.size();
        if (stop_requested()) {
          interrupted = true;
          pout[i] = lane_failure(o, nullptr)
                        ? failed_outcome(B, Status::timeout, interrupted_reason())
                        : std::move(o);
          done[i] = true;
          cv.notify_all();
          return;
        }
        if (!lane_failure(o, &why)) {
          pout[i] = std::move(o);
          done[i] = true;
          cv.notify_all();
          continue;
        }
        // The lane failed: it is dead; the work goes back to the queue if it may run again.
        mark_dead(*lane, why);
        log("lane " + std::to_string(lane->id) + " failed: " + why);
        last_reason[i] = "lane " + std::to_string(lane->id) + ": " + why;
        if (attempts[i] < opt.max_attempts) {
          pending.push_front(i);
        } else {
          pout[i] = failed_outcome(B, Status::peer_lost,
                                   "episode failed on " + std::to_string(attempts[i]) +
                                       " runs; last: " + last_reason[i]);
          done[i] = true;
        }
        cv.notify_all();
        return;  // this lane takes no more work
      }
    };

    for (bool first = true;; first = false) {
      if (!first) use = usable_lanes();
      if (use.empty()) {
        if (Lane* l = revivable_lane()) use.push_back(l);
      }
      if (use.empty() || stop_requested()) break;
      // Round robin over the lanes, so that every lane takes its share of single episodes.
      std::rotate(use.begin(), use.begin() + static_cast<std::ptrdiff_t>(rr % use.size()),
                  use.end());
      ++rr;
      if (use.size() == 1 || pending.size() == 1) {
        worker(use[0]);  // one lane or one unit of work: no thread
      } else {
        std::vector<std::thread> threads;
        for (Lane* l : use) threads.emplace_back(worker, l);
        for (auto& t : threads) t.join();
      }
      if (pending.empty() || interrupted) break;
    }
    for (std::size_t i = 0; i < np; ++i) {
      if (done[i]) continue;
      const std::size_t B = parts[i].spec.members.size();
      if (stop_requested()) {
        pout[i] = failed_outcome(B, Status::timeout, interrupted_reason());
      } else {
        std::string why = "no live lane";
        const std::string dead = dead_text();
        if (!dead.empty()) why += " (" + dead + ")";
        pout[i] = failed_outcome(B, Status::peer_lost, why);
      }
    }
    // The parts back into their episodes, members in order.
    for (std::size_t i = 0; i < np; ++i) {
      EpisodeOutcome& o = out[parts[i].ep];
      for (auto& m : pout[i].members) o.members.push_back(std::move(m));
      o.wall_s = std::max(o.wall_s, pout[i].wall_s);
      o.integrator_steps += pout[i].integrator_steps;
    }
    return out;
  }

  std::string dead_text() const {
    std::lock_guard<std::mutex> g(lanes_mu);
    std::string s;
    for (const auto& [id, l] : lanes)
      if (l.dead)
        s += (s.empty() ? "" : "; ") + std::string("lane ") + std::to_string(id) + ": " +
             l.dead_reason;
    if (lanes.empty()) s = "no lane has announced itself";
    return s;
  }
};

DistributedEvaluator::DistributedEvaluator(const DdsOptions& dds,
                                           const DistributedEvaluatorOptions& opt)
    : impl_(std::make_unique<Impl>(dds, opt)) {}

DistributedEvaluator::~DistributedEvaluator() = default;

int DistributedEvaluator::discover() {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const auto until = t0 + std::chrono::duration<double>(m.opt.discovery_timeout_s);
  std::size_t live = 0;
  while (!stop_requested()) {
    live = m.announced_live().size();
    if (static_cast<int>(live) >= m.opt.expected_lanes || std::chrono::steady_clock::now() >= until)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (stop_requested()) throw DdsError("lane discovery " + interrupted_reason());
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (live == 0) {
    std::string seen;
    {
      std::lock_guard<std::mutex> g(m.seen_mu);
      for (const auto& [id, roles] : m.seen) seen += " " + std::to_string(id);
    }
    std::string why;
    for (std::uint32_t id = 0; id < static_cast<std::uint32_t>(std::max(1, m.opt.expected_lanes));
         ++id)
      why += (why.empty() ? "" : "; ") + m.lane_missing(id);
    throw DdsError("no live lane on DDS domain " + std::to_string(m.p.options().domain_id) +
                   " after " + std::to_string(took).substr(0, 4) + " s (" + why + ")");
  }
  m.usable_lanes();  // creates the clients of every live lane
  std::ostringstream ids;
  for (auto id : live_lane_ids()) ids << " " << id;
  m.log(std::to_string(live) + " live lane(s) of " + std::to_string(m.opt.expected_lanes) +
        " expected after " + std::to_string(took).substr(0, 4) + " s: lane(s)" + ids.str());
  return static_cast<int>(live);
}

std::vector<EpisodeOutcome> DistributedEvaluator::run(const std::vector<EpisodeSpec>& episodes) {
  return impl_->run(episodes);
}

int DistributedEvaluator::lanes() const {
  return impl_->live_count();
}

std::vector<std::uint32_t> DistributedEvaluator::live_lane_ids() const {
  std::vector<std::uint32_t> v;
  std::lock_guard<std::mutex> g(impl_->lanes_mu);
  for (const auto& [id, l] : impl_->lanes)
    if (!l.dead && impl_->lane_missing(id).empty()) v.push_back(id);
  return v;
}

std::uint64_t DistributedEvaluator::episodes_run() const {
  std::lock_guard<std::mutex> g(impl_->lanes_mu);
  return impl_->runs;
}

std::string DistributedEvaluator::timing_text() const {
  std::lock_guard<std::mutex> g(impl_->lanes_mu);
  const double n = impl_->runs > 0 ? static_cast<double>(impl_->runs) : 1.0;
  std::vector<std::int64_t> med = impl_->step_median_ns;
  std::sort(med.begin(), med.end());
  char b[320];
  std::snprintf(b, sizeof b,
                "per lane run: %.1f ms in all, %.1f ms to ready, %.1f ms stepping (controller), "
                "%.1f us per step (median of the runs' median steps)",
                1e3 * impl_->sum_wall_s / n, 1e3 * impl_->sum_ready_s / n,
                1e3 * impl_->sum_loop_s / n, 1e-3 * static_cast<double>(quantile(med, 0.5)));
  return b;
}

std::vector<std::pair<std::string, std::uint64_t>> DistributedEvaluator::ignored() const {
  ClientIgnored c;
  {
    std::lock_guard<std::mutex> g(impl_->lanes_mu);
    for (const auto& [id, l] : impl_->lanes) {
      const ClientIgnored x = l.client->ignored();
      c.claim_answers += x.claim_answers;
      c.acks += x.acks;
      c.results += x.results;
      c.trace += x.trace;
      c.status += x.status;
      c.wrong_role += x.wrong_role;
    }
  }
  std::lock_guard<std::mutex> g(impl_->seen_mu);
  return {{"lane_status_other_lanes", impl_->status_out_of_range},
          {"lane_status_foreign", impl_->status_foreign},
          {"lane_status_wrong_role", impl_->status_wrong_role},
          {"claim_answers", c.claim_answers},
          {"acks", c.acks},
          {"results", c.results},
          {"trace", c.trace},
          {"client_status", c.status},
          {"client_wrong_role", c.wrong_role},
          {"malformed", impl_->p.malformed()->count()}};  // dropped undecoded (docs/wire.md)
}

std::string DistributedEvaluator::ignored_text() const {
  std::uint64_t total = 0;
  std::string parts;
  for (const auto& [what, n] : ignored()) {
    total += n;
    if (n > 0) parts += (parts.empty() ? "" : ", ") + what + " " + std::to_string(n);
  }
  return std::to_string(total) + " sample(s) ignored from participants that are not the lanes' " +
         "nodes" + (parts.empty() ? std::string() : " (" + parts + ")");
}

std::uint64_t DistributedEvaluator::reruns() const {
  std::lock_guard<std::mutex> g(impl_->lanes_mu);
  return impl_->reruns;
}

void DistributedEvaluator::release_lanes() {
  std::lock_guard<std::mutex> g(impl_->lanes_mu);
  for (auto& [id, l] : impl_->lanes) l.client->release();
}

void DistributedEvaluator::shutdown_lanes(double wait_s) {
  Impl& m = *impl_;
  std::vector<std::uint32_t> ids;
  {
    std::lock_guard<std::mutex> g(m.lanes_mu);
    for (auto& [id, l] : m.lanes) {
      l.client->shutdown_lane();
      ids.push_back(id);
    }
  }
  // Until every node of those lanes said it is stopping (or went silent), at most wait_s.
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (std::chrono::steady_clock::now() < until) {
    bool all = true;
    {
      const std::int64_t now = monotonic_ns();
      std::lock_guard<std::mutex> g(m.seen_mu);
      for (auto id : ids) {
        auto it = m.seen.find(id);
        if (it == m.seen.end()) continue;
        for (const auto& [r, e] : it->second)
          if (e.state != wire::LANE_STOPPING &&
              static_cast<double>(now - e.last_ns) * 1e-9 < m.opt.timeouts.status_loss_s)
            all = false;
      }
    }
    if (all) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

}  // namespace fjr
