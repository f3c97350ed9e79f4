#pragma once
// Desired link trajectories x_d(t) with their first five derivatives, exactly.
#include <memory>

#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/core/time_grid.hpp"

namespace fjr {

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // {x_d, x_d', x_d'', x_d''', x_d^(4), x_d^(5)} at time t [s].
  virtual RefPoint eval(double t) const = 0;
};

// x_d(t) = offset + sum_i a_i sin(w_i t + p_i). The paper's x_d = 1 + sin(2t + pi/2) cos(3t)
// is offset 1 with 0.5 sin(t + pi/2) + 0.5 sin(5t + pi/2).
class SinesTrajectory final : public Trajectory {
 public:
  SinesTrajectory(double offset, std::vector<SineTerm> terms);
  static SinesTrajectory paper();
  RefPoint eval(double t) const override;

 private:
  double offset_;
  std::vector<SineTerm> terms_;
};

// Rest-to-rest move from `from` to `to` over [t0, t0 + T]: x_d = from + (to - from) s(tau),
// tau = (t - t0)/T, with s the degree-11 polynomial whose derivatives 1..5 vanish at both ends
// (so x_d is C^5 across the start and the end); constant outside the interval.
class RestToRestTrajectory final : public Trajectory {
 public:
  RestToRestTrajectory(double from, double to, double t0, double duration);
  RefPoint eval(double t) const override;

 private:
  double from_, to_, t0_, T_;
};

std::unique_ptr<Trajectory> make_trajectory(const ReferenceSpec& spec);

// The reference role: samples x_d at t_k and at the quadrature nodes of [t_k, t_{k+1}].
class ReferenceRole {
 public:
  explicit ReferenceRole(const EpisodeSpec& spec);
  ReferenceData sample(std::int64_t k) const;

 private:
  TimeGrid grid_;
  std::unique_ptr<Trajectory> traj_;
};

}  // namespace fjr
