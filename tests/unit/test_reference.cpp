// Reference trajectories: exact values, derivative consistency, rest-to-rest boundary behaviour.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fjr/reference/reference.hpp"

namespace fjr {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Fourth-order central difference: f'(t) ~ (f(t-2d) - 8 f(t-d) + 8 f(t+d) - f(t+2d)) / (12 d),
// truncation error d^4/30 |f^(5)|. Applied to derivative i of the trajectory.
double central_difference(const Trajectory& traj, int i, double t, double d) {
  return (traj.eval(t - 2 * d)[i] - 8 * traj.eval(t - d)[i] + 8 * traj.eval(t + d)[i] -
          traj.eval(t + 2 * d)[i]) /
         (12 * d);
}

// |x_d^(i+1)(t) - FD[x_d^(i)](t)| <= tol_rel * (1 + scale_{i+1}) at every t, every i = 0..4.
void expect_derivatives_match_fd(const Trajectory& traj, const std::vector<double>& times, double d,
                                 double tol_rel, const RefPoint& scale) {
  for (double t : times) {
    const RefPoint exact = traj.eval(t);
    for (int i = 0; i + 1 < kRefDerivs; ++i) {
      const double fd = central_difference(traj, i, t, d);
      EXPECT_NEAR(fd, exact[i + 1], tol_rel * (1.0 + scale[i + 1]))
          << "derivative " << i + 1 << " at t = " << t;
    }
  }
}

// x_d = 1 + sin(2t + pi/2) cos(3t), the paper's formula written directly.
double paper_formula(double t) {
  return 1.0 + std::sin(2 * t + kPi / 2) * std::cos(3 * t);
}

TEST(ReferencePaper, ValuesAtTimeZeroAreExact) {
  // x_d = 1 + (cos t + cos 5t)/2: x_d(0) = 2, x_d'(0) = 0, x_d''(0) = -(1 + 25)/2 = -13,
  // x_d'''(0) = 0, x_d''''(0) = (1 + 625)/2 = 313, x_d^(5)(0) = 0.
  const RefPoint x = SinesTrajectory::paper().eval(0.0);
  EXPECT_NEAR(x[0], 2.0, 1e-15);
  EXPECT_NEAR(x[1], 0.0, 1e-14);
  EXPECT_NEAR(x[2], -13.0, 1e-13);
  EXPECT_NEAR(x[3], 0.0, 1e-12);
  EXPECT_NEAR(x[4], 313.0, 1e-12);
  EXPECT_NEAR(x[5], 0.0, 1e-10);
}

TEST(ReferencePaper, EqualsTheDirectProductFormula) {
  const SinesTrajectory traj = SinesTrajectory::paper();
  for (double t = 0.0; t <= 7.0; t += 0.0137) {
    EXPECT_NEAR(traj.eval(t)[0], paper_formula(t), 1e-14) << "t = " << t;
  }
}

TEST(ReferencePaper, DerivativesMatchFiniteDifferences) {
  // Scale of derivative n: 0.5 (1 + 5^n). With d = 1e-3 the truncation error is at most
  // d^4/30 * 0.5 (1 + 5^9) ~ 3e-8 and rounding ~ 1e-16 * 1600 / 1e-3 ~ 2e-10; the tolerance
  // 1e-9 relative to the scale (about 2e-6 absolute for the 5th derivative) leaves margin.
  RefPoint scale{};
  for (int n = 0; n < kRefDerivs; ++n) scale[n] = 0.5 * (1.0 + std::pow(5.0, n));
  expect_derivatives_match_fd(SinesTrajectory::paper(), {0.0, 0.3, 1.234, 2.5, 4.0, 6.99}, 1e-3,
                              1e-9, scale);
}

TEST(ReferenceSines, GeneralTermsMatchTheirFormulaAndDerivatives) {
  // x_d = 0.2 + 0.7 sin(3t - 0.4) - 1.1 sin(0.5t + 2).
  const SinesTrajectory traj(0.2, {SineTerm{0.7, 3.0, -0.4}, SineTerm{-1.1, 0.5, 2.0}});
  for (double t : {0.0, 0.9, 3.3}) {
    EXPECT_NEAR(traj.eval(t)[0], 0.2 + 0.7 * std::sin(3 * t - 0.4) - 1.1 * std::sin(0.5 * t + 2),
                1e-15);
    // Third derivative directly: -a w^3 cos(w t + p).
    EXPECT_NEAR(traj.eval(t)[3],
                -0.7 * 27 * std::cos(3 * t - 0.4) + 1.1 * 0.125 * std::cos(0.5 * t + 2), 1e-13);
  }
  RefPoint scale{};
  for (int n = 0; n < kRefDerivs; ++n) scale[n] = 0.7 * std::pow(3.0, n) + 1.1 * std::pow(0.5, n);
  expect_derivatives_match_fd(traj, {0.1, 1.7, 5.2}, 1e-3, 1e-9, scale);
}

TEST(ReferenceSines, SpecKindPaperAndEquivalentSinesAgree) {
  ReferenceSpec paper;  // kind = paper
  ReferenceSpec sines;
  sines.kind = ReferenceKind::sines;
  sines.offset = 1.0;
  sines.terms = {SineTerm{0.5, 1.0, kPi / 2}, SineTerm{0.5, 5.0, kPi / 2}};
  const auto a = make_trajectory(paper);
  const auto b = make_trajectory(sines);
  for (double t : {0.0, 0.25, 3.0}) EXPECT_EQ(a->eval(t), b->eval(t));
}

// A move from 0.3 to -0.9 rad over [0.5, 2.5] s.
constexpr double kFrom = 0.3, kTo = -0.9, kT0 = 0.5, kDur = 2.0;

TEST(ReferenceRestToRest, StartsAtFromAndEndsAtTo) {
  const RestToRestTrajectory traj(kFrom, kTo, kT0, kDur);
  EXPECT_DOUBLE_EQ(traj.eval(kT0)[0], kFrom);
  EXPECT_DOUBLE_EQ(traj.eval(kT0 + kDur)[0], kTo);
  EXPECT_NEAR(traj.eval(kT0 + 0.5 * kDur)[0], 0.5 * (kFrom + kTo), 1e-15);  // s(1/2) = 1/2
}

TEST(ReferenceRestToRest, DerivativesVanishAtBothEnds) {
  // Just inside each end: s^(n)(eps) = O(eps^(6-n)), so with eps = 1e-9 of the duration the
  // 5th derivative is ~ |to-from| 462*720 eps / T^5 ~ 1e-5; lower ones are far smaller.
  const RestToRestTrajectory traj(kFrom, kTo, kT0, kDur);
  const double eps = 1e-9 * kDur;
  for (double t : {kT0, kT0 + eps, kT0 + kDur - eps, kT0 + kDur}) {
    const RefPoint x = traj.eval(t);
    for (int n = 1; n < kRefDerivs; ++n)
      EXPECT_NEAR(x[n], 0.0, 1e-4) << "n = " << n << " t = " << t;
  }
}

// max over [0,1] of |s^(n)|, n = 0..5 (s^(5) peaks at tau = 1/2 with 10395).
constexpr RefPoint kMaxAbsS{1.0, 2.71, 11.27, 108.3, 945.8, 10395.0};

// |x_d^(n)| <= |to - from| max|s^(n)| / T^n.
RefPoint rest_to_rest_scale() {
  RefPoint scale{};
  for (int n = 0; n < kRefDerivs; ++n)
    scale[n] = std::fabs(kTo - kFrom) * kMaxAbsS[n] / std::pow(kDur, n);
  return scale;
}

TEST(ReferenceRestToRest, DerivativesMatchFiniteDifferencesInsideTheMove) {
  // d = 1e-3: truncation d^4/30 |x^(i+5)| is below 1e-9 of the scale here; tolerance 1e-9
  // relative to the scale (1 + |to-from| max|s^(n)|/T^n).
  expect_derivatives_match_fd(RestToRestTrajectory(kFrom, kTo, kT0, kDur),
                              {0.7, 1.1, 1.5, 1.93, 2.4}, 1e-3, 1e-9, rest_to_rest_scale());
}

TEST(ReferenceRestToRest, DerivativesAreContinuousAcrossBothEnds) {
  // x_d is C^5 but x_d^(6) jumps by J = |to-from| 462 * 720 / T^6 ~ 6.2e3 at each end. The
  // stencil across such a kink errs by J d / 6 on the 5th derivative (~1e-3 for d = 1e-6) and
  // by O(d^2) on lower ones. Tolerance 1e-5 relative to the scale: 3.8e-3 absolute for the 5th.
  expect_derivatives_match_fd(RestToRestTrajectory(kFrom, kTo, kT0, kDur), {kT0, kT0 + kDur}, 1e-6,
                              1e-5, rest_to_rest_scale());
}

TEST(ReferenceRestToRest, ConstantOutsideTheMove) {
  const RestToRestTrajectory traj(kFrom, kTo, kT0, kDur);
  for (double t : {-1.0, 0.0, 0.4999}) EXPECT_EQ(traj.eval(t), (RefPoint{kFrom, 0, 0, 0, 0, 0}));
  for (double t : {2.5001, 3.0, 100.0}) EXPECT_EQ(traj.eval(t), (RefPoint{kTo, 0, 0, 0, 0, 0}));
}

TEST(ReferenceRestToRest, SpecIsConvertedFromNanoseconds) {
  ReferenceSpec spec;
  spec.kind = ReferenceKind::rest_to_rest;
  spec.from = kFrom;
  spec.to = kTo;
  spec.start_ns = 500'000'000;
  spec.duration_ns = 2'000'000'000;
  const auto a = make_trajectory(spec);
  const RestToRestTrajectory b(kFrom, kTo, kT0, kDur);
  for (double t : {0.2, 0.5, 1.3, 2.5, 2.7}) EXPECT_EQ(a->eval(t), b.eval(t));
}

TEST(ReferenceRole, SamplesStepAndGaussLegendreNodes) {
  EpisodeSpec spec;
  spec.h_ns = 2'000'000;  // 2 ms
  spec.nodes = 3;
  const ReferenceRole role(spec);
  const SinesTrajectory traj = SinesTrajectory::paper();
  const TimeGrid grid(spec.h_ns, spec.nodes);
  const std::int64_t k = 1234;
  const ReferenceData d = role.sample(k);
  EXPECT_EQ(d.step, k);
  EXPECT_EQ(d.at_step, traj.eval(grid.t(k)));
  for (int j = 0; j < spec.nodes; ++j) EXPECT_EQ(d.nodes[j], traj.eval(grid.node_t(k, j)));
  for (int j = spec.nodes; j < kMaxNodes; ++j) EXPECT_EQ(d.nodes[j], RefPoint{});
}

}  // namespace
}  // namespace fjr
