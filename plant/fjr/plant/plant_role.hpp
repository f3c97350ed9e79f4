#pragma once
// The plant role: owns the true state of every ensemble member and integrates eq. (1) over
// one communication step with the command held (zero-order or affine hold).
#include <functional>
#include <memory>
#include <vector>

#include "fjr/core/effects.hpp"
#include "fjr/core/hold.hpp"
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/plant/plant.hpp"
#include "fjr/plant/plant_stepper.hpp"

namespace fjr {

// Disturbance torques and sensor noise of one member, reproducible from its seed alone: the
// streams are keyed by (seed, channel, interval), with the random key's member slot always 0,
// never by the member's position in the ensemble, so members with equal seeds see common random
// numbers and a member's bits do not depend on who shares its episode.
class DisturbanceModel {
 public:
  DisturbanceModel(const Disturbances& d, std::uint64_t seed);
  // Torques acting at time t_ns: noise for the interval floor(t_ns / hold_ns), plus the step.
  ExtraTorque torque_at(std::int64_t t_ns) const;
  // Sensor noise added to the measured state at step k.
  Vec4 sensor_noise(std::int64_t k) const;
  bool has_sensor_noise() const;

 private:
  Disturbances d_;
  std::uint64_t seed_;
};

struct HeldInput {
  Hold hold = Hold::zoh;
  const MemberCommand* cmd = nullptr;
  double t_k = 0.0;
  double operator()(double t, const Vec4& x) const { return held_input(hold, *cmd, t_k, t, x); }
};

// Classical RK4 with a fixed step sequence inside one communication step: the step is cut at
// its Gauss-Legendre nodes and each piece into a fixed number of equal substeps (no longer than
// max_substep). The sequence depends only on h, the nodes and max_substep, never on the state,
// so J is a smooth function of the gains.
class FixedStepIntegrator {
 public:
  FixedStepIntegrator(const TimeGrid& grid, double max_substep);
  // Advances x from t_k to t_{k+1}; writes x at the nodes into `nodes`.
  void advance(const PlantModel& p, Vec4& x, const HeldInput& u, const ExtraTorque& w,
               std::int64_t k, std::array<Vec4, kMaxNodes>& nodes) const;

 private:
  const TimeGrid grid_;
  std::array<int, kMaxNodes + 1> pieces_{};  // substeps in each piece
};

class PlantRole final : public PlantStepper {
 public:
  explicit PlantRole(const EpisodeSpec& spec);
  const EpisodeSpec& spec() const { return spec_; }
  // PlantState(0): x0 and its measurement.
  const PlantStateData& initial() override;
  // Applies ControlCommand(k) over [t_k, t_{k+1}] and returns PlantState(k+1). A member whose
  // command is not ok, or whose input is non-finite, is masked (status rejected/diverged). The
  // command effects (delay, jitter, loss, actuator: core/fjr/core/effects.hpp) act on the way in,
  // the sensor effects (quantisation, delay) on the measured state y.
  const PlantStateData& advance(const CommandData& cmd) override;
  std::int64_t step() const override { return out_.step; }
  // A torque from outside the scenario (an FMU's inputs tau_motor and tau_link) added to member
  // m's disturbance torques in every advance from now on.
  void set_extra_torque(std::size_t m, const ExtraTorque& w) { extra_[m] = w; }

 private:
  void measure(std::size_t m);
  EpisodeSpec spec_;
  TimeGrid grid_;
  FixedStepIntegrator integ_;
  std::vector<PlantModel> models_;
  std::vector<DisturbanceModel> dist_;
  std::vector<ExtraTorque> extra_;
  CommandPath path_;
  std::vector<Sensor> sensors_;
  PlantStateData out_;
};

}  // namespace fjr
