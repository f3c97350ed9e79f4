#pragma once
// Integer simulation time. t_k = k h with h an integer number of nanoseconds; every role
// computes node times with these functions so the bits agree across processes.
#include <array>
#include <cstdint>
#include <string>

#include "fjr/core/spec.hpp"

namespace fjr {

// Gauss-Legendre rule on [0,1]: int_0^1 f = sum_j w_j f(c_j), exact for degree 2n-1.
struct GaussLegendre {
  int n = 0;
  std::array<double, kMaxNodes> c{};  // nodes in (0,1), ascending
  std::array<double, kMaxNodes> w{};  // weights, sum 1
  static GaussLegendre make(int n);   // 1 <= n <= kMaxNodes
};

class TimeGrid {
 public:
  TimeGrid(std::int64_t h_ns, int nodes);
  std::int64_t h_ns() const { return h_ns_; }
  double h() const { return h_; }
  // t_k = (k h_ns) 1e-9, from the exact integer product.
  double t(std::int64_t k) const { return static_cast<double>(k * h_ns_) * 1e-9; }
  // t_k + c_j h
  double node_t(std::int64_t k, int j) const { return t(k) + gl_.c[j] * h_; }
  const GaussLegendre& rule() const { return gl_; }

 private:
  std::int64_t h_ns_;
  double h_;
  GaussLegendre gl_;
};

// Re-gridding an episode to the communication step h' (fjr run --h, the optimiser's grid
// optimizer.h, tests): T = N h stays what it is, N' = T / h', and the disturbances stay the same
// functions of time, which needs h' | T, h' | every noise hold (sigma > 0: the noise sample of
// interval i = floor(t / hold) changes only at step boundaries) and h' | the step-torque time.
// Returns what h' must be in words ("a step that divides disturbances.motor_noise.hold =
// 0.001 s"), or "" when h' fits.
std::string regrid_problem(const EpisodeSpec& e, std::int64_t h_ns);
// The episode on the grid h' (steps = T / h'); throws std::invalid_argument with
// regrid_problem() when h' does not fit. Nothing else changes (hold, nodes, members).
EpisodeSpec regridded(const EpisodeSpec& e, std::int64_t h_ns);
// Seconds as text from integer nanoseconds, exactly ("0.001", "7").
std::string ns_text(std::int64_t ns);

}  // namespace fjr
