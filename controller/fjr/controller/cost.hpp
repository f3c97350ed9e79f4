#pragma once
// The cost J = int_0^T e^T Q e + R (u - u_ss)^2 dt (eq. 9) and the episode metrics.
#include "fjr/core/spec.hpp"

namespace fjr {

// Integrand pieces at one instant: e^T Q e and (u - u_ss)^2.
struct CostSample {
  double eQe = 0.0;
  double du2 = 0.0;
};
CostSample cost_sample(const Vec4& Q, const Vec4& e, double u, double uss);

// Accumulates J_e = int e^T Q e, int (u-u_ss)^2, the tube times (last time |e_i| > radius,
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

}  // namespace fjr
