#include "fjr/reference/reference.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

namespace fjr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- sines ----------------------------------------------------------------------------------

// d^n/dt^n [a sin(w t + p)] = a w^n sin(w t + p + n pi/2). The shifted sine cycles through
// sin, cos, -sin, -cos of theta = w t + p, so each derivative uses the one sin and one cos of
// theta (no floating-point pi/2 shifts).
void add_sine_term(const SineTerm& term, double t, RefPoint& out) {
  const double theta = term.omega * t + term.phase;
  const double s = std::sin(theta);
  const double c = std::cos(theta);
  const double cycle[4] = {s, c, -s, -c};
  double a_wn = term.amplitude;  // a w^n
  for (int n = 0; n < kRefDerivs; ++n) {
    out[n] += a_wn * cycle[n % 4];
    a_wn *= term.omega;
  }
}

// ---- rest to rest ---------------------------------------------------------------------------

// s(tau) = tau^6 (462 - 1980 tau + 3465 tau^2 - 3080 tau^3 + 1386 tau^4 - 252 tau^5),
// the degree-11 polynomial with s(0) = 0, s(1) = 1 and s^(n)(0) = s^(n)(1) = 0 for n = 1..5.
// kS[k] is the coefficient of tau^k.
constexpr int kSDegree = 11;
constexpr double kS[kSDegree + 1] = {0, 0, 0, 0, 0, 0, 462, -1980, 3465, -3080, 1386, -252};

// s^(n)(tau) = sum_{k>=n} kS[k] k!/(k-n)! tau^(k-n), by Horner. The coefficients are integers
// below 2^53, so at tau = 0 and tau = 1 the result is exact.
double s_derivative(int n, double tau) {
  double acc = 0.0;
  for (int k = kSDegree; k >= n; --k) {
    double falling = 1.0;  // k (k-1) ... (k-n+1)
    for (int i = 0; i < n; ++i) falling *= static_cast<double>(k - i);
    acc = acc * tau + kS[k] * falling;
  }
  return acc;
}

}  // namespace

SinesTrajectory::SinesTrajectory(double offset, std::vector<SineTerm> terms)
    : offset_(offset), terms_(std::move(terms)) {}

// x_d = 1 + sin(2t + pi/2) cos(3t) = 1 + cos(2t) cos(3t) = 1 + (cos t + cos 5t)/2
//     = 1 + 0.5 sin(t + pi/2) + 0.5 sin(5t + pi/2).
SinesTrajectory SinesTrajectory::paper() {
  return SinesTrajectory(1.0, {SineTerm{0.5, 1.0, kPi / 2}, SineTerm{0.5, 5.0, kPi / 2}});
}

// x_d^(n)(t) = [n = 0] offset + sum_i a_i w_i^n sin(w_i t + p_i + n pi/2).
RefPoint SinesTrajectory::eval(double t) const {
  RefPoint out{};
  out[0] = offset_;
  for (const SineTerm& term : terms_) add_sine_term(term, t, out);
  return out;
}

RestToRestTrajectory::RestToRestTrajectory(double from, double to, double t0, double duration)
    : from_(from), to_(to), t0_(t0), T_(duration) {
  if (!(duration > 0.0)) throw std::invalid_argument("RestToRestTrajectory: duration must be > 0");
}

// x_d(t) = from + (to - from) s(tau), tau = (t - t0)/T, so x_d^(n) = (to - from) s^(n)(tau) / T^n.
// Outside [t0, t0 + T] x_d is held at from (before) or to (after), with zero derivatives.
RefPoint RestToRestTrajectory::eval(double t) const {
  RefPoint out{};
  const double tau = (t - t0_) / T_;
  if (tau <= 0.0) {
    out[0] = from_;
    return out;
  }
  if (tau >= 1.0) {
    out[0] = to_;
    return out;
  }
  const double delta = to_ - from_;
  out[0] = from_ + delta * s_derivative(0, tau);
  double inv_Tn = 1.0;  // 1/T^n
  for (int n = 1; n < kRefDerivs; ++n) {
    inv_Tn /= T_;
    out[n] = delta * s_derivative(n, tau) * inv_Tn;
  }
  return out;
}

std::unique_ptr<Trajectory> make_trajectory(const ReferenceSpec& spec) {
  switch (spec.kind) {
    case ReferenceKind::paper:
      return std::make_unique<SinesTrajectory>(SinesTrajectory::paper());
    case ReferenceKind::sines:
      return std::make_unique<SinesTrajectory>(spec.offset, spec.terms);
    case ReferenceKind::rest_to_rest:
      return std::make_unique<RestToRestTrajectory>(spec.from, spec.to,
                                                    static_cast<double>(spec.start_ns) * 1e-9,
                                                    static_cast<double>(spec.duration_ns) * 1e-9);
  }
  throw std::invalid_argument("make_trajectory: unknown reference kind");
}

ReferenceRole::ReferenceRole(const EpisodeSpec& spec)
    : grid_(spec.h_ns, spec.nodes), traj_(make_trajectory(spec.reference)) {}

// x_d at t_k and at the nodes t_k + c_j h of [t_k, t_{k+1}], j < n; unused nodes stay zero.
ReferenceData ReferenceRole::sample(std::int64_t k) const {
  ReferenceData d;
  d.step = k;
  d.at_step = traj_->eval(grid_.t(k));
  for (int j = 0; j < grid_.rule().n; ++j) d.nodes[j] = traj_->eval(grid_.node_t(k, j));
  return d;
}

}  // namespace fjr
