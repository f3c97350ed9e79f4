#include "fjr/controller/cost.hpp"

#include <cmath>
#include <limits>

namespace fjr {

CostSample cost_sample(const Vec4& Q, const Vec4& e, double u, double uss) {
  // e^T Q e with Q diagonal, and (u - u_ss)^2
  double eQe = 0.0;
  for (std::size_t i = 0; i < 4; ++i) eQe += Q[i] * e[i] * e[i];
  const double du = u - uss;
  return {eQe, du * du};
}

MetricsAccumulator::MetricsAccumulator(double R, double tube_radius, double settle_s)
    : R_(R), radius_(tube_radius), settle_(settle_s) {}

void MetricsAccumulator::add_integral(double weight, const CostSample& s) {
  J_e_ += weight * s.eQe;
  int_du2_ += weight * s.du2;
}

void MetricsAccumulator::observe(double t, const Vec4& e) {
  for (std::size_t i = 0; i < 4; ++i) {
    const double a = std::abs(e[i]);
    if (a > radius_) {
      tube_[i] = t;
    } else if (have_prev_ && abs_prev_[i] > radius_) {
      // |e_i| fell through the radius between the samples: interpolate the crossing.
      tube_[i] = t_prev_ + (t - t_prev_) * (abs_prev_[i] - radius_) / (abs_prev_[i] - a);
    }
    if (t >= settle_ && a > max_after_[i]) max_after_[i] = a;
    abs_prev_[i] = a;
  }
  t_prev_ = t;
  have_prev_ = true;
}

MemberResult MetricsAccumulator::result() const {
  MemberResult r;
  r.J_e = J_e_;
  r.int_du2 = int_du2_;
  r.J = J_e_ + R_ * int_du2_;
  r.u0 = u0_;
  r.tube_s = tube_;
  r.max_e_after = max_after_;
  return r;
}

}  // namespace fjr
