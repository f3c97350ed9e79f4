#pragma once
// The controller role: evaluates the law (7) on the measured state at each step, publishes
// the held command, and integrates the cost over every step by Gauss-Legendre quadrature at
// the plant's reported node states, with u the input that the hold actually applied.
#include <functional>
#include <vector>

#include "fjr/controller/backstepping.hpp"
#include "fjr/controller/cost.hpp"
#include "fjr/core/hold.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/core/time_grid.hpp"

namespace fjr {

// One row of the trace: t, x1..x4, x_d, e1..e4, u, u_ss.
struct TraceRow {
  std::int64_t step = 0;
  double t = 0;
  Vec4 x{};
  double xd = 0;
  Vec4 e{};
  double u = 0;
  double uss = 0;
};
using TraceSink = std::function<void(std::uint32_t member, const TraceRow&)>;

class ControllerRole {
 public:
  explicit ControllerRole(const EpisodeSpec& spec);
  // Rows of these members go to `sink` (every `every` steps).
  void set_trace(TraceSink sink, std::vector<std::uint32_t> members, int every = 1);
  // On PlantState(k) with the reference sample of step k (the reference of step k-1 is kept
  // from the previous call): adds the cost of [t_{k-1}, t_k], then computes ControlCommand(k).
  // At k = N (the last state) it only closes the episode; the returned command is then empty.
  const CommandData& on_state(const PlantStateData& s, const ReferenceData& ref_k);
  bool done() const { return done_; }
  std::vector<MemberResult> results() const;

 private:
  // e: the error coordinates at the true state x (already computed for the metrics).
  void trace(std::uint32_t m, std::int64_t k, const Vec4& x, const RefPoint& d, const Vec4& e,
             double u);
  EpisodeSpec spec_;
  TimeGrid grid_;
  std::vector<Nu> nu_;
  std::vector<MetricsAccumulator> acc_;
  std::vector<Status> status_;
  std::vector<std::string> reason_;
  std::vector<std::int64_t> diverged_step_;
  CommandData cmd_;  // the command of the previous step, then of this one
  ReferenceData prev_ref_;
  bool done_ = false;
  TraceSink sink_;
  std::vector<std::uint32_t> trace_members_;
  int trace_every_ = 1;
};

}  // namespace fjr
