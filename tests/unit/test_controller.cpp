// Closed-form facts of the backstepping law (7), the error dynamics (8) and Sec. 3.3.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
// clang-format off: the unsupported modules need Eigen/Dense first
#include <unsupported/Eigen/AutoDiff>
#include <unsupported/Eigen/MatrixFunctions>
// clang-format on

#include "../support/paper_values.hpp"
#include "fjr/controller/backstepping.hpp"  // Eigen/Dense before the unsupported modules
#include "fjr/plant/plant.hpp"
#include "fjr/reference/reference.hpp"
#include "fjr/runtime/runners.hpp"

using namespace fjr;

namespace {
const Gains kR10{3.28, -703.66, 1416.4, 25.2};
const Gains kR01{4.16, -979.04, 1020.5, 146.99};
const Nu kNu = Nu::of(PlantParams{});

struct Sample {
  Vec4 x;
  double t;
};
std::vector<Sample> random_samples(int n, unsigned seed) {
  std::mt19937_64 g(seed);  // test inputs only; the project's noise never uses <random>
  std::uniform_real_distribution<double> ang(-2.0, 3.0), vel(-5.0, 5.0), tt(0.0, 7.0);
  std::vector<Sample> s;
  for (int i = 0; i < n; ++i) s.push_back({{ang(g), vel(g), ang(g), vel(g)}, tt(g)});
  return s;
}
}  // namespace

// de/dt along eq. (1) with u = law (7) equals A e of eq. (8), at arbitrary states and times.
TEST(ErrorDynamics, DerivativeAlongPlantIsLinearSystemEq8) {
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 5, 1>>;
  const auto traj = SinesTrajectory::paper();
  const PlantParams p;
  for (const Gains& l : {kR10, kR01}) {
    const Eigen::Matrix4d A = error_matrix(kNu.nu3, l);
    for (const auto& s : random_samples(50, 1)) {
      const RefPoint d = traj.eval(s.t);
      AD xa[4], da[5];
      for (int i = 0; i < 4; ++i) xa[i] = AD(s.x[i], 5, i);
      for (int i = 0; i < 5; ++i) {
        da[i] = AD(d[i], Eigen::Matrix<double, 5, 1>::Zero());
        da[i].derivatives()(4) = d[i + 1];
      }
      const auto r = backstepping_law<AD, AD>(kNu, l, xa, da);
      const Vec4 xdot = plant_rhs(p, s.x, r.u.value());
      const AD* e[4] = {&r.e1, &r.e2, &r.e3, &r.e4};
      Eigen::Vector4d ev, edot;
      for (int i = 0; i < 4; ++i) {
        ev(i) = e[i]->value();
        double de = e[i]->derivatives()(4);
        for (int j = 0; j < 4; ++j) de += e[i]->derivatives()(j) * xdot[j];
        edot(i) = de;
      }
      const Eigen::Vector4d Ae = A * ev;
      for (int i = 0; i < 4; ++i)
        EXPECT_NEAR(edot(i), Ae(i), 1e-9 * std::max(1.0, Ae.cwiseAbs().maxCoeff())) << i;
    }
  }
}

// Along a simulated closed-loop trajectory e(t) = expm(A t) e(0).
TEST(ErrorDynamics, SimulatedTrajectoryFollowsMatrixExponential) {
  EpisodeSpec spec;  // its defaults are the paper's R = 10 case
  std::vector<TraceRow> rows;
  run_continuous(spec, CvodeOptions{1e-11, 1e-13},
                 [&](std::uint32_t, const TraceRow& r) { rows.push_back(r); });
  ASSERT_EQ(rows.size(), 7001u);
  const Eigen::Matrix4d A = error_matrix(kNu.nu3, kR10);
  const Eigen::Vector4d e0(rows[0].e[0], rows[0].e[1], rows[0].e[2], rows[0].e[3]);
  double worst = 0.0;
  for (std::size_t k = 0; k < rows.size(); k += 50) {
    const Eigen::Vector4d pred = (A * rows[k].t).exp() * e0;
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(pred(i) - rows[k].e[i]));
  }
  EXPECT_LT(worst, 1e-6) << "max |e - expm(At) e0|";
}

TEST(SteadyState, UssEqualsLawAtZeroError) {
  const auto traj = SinesTrajectory::paper();
  for (const Gains& l : {kR10, kR01}) {
    for (double t : {0.0, 0.3, 1.7, 3.3, 6.9}) {
      const RefPoint d = traj.eval(t);
      const Vec4 x = zero_error_state(kNu, l, d);
      const auto L = law(kNu, l, x, d);
      EXPECT_NEAR(L.e1, 0.0, 1e-12);
      EXPECT_NEAR(L.e2, 0.0, 1e-12);
      EXPECT_NEAR(L.e3, 0.0, 1e-10);
      EXPECT_NEAR(L.e4, 0.0, 1e-8);
      EXPECT_NEAR(L.u, u_ss(kNu, d), 1e-9 * std::max(1.0, std::abs(L.u)));
    }
  }
  const auto& ref = fjr::testing::paper_values()["at_paper_gains"]["R10"];
  EXPECT_NEAR(u_ss(kNu, traj.eval(0.0)), ref["uss0"].get<double>(), 1e-12);
}

TEST(ClosedForm, Sec33EqualsRecursiveLaw) {
  const auto traj = SinesTrajectory::paper();
  for (const Gains& l : {kR10, kR01, Gains{1.0, 2.0, 3.0, 4.0}}) {
    for (const auto& s : random_samples(100, 2)) {
      const RefPoint d = traj.eval(s.t);
      const auto L = law(kNu, l, s.x, d);
      const double cf = law_closed_form(kNu, l, {L.e1, L.e2, L.e3, L.e4}, d);
      EXPECT_NEAR(cf, L.u, 1e-9 * std::max(1.0, std::abs(L.u)));
    }
  }
}

TEST(Linearisation, PartialDerivativesMatchFiniteDifferences) {
  const auto traj = SinesTrajectory::paper();
  for (const auto& s : random_samples(30, 3)) {
    const RefPoint d = traj.eval(s.t);
    const auto lin = law_linearised(kNu, kR10, s.x, d);
    EXPECT_DOUBLE_EQ(lin.u, law(kNu, kR10, s.x, d).u);
    for (int i = 0; i < 4; ++i) {
      const double dx = 1e-6;
      Vec4 xp = s.x, xm = s.x;
      xp[i] += dx;
      xm[i] -= dx;
      const double fd = (law(kNu, kR10, xp, d).u - law(kNu, kR10, xm, d).u) / (2 * dx);
      EXPECT_NEAR(lin.K[i], fd, 1e-6 * std::max(1.0, std::abs(fd))) << "K" << i;
    }
    const double dt = 1e-6;
    const double fdt =
        (law(kNu, kR10, s.x, traj.eval(s.t + dt)).u - law(kNu, kR10, s.x, traj.eval(s.t - dt)).u) /
        (2 * dt);
    EXPECT_NEAR(lin.g, fdt, 1e-6 * std::max(1.0, std::abs(fdt)));
  }
}

TEST(ErrorMatrix, EigenvaluesMatchReference) {
  const auto& pv = fjr::testing::paper_values()["at_paper_gains"];
  for (const auto& [key, l] : {std::pair{"R10", kR10}, std::pair{"R0.1", kR01}}) {
    const Eigen::Vector4cd ev = error_eigenvalues(kNu.nu3, l);
    for (const auto& ref : pv[key]["eig"]) {
      const std::complex<double> z(ref[0].get<double>(), ref[1].get<double>());
      double best = 1e300;
      for (int i = 0; i < 4; ++i) best = std::min(best, std::abs(ev(i) - z));
      EXPECT_LT(best, 1e-8 * std::abs(z)) << key;
    }
    EXPECT_TRUE(is_hurwitz(kNu.nu3, l));
  }
}

// Sec. 3.2: with l1 = 0, l2 = nu3, l4 = 1 the matrix is Hurwitz for every l3 > -1.
TEST(ErrorMatrix, HurwitzTestAgreesWithPaperExampleAndEigenvalues) {
  EXPECT_TRUE(is_hurwitz(kNu.nu3, {0.0, kNu.nu3, -0.9, 1.0}));
  EXPECT_TRUE(is_hurwitz(kNu.nu3, {0.0, kNu.nu3, 5.0, 1.0}));
  EXPECT_FALSE(is_hurwitz(kNu.nu3, {0.0, kNu.nu3, -1.1, 1.0}));
  std::mt19937_64 g(4);
  std::uniform_real_distribution<double> u(-50.0, 50.0);
  int both = 0;
  for (int i = 0; i < 2000; ++i) {
    const Gains l{u(g), u(g) * 20, u(g) * 20, u(g)};
    const Eigen::Vector4cd ev = error_eigenvalues(kNu.nu3, l);
    const double maxre = ev.real().maxCoeff();
    if (std::abs(maxre) < 1e-6) continue;
    EXPECT_EQ(is_hurwitz(kNu.nu3, l), maxre < 0) << i;
    both += maxre < 0;
  }
  EXPECT_GT(both, 10);  // the sample covers stable and unstable gains
}

TEST(Law, InitialInputAndErrorsMatchReference) {
  const auto traj = SinesTrajectory::paper();
  const auto& pv = fjr::testing::paper_values()["at_paper_gains"];
  for (const auto& [key, l] : {std::pair{"R10", kR10}, std::pair{"R0.1", kR01}}) {
    const auto L = law(kNu, l, {0, 0, 0, 0}, traj.eval(0.0));
    EXPECT_NEAR(L.u, pv[key]["u0"].get<double>(), 1e-9);
    const double e[4] = {L.e1, L.e2, L.e3, L.e4};
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(e[i], pv[key]["e0"][i].get<double>(), 1e-9);
  }
}
