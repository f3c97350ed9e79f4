#include "fjr/plant/plant_role.hpp"

#include <cmath>

#include "fjr/core/random.hpp"

namespace fjr {

namespace {
constexpr std::uint32_t kMemberSlot = 0;  // see DisturbanceModel: streams keyed by the seed alone
}

DisturbanceModel::DisturbanceModel(const Disturbances& d, std::uint64_t seed)
    : d_(d), seed_(seed) {}

ExtraTorque DisturbanceModel::torque_at(std::int64_t t_ns) const {
  ExtraTorque w;
  // w_motor = sigma_m z(seed, motor, floor(t / hold_m)), likewise on the link.
  if (d_.motor.sigma > 0.0)
    w.motor = d_.motor.sigma * random_normal(seed_, kMemberSlot,
                                             static_cast<std::uint32_t>(NoiseChannel::motor_torque),
                                             static_cast<std::uint64_t>(t_ns / d_.motor.hold_ns));
  if (d_.link.sigma > 0.0)
    w.link = d_.link.sigma * random_normal(seed_, kMemberSlot,
                                           static_cast<std::uint32_t>(NoiseChannel::link_torque),
                                           static_cast<std::uint64_t>(t_ns / d_.link.hold_ns));
  if (d_.step.enabled && t_ns >= d_.step.start_ns) {
    (d_.step.channel == TorqueChannel::motor ? w.motor : w.link) += d_.step.value;
  }
  return w;
}

bool DisturbanceModel::has_sensor_noise() const {
  for (double s : d_.sensor_sigma)
    if (s > 0.0) return true;
  return false;
}

Vec4 DisturbanceModel::sensor_noise(std::int64_t k) const {
  Vec4 n{0, 0, 0, 0};
  for (std::size_t i = 0; i < 4; ++i) {
    if (d_.sensor_sigma[i] > 0.0)
      n[i] =
          d_.sensor_sigma[i] * random_normal(seed_, kMemberSlot,
                                             static_cast<std::uint32_t>(NoiseChannel::sensor_x1) +
                                                 static_cast<std::uint32_t>(i),
                                             static_cast<std::uint64_t>(k));
  }
  return n;
}

FixedStepIntegrator::FixedStepIntegrator(const TimeGrid& grid, double max_substep) : grid_(grid) {
  const auto& r = grid_.rule();
  double prev = 0.0;
  for (int j = 0; j <= r.n; ++j) {
    const double next = j < r.n ? r.c[static_cast<std::size_t>(j)] : 1.0;
    const double len = (next - prev) * grid_.h();
    pieces_[static_cast<std::size_t>(j)] =
        std::max(1, static_cast<int>(std::ceil(len / max_substep - 1e-9)));
    prev = next;
  }
}

namespace {
inline Vec4 axpy(const Vec4& x, double a, const Vec4& d) {
  return {x[0] + a * d[0], x[1] + a * d[1], x[2] + a * d[2], x[3] + a * d[3]};
}
}  // namespace

void FixedStepIntegrator::advance(const PlantModel& p, Vec4& x, const HeldInput& u,
                                  const ExtraTorque& w, std::int64_t k,
                                  std::array<Vec4, kMaxNodes>& nodes) const {
  const int n = grid_.rule().n;
  double t0 = grid_.t(k);
  for (int j = 0; j <= n; ++j) {
    const double t1 = j < n ? grid_.node_t(k, j) : grid_.t(k + 1);
    const int m = pieces_[static_cast<std::size_t>(j)];
    const double dt = (t1 - t0) / m;
    for (int s = 0; s < m; ++s) {
      // Classical RK4: x += dt/6 (k1 + 2 k2 + 2 k3 + k4), f(t,x) = eq. (1) with u(t,x) held.
      const double ts = t0 + s * dt;
      const double th = ts + 0.5 * dt;
      const double te = (s + 1 == m) ? t1 : ts + dt;
      const Vec4 k1 = plant_rhs(p, x, u(ts, x), w);
      const Vec4 x2 = axpy(x, 0.5 * dt, k1);
      const Vec4 k2 = plant_rhs(p, x2, u(th, x2), w);
      const Vec4 x3 = axpy(x, 0.5 * dt, k2);
      const Vec4 k3 = plant_rhs(p, x3, u(th, x3), w);
      const Vec4 x4 = axpy(x, dt, k3);
      const Vec4 k4 = plant_rhs(p, x4, u(te, x4), w);
      for (std::size_t i = 0; i < 4; ++i)
        x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    if (j < n) nodes[static_cast<std::size_t>(j)] = x;
    t0 = t1;
  }
}

PlantRole::PlantRole(const EpisodeSpec& spec)
    : spec_(spec), grid_(spec.h_ns, spec.nodes), integ_(grid_, spec.max_substep_s), path_(spec) {
  const std::size_t B = spec_.members.size();
  models_.reserve(B);
  dist_.reserve(B);
  for (std::size_t m = 0; m < B; ++m) {
    models_.emplace_back(spec_.plant_of(m));
    dist_.emplace_back(spec_.disturbances, spec_.members[m].seed);
  }
  out_.members.resize(B);
  extra_.resize(B);
}

void PlantRole::measure(std::size_t m) {
  MemberState& ms = out_.members[m];
  ms.y = ms.x;
  if (dist_[m].has_sensor_noise()) {
    const Vec4 n = dist_[m].sensor_noise(out_.step);
    for (std::size_t i = 0; i < 4; ++i) ms.y[i] += n[i];
  }
  if (!sensors_.empty()) ms.y = sensors_[m].measure(ms.y);
}

const PlantStateData& PlantRole::initial() {
  out_.step = 0;
  path_ = CommandPath(spec_);
  sensors_.clear();
  if (spec_.effects.any_sensor())
    sensors_.assign(out_.members.size(), Sensor(spec_.effects.sensor));
  for (std::size_t m = 0; m < out_.members.size(); ++m) {
    MemberState& ms = out_.members[m];
    ms = MemberState{};
    ms.x = spec_.x0;
    measure(m);
  }
  return out_;
}

namespace {
bool finite_command(const MemberCommand& c) {
  bool ok = std::isfinite(c.u) && std::isfinite(c.g);
  for (std::size_t i = 0; i < 4; ++i) ok = ok && std::isfinite(c.K[i]) && std::isfinite(c.x_ref[i]);
  return ok;
}
}  // namespace

const PlantStateData& PlantRole::advance(const CommandData& sent) {
  const std::int64_t k = out_.step;
  const CommandData& cmd = path_.apply(sent);
  const std::int64_t t_ns = k * spec_.h_ns;
  for (std::size_t m = 0; m < out_.members.size(); ++m) {
    MemberState& ms = out_.members[m];
    if (ms.status != Status::ok) continue;  // masked: frozen
    const MemberCommand& c = cmd.members[m];
    if (c.status != Status::ok) {
      ms.status = c.status;
      continue;
    }
    if (!finite_command(c)) {  // never integrate a non-finite input
      ms.status = Status::rejected;
      continue;
    }
    const HeldInput u{spec_.hold, &c, grid_.t(k)};
    ExtraTorque w = dist_[m].torque_at(t_ns);
    w.motor += extra_[m].motor;
    w.link += extra_[m].link;
    integ_.advance(models_[m], ms.x, u, w, k, ms.nodes);
    if (diverged(ms.x)) ms.status = Status::diverged;
  }
  out_.step = k + 1;
  for (std::size_t m = 0; m < out_.members.size(); ++m)
    if (out_.members[m].status == Status::ok) measure(m);
  return out_;
}

std::unique_ptr<PlantStepper> make_plant(const PlantFactory& f, const EpisodeSpec& spec) {
  if (f) return f(spec);
  return std::make_unique<PlantRole>(spec);
}

}  // namespace fjr
