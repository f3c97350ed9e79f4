#include "fjr/fmi/fmu_model.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "fjr/controller/backstepping.hpp"

namespace fjr::fmi {

namespace {
// The controller never ends an episode by itself: its N is beyond any stop time.
constexpr std::int64_t kOpenEnded = std::numeric_limits<std::int64_t>::max() / 4;
}  // namespace

FmuModel::FmuModel(StartValues start)
    : spec_(std::move(start.spec)), role_(start.role), token_(std::move(start.token)) {
  spec_.steps = kOpenEnded;
  start_spec_ = spec_;
  vars_ = variables(role_, Shape::of(spec_));
  const bool c = role_ == FmuRole::controller;
  in0_ = vr_of(vars_, c ? "x1" : "u");
  out0_ = vr_of(vars_, c ? "u" : "x1");
  reset();
}

void FmuModel::reset() {
  spec_ = start_spec_;
  values_.assign(vars_.size(), 0.0);
  for (const Variable& v : vars_)
    if (v.get) values_[v.vr] = v.get(spec_);
  initialized_ = built_ = false;
  dirty_ = true;
  k_ = 0;
  error_.clear();
}

bool FmuModel::fail(std::string why) {
  error_ = std::move(why);
  return false;
}

bool FmuModel::set(std::uint32_t vr, double value) {
  if (vr >= vars_.size()) return fail("no variable with value reference " + std::to_string(vr));
  const Variable& v = vars_[vr];
  if (v.causality == Causality::input) {
    values_[vr] = value;
    dirty_ = true;
    return true;
  }
  if (v.causality != Causality::parameter)
    return fail("variable '" + v.name + "' (" + to_string(v.causality) + ") cannot be set");
  if (initialized_)
    return fail("parameter '" + v.name + "' is fixed: set it before ExitInitializationMode");
  if (!std::isfinite(value)) return fail("parameter '" + v.name + "' must be finite");
  v.set(spec_, value);
  values_[vr] = v.get(spec_);
  built_ = false;
  return true;
}

void FmuModel::build() {
  reference_.reset();
  controller_.reset();
  plant_.reset();
  if (role_ == FmuRole::controller) {
    reference_ = std::make_unique<ReferenceRole>(spec_);
    controller_ = std::make_unique<ControllerRole>(spec_);
  } else {
    plant_ = std::make_unique<PlantRole>(spec_);
    const MemberState& ms = plant_->initial().members[0];
    for (std::uint32_t i = 0; i < 4; ++i) values_[out0_ + i] = ms.y[i];
  }
  built_ = true;
  dirty_ = true;
}

void FmuModel::evaluate() {
  if (role_ != FmuRole::controller || !dirty_) return;
  // ControlCommand(k) = the law (7) at the inputs y_k and x_d of step k, as the in-process loop.
  PlantStateData s;
  s.step = k_;
  s.members.resize(1);
  for (std::uint32_t i = 0; i < 4; ++i) s.members[0].y[i] = s.members[0].x[i] = values_[in0_ + i];
  const ReferenceData ref = reference_->sample(k_);
  const CommandData& cmd = controller_->on_state(s, ref);
  const std::uint32_t u = out0_;  // u, u_ss, e1..e4
  values_[u] = cmd.members[0].u;
  values_[u + 1] = u_ss(Nu::of(spec_.model), ref.at_step);
  for (std::uint32_t i = 0; i < 4; ++i) values_[u + 2 + i] = controller_->errors()[0][i];
  dirty_ = false;
}

bool FmuModel::get(std::uint32_t vr, double& value) {
  if (vr >= vars_.size()) return fail("no variable with value reference " + std::to_string(vr));
  if (vars_[vr].causality == Causality::output || vars_[vr].causality == Causality::independent) {
    if (!built_) build();
    evaluate();
  }
  value = vr == 0 ? static_cast<double>(k_ * spec_.h_ns) * 1e-9 : values_[vr];
  return true;
}

bool FmuModel::get(const std::uint32_t* vr, std::size_t n, double* values) {
  for (std::size_t i = 0; i < n; ++i)
    if (!get(vr[i], values[i])) return false;
  return true;
}

bool FmuModel::set(const std::uint32_t* vr, std::size_t n, const double* values) {
  for (std::size_t i = 0; i < n; ++i)
    if (!set(vr[i], values[i])) return false;
  return true;
}

bool FmuModel::exit_initialization() {
  if (spec_.h_ns <= 0) return fail("parameter h must be positive");
  if (spec_.max_substep_s <= 0.0) return fail("parameter max_substep must be positive");
  if (!built_) build();
  initialized_ = true;
  return true;
}

bool FmuModel::do_step(double t, double h) {
  if (!initialized_) return fail("DoStep before ExitInitializationMode");
  if (std::llround(h * 1e9) != spec_.h_ns)
    return fail("communication step " + std::to_string(h) + " s is not the parameter h = " +
                ns_text(spec_.h_ns) + " s (the FMU's fixed step sequence is made for h)");
  if (std::llround(t * 1e9) != k_ * spec_.h_ns)
    return fail("communication point " + std::to_string(t) +
                " s is not the next step t_k = " + ns_text(k_ * spec_.h_ns) + " s");
  if (role_ == FmuRole::controller) {
    evaluate();  // the command of step k exists whether or not the master read it
    if (!std::isfinite(values_[out0_]))
      return fail("the law is not finite at step " + std::to_string(k_));
  } else {
    CommandData cmd;  // zero-order hold: u over [t_k, t_k+1]
    cmd.step = k_;
    cmd.members.resize(1);
    cmd.members[0].u = values_[in0_];  // u, tau_motor, tau_link
    plant_->set_extra_torque(0, {values_[in0_ + 1], values_[in0_ + 2]});
    const MemberState& ms = plant_->advance(cmd).members[0];
    if (ms.status != Status::ok)
      return fail(std::string("plant ") + fjr::to_string(ms.status) + " at step " +
                  std::to_string(k_ + 1) +
                  (ms.status == Status::rejected ? " (non-finite input)" : ""));
    for (std::uint32_t i = 0; i < 4; ++i) values_[out0_ + i] = ms.y[i];  // x1..x4, node outputs
    for (std::uint32_t j = 0; j < static_cast<std::uint32_t>(spec_.nodes); ++j)
      for (std::uint32_t i = 0; i < 4; ++i) values_[out0_ + 4 + 4 * j + i] = ms.nodes[j][i];
  }
  ++k_;
  dirty_ = true;
  return true;
}

std::string path_of_file_uri(const std::string& uri) {
  std::string p = uri;
  if (p.rfind("file:", 0) == 0) {
    p = p.substr(5);
    if (p.rfind("//", 0) == 0) {
      p = p.substr(2);
      const auto slash = p.find('/');
      p = slash == std::string::npos ? "/" : p.substr(slash);  // "" or "localhost" host
    }
  }
  std::string out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] == '%' && i + 2 < p.size()) {
      out += static_cast<char>(std::stoi(p.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += p[i];
    }
  }
  return out;
}

StartValues read_start_values(const std::string& resource_dir) {
  std::string dir = resource_dir;
  if (!dir.empty() && dir.back() != '/') dir += '/';
  std::ifstream in(dir + kStartFile, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + dir + kStartFile);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_start_values(text.str());
}

}  // namespace fjr::fmi
