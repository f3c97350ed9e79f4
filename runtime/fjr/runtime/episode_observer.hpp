#pragma once
// The episode observer: what an episode is judged by, from the samples of any runner.
//   J = J_e + R int_0^T (u - u_ss)^2 dt,  J_e = int_0^T e^T Q e dt  (eq. 9),
// the tube times (the last t at which |e_i| > radius), max |e_i| for t >= settle, u(0), the
// members' statuses, and the trace rows of the chosen members every n-th step. The sampled
// runners (in-process and the controller node) feed it step by step with on_step; the
// continuous runner feeds the instants (at_instant) and the integrals CVODE carried as extra
// states (add_integrals). No DDS here: the distributed and in-process results are the same
// arithmetic in the same order.
#include <cstdint>
#include <string>
#include <vector>

#include "fjr/controller/backstepping.hpp"
#include "fjr/core/effects.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/core/trace_row.hpp"

namespace fjr {

// Integrand pieces at one instant: e^T Q e and (u - u_ss)^2.
struct CostSample {
  double eQe = 0.0;
  double du2 = 0.0;
};
CostSample cost_sample(const Vec4& Q, const Vec4& e, double u, double uss);

// One member's metrics: J_e, int (u - u_ss)^2, the tube times (last t with |e_i| > radius,
// linearly interpolated between samples) and max |e_i| for t >= settle.
class MetricsAccumulator {
 public:
  // R: the input weight of J = J_e + R int (u - u_ss)^2 (Q enters through the samples).
  MetricsAccumulator(double R, double tube_radius, double settle_s);
  // A quadrature contribution: weight * sample.
  void add_integral(double weight, const CostSample& s);
  // An instant of the trajectory, in increasing t.
  void observe(double t, const Vec4& e);
  void set_u0(double u0) { u0_ = u0; }
  MemberResult result() const;

 private:
  double R_;
  double radius_, settle_;
  double J_e_ = 0.0, int_du2_ = 0.0, u0_ = 0.0;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  Vec4 abs_prev_{};
  Vec4 tube_{0, 0, 0, 0};
  Vec4 max_after_{0, 0, 0, 0};
};

class EpisodeObserver {
 public:
  explicit EpisodeObserver(const EpisodeSpec& spec);
  // Rows of these members go to `sink` at the steps k with k % every == 0 (every < 1: 1).
  void set_trace(TraceSink sink, const std::vector<std::uint32_t>& members, int every = 1);

  // Sampled data, after ControlCommand(k) was computed from PlantState(k) and the reference
  // of step k. For each member still ok: a failure its plant reports ends it at step k;
  // for k > 0 the cost of [t_{k-1}, t_k] is added by the Gauss-Legendre rule of the grid,
  //   h sum_j w_j [e^T Q e, (u - u_ss)^2](t_{k-1} + c_j h),
  // at the plant's node states with u the input the hold of ControlCommand(k-1) applies there
  // and the reference nodes of step k-1; then the instant t_k with e at the true state x_k and
  // u = ControlCommand(k).u (at_instant); a command marked failed ends the member at step k.
  // e_measured[m]: the error coordinates at the measured state y_k that the law computed,
  // used as e(x_k) when y_k = x_k (the same bits, one law evaluation fewer).
  // With command effects (core/fjr/core/effects.hpp) the input is the one the plant applied: the
  // observer runs the same CommandPath over the commands sent, so u is applied(k), not sent(k).
  void on_step(const PlantStateData& s, const ReferenceData& ref_k, const CommandData& sent,
               const std::vector<Vec4>& e_measured);

  // An instant t_k of member m: tube times and max |e| (e at the true state x), u(0) = u at
  // k = 0, and the trace row when m is traced at k.
  void at_instant(std::size_t m, std::int64_t k, const Vec4& x, const RefPoint& d, const Vec4& e,
                  double u);
  // int e^T Q e and int (u - u_ss)^2 of member m over a span (the continuous runner's states).
  void add_integrals(std::size_t m, double J_e, double int_du2);
  // Member m ends with status s (diverged_step = step; -1: not a divergence).
  void fail(std::size_t m, Status s, std::string reason, std::int64_t step);
  bool ok(std::size_t m) const { return status_[m] == Status::ok; }
  // The results; a failed member has no cost (MemberResult::fail), u(0) and the tube times
  // stay as measured up to its end.
  std::vector<MemberResult> results() const;

 private:
  EpisodeSpec spec_;
  TimeGrid grid_;
  std::vector<Nu> nu_;
  std::vector<MetricsAccumulator> acc_;
  std::vector<Status> status_;
  std::vector<std::string> reason_;
  std::vector<std::int64_t> end_step_;
  CommandPath path_;      // the plant's command effects, on the commands sent
  CommandData prev_cmd_;  // ControlCommand(k-1): its hold gives u inside [t_{k-1}, t_k]
  ReferenceData prev_ref_;
  TraceSink sink_;
  std::vector<bool> traced_;
  int trace_every_ = 1;
};

}  // namespace fjr
