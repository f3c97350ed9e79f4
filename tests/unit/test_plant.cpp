// Closed-form facts of the plant eq. (1), its integrators and its disturbances.
#include <gtest/gtest.h>

#include <cstring>

#include "fjr/plant/cvode_solver.hpp"
#include "fjr/plant/plant_role.hpp"

using namespace fjr;

namespace {
// Integrates the plant with the fixed-step RK4 over n steps of h_ns under a held command.
Vec4 fixed_step(const PlantParams& p, Vec4 x, std::int64_t h_ns, int n, const MemberCommand& c,
                Hold hold, ExtraTorque w = {}, double max_substep = 1e-4) {
  const TimeGrid grid(h_ns, 2);
  const FixedStepIntegrator integ(grid, max_substep);
  std::array<Vec4, kMaxNodes> nodes{};
  for (int k = 0; k < n; ++k) {
    MemberCommand ck = c;
    ck.x_ref = x;
    integ.advance(PlantModel(p), x, HeldInput{hold, &ck, grid.t(k)}, w, k, nodes);
  }
  return x;
}
}  // namespace

// E = I x2^2/2 + Jm x4^2/2 + k (x1-x3)^2/2 + s Mgl cos x1 is constant when u = 0, for either
// sign of the gravity term (the potential matches the sign).
TEST(Plant, UnforcedPlantConservesEnergy) {
  for (double sign : {1.0, -1.0}) {
    PlantParams p;
    p.gravity_sign = sign;
    const Vec4 x0{0.7, -1.0, 0.2, 3.0};
    const Vec4 x = fixed_step(p, x0, 1'000'000, 5000, MemberCommand{}, Hold::zoh);
    const double E0 = plant_energy(p, x0), E1 = plant_energy(p, x);
    EXPECT_NEAR(E1, E0, 1e-9 * std::abs(E0)) << "sign " << sign;
    // the wrong potential is not conserved: the test can tell the signs apart
    PlantParams q = p;
    q.gravity_sign = -sign;
    EXPECT_GT(std::abs(plant_energy(q, x) - plant_energy(q, x0)), 1e-4);
  }
}

// The fixed-step RK4 used inside communication steps agrees with CVODE (BDF, tight).
TEST(Plant, FixedStepIntegrationAgreesWithCvode) {
  const PlantParams p;
  const Vec4 x0{0.1, 0.0, -0.2, 1.0};
  MemberCommand c;
  c.u = 0.3;
  c.g = -0.5;                      // affine in time inside each step
  c.K = {-0.01, 0.0, 0.002, 0.0};  // and in the state
  const std::int64_t h_ns = 1'000'000;
  const int n = 2000;
  const Vec4 xf = fixed_step(p, x0, h_ns, n, c, Hold::affine);
  const Vec4 xf2 = fixed_step(p, x0, h_ns, n, c, Hold::affine, {}, 0.5e-4);
  // CVODE over the same piecewise law, restarted at every step (the input jumps there).
  Vec4 xref{};
  double tk = 0.0;
  std::vector<double> y(x0.begin(), x0.end());
  for (int k = 0; k < n; ++k) {
    const Vec4 xk{y[0], y[1], y[2], y[3]};
    MemberCommand ck = c;
    ck.x_ref = xk;
    tk = static_cast<double>(k * h_ns) * 1e-9;
    CvodeSolver s(
        4,
        [&](double t, const double* yy, double* dy) {
          const Vec4 x{yy[0], yy[1], yy[2], yy[3]};
          const Vec4 d = plant_rhs(p, x, held_input(Hold::affine, ck, tk, t, x));
          std::memcpy(dy, d.data(), sizeof(d));
        },
        tk, y, CvodeOptions{1e-12, 1e-14});
    const double t1 = static_cast<double>((k + 1) * h_ns) * 1e-9;
    ASSERT_TRUE(s.advance(t1, t1));
    y = s.y();
  }
  xref = {y[0], y[1], y[2], y[3]};
  // CVODE restarted 2000 times carries about 1e-7 relative error of its own; RK4 at two
  // substep sizes agrees with itself to 1e-8.
  for (int i = 0; i < 4; ++i) {
    const double scale = std::max(1.0, std::abs(xref[i]));
    EXPECT_NEAR(xf[i], xref[i], 1e-6 * scale);
    EXPECT_NEAR(xf[i], xf2[i], 1e-8 * scale);
  }
}

// Under a constant input the right-hand side is smooth: one CVODE run, no restarts.
TEST(Plant, FixedStepAgreesWithCvodeUnderConstantInput) {
  const PlantParams p;
  const Vec4 x0{0.1, 0.0, -0.2, 1.0};
  MemberCommand c;
  c.u = 0.05;
  const Vec4 xf = fixed_step(p, x0, 1'000'000, 3000, c, Hold::zoh);
  std::vector<double> y(x0.begin(), x0.end());
  CvodeSolver s(
      4,
      [&](double, const double* yy, double* dy) {
        const Vec4 d = plant_rhs(p, {yy[0], yy[1], yy[2], yy[3]}, c.u);
        std::memcpy(dy, d.data(), sizeof(d));
      },
      0.0, y, CvodeOptions{1e-12, 1e-14});
  ASSERT_TRUE(s.advance(3.0, 3.0));
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(xf[i], s.y()[i],
                1e-7 * std::max(1.0, std::abs(s.y()[i])));  // RK4 phase error ~2e-8
}

TEST(Plant, HeldInputIsAffineInStateAndTime) {
  MemberCommand c;
  c.u = 1.0;
  c.K = {2.0, 0.0, 0.0, -1.0};
  c.g = 3.0;
  c.x_ref = {1.0, 0.0, 0.0, 1.0};
  EXPECT_DOUBLE_EQ(held_input(Hold::zoh, c, 0.5, 0.6, {9, 9, 9, 9}), 1.0);
  EXPECT_DOUBLE_EQ(held_input(Hold::affine, c, 0.5, 0.5, c.x_ref), 1.0);
  EXPECT_NEAR(held_input(Hold::affine, c, 0.5, 0.6, {2.0, 0.0, 0.0, 0.5}),
              1.0 + 2.0 * 1.0 - 1.0 * (-0.5) + 3.0 * 0.1, 1e-15);
}

TEST(Disturbances, SameSeedGivesSameBitsAndOtherSeedOtherBits) {
  Disturbances d;
  d.motor = {0.1, 1'000'000};
  d.link = {0.05, 2'000'000};
  d.sensor_sigma = {1e-3, 0, 1e-3, 0};
  const DisturbanceModel a(d, 7), b(d, 7), c(d, 8);
  int differ = 0;
  for (std::int64_t k = 0; k < 1000; ++k) {
    const auto wa = a.torque_at(k * 1'000'000), wb = b.torque_at(k * 1'000'000),
               wc = c.torque_at(k * 1'000'000);
    EXPECT_EQ(std::memcmp(&wa, &wb, sizeof wa), 0);
    differ += wa.motor != wc.motor;
    EXPECT_EQ(a.sensor_noise(k), b.sensor_noise(k));
    EXPECT_EQ(a.sensor_noise(k)[1], 0.0);
    // held over its interval: the link noise changes only every 2 ms
    EXPECT_EQ(a.torque_at(k * 2'000'000).link, a.torque_at(k * 2'000'000 + 1'999'999).link);
  }
  EXPECT_EQ(differ, 1000);
}

TEST(Disturbances, StepTorqueActsFromItsStartTime) {
  Disturbances d;
  d.step = {true, TorqueChannel::link, 0.5, 2'000'000'000};
  const DisturbanceModel m(d, 1);
  EXPECT_EQ(m.torque_at(1'999'999'999).link, 0.0);
  EXPECT_EQ(m.torque_at(2'000'000'000).link, 0.5);
  EXPECT_EQ(m.torque_at(2'000'000'000).motor, 0.0);
}

TEST(PlantRole, NonFiniteCommandIsNeverIntegrated) {
  EpisodeSpec spec;
  spec.members = {MemberSpec{}, MemberSpec{}};
  PlantRole plant(spec);
  plant.initial();
  CommandData c;
  c.step = 0;
  c.members.resize(2);
  c.members[0].u = std::numeric_limits<double>::quiet_NaN();
  c.members[1].u = 0.1;
  const auto& s = plant.advance(c);
  EXPECT_EQ(s.members[0].status, Status::rejected);
  EXPECT_EQ(s.members[0].x, spec.x0);
  EXPECT_EQ(s.members[1].status, Status::ok);
  EXPECT_NE(s.members[1].x, spec.x0);
}
