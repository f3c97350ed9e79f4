#include "fjr/fmi/fmu_plant.hpp"

#include <cmath>
#include <iostream>
#include <stdexcept>
#include <utility>

#include "fjr/core/input_error.hpp"
#include "fjr/fmi/variables.hpp"

namespace fjr::fmi {

namespace {
std::uint32_t var_of(const Fmu& fmu, const std::string& name, const char* causality,
                     const std::string& key) {
  const auto it = fmu.variables().find(name);
  if (it == fmu.variables().end() || it->second.causality != causality)
    throw InputError(fmu.path() + ": the plant FMU has no Float64 " + causality + " named '" +
                     name + "' (" + key + ")");
  return it->second.vr;
}
}  // namespace

PlantFmuVars plant_fmu_vars(const Fmu& fmu, const PlantFmuSpec& spec) {
  PlantFmuVars v;
  v.u = var_of(fmu, spec.u, "input", "plant.inputs.u");
  for (std::size_t i = 0; i < 4; ++i)
    v.x[i] = var_of(fmu, spec.x[i], "output", "plant.outputs.x" + std::to_string(i + 1));
  return v;
}

void add_node_vars(const Fmu& fmu, int n, PlantFmuVars& vars) {
  vars.nodes.clear();
  for (int j = 1; j <= n; ++j) {
    std::array<std::uint32_t, 4> vr{};
    for (int i = 1; i <= 4; ++i)
      vr[static_cast<std::size_t>(i - 1)] =
          var_of(fmu, node_output_name(j, i), "output",
                 "the state at Gauss-Legendre node " + std::to_string(j) + " of " +
                     std::to_string(n) + " (nodes:), for the cost");
    vars.nodes.push_back(vr);
  }
  if (fmu.variables().count(node_output_name(n + 1, 1)) != 0)
    throw InputError(fmu.path() + ": the plant FMU reports more than the episode's nodes = " +
                     std::to_string(n) + " node states (export it with the same nodes:)");
}

FmuPlant::FmuPlant(std::shared_ptr<const Fmu> fmu, PlantFmuVars vars, const EpisodeSpec& spec)
    : fmu_(std::move(fmu)), vars_(std::move(vars)), spec_(spec) {
  const std::size_t B = spec_.members.size();
  const double T = static_cast<double>(spec_.steps * spec_.h_ns) * 1e-9;
  x0_.members.resize(B);
  for (std::size_t m = 0; m < B; ++m) {
    inst_.push_back(std::make_unique<FmuInstance>(*fmu_, "member" + std::to_string(m)));
    inst_[m]->begin_initialization(T);
    inst_[m]->end_initialization();
  }
  out_ = x0_;
  for (std::size_t m = 0; m < B; ++m) read_outputs(m, false);
  x0_ = out_;
}

const PlantStateData& FmuPlant::initial() {
  if (out_.step != 0)
    throw std::logic_error("an FMU plant cannot go back to step 0 (one FmuPlant per episode)");
  out_ = x0_;
  return out_;
}

// x(t_k) and, after a step, x at its nodes, from the FMU's outputs; y = x (no sensor noise).
void FmuPlant::read_outputs(std::size_t m, bool with_nodes) {
  MemberState& ms = out_.members[m];
  for (std::size_t i = 0; i < 4; ++i) ms.x[i] = inst_[m]->get(vars_.x[i]);
  if (with_nodes)
    for (std::size_t j = 0; j < vars_.nodes.size(); ++j)
      for (std::size_t i = 0; i < 4; ++i) ms.nodes[j][i] = inst_[m]->get(vars_.nodes[j][i]);
  ms.y = ms.x;
  if (diverged(ms.x)) ms.status = Status::diverged;
}

const PlantStateData& FmuPlant::advance(const CommandData& cmd) {
  const std::int64_t k = out_.step;
  const double t_k = static_cast<double>(k * spec_.h_ns) * 1e-9;  // as the TimeGrid computes it
  const double h = static_cast<double>(spec_.h_ns) * 1e-9;
  for (std::size_t m = 0; m < out_.members.size(); ++m) {
    MemberState& ms = out_.members[m];
    if (ms.status != Status::ok) continue;  // masked: frozen
    const MemberCommand& c = cmd.members[m];
    if (c.status != Status::ok || !std::isfinite(c.u)) {
      ms.status = c.status != Status::ok ? c.status : Status::rejected;
      continue;
    }
    try {
      inst_[m]->set(vars_.u, c.u);
      inst_[m]->do_step(t_k, h);
      read_outputs(m, true);
    } catch (const FmuError& e) {
      std::cerr << "fjr: plant FMU, member " << m << ", step " << k << ": " << e.what() << "\n";
      ms.status = Status::rejected;
    }
  }
  out_.step = k + 1;
  return out_;
}

PlantFactory fmu_plant_factory(const PlantFmuSpec& spec) {
  std::shared_ptr<const Fmu> fmu;
  try {
    fmu = std::make_shared<const Fmu>(spec.path);
  } catch (const FmuError& e) {
    throw InputError(std::string("plant.fmu: ") + e.what());
  }
  const PlantFmuVars vars = plant_fmu_vars(*fmu, spec);
  return [fmu, vars](const EpisodeSpec& ep) -> std::unique_ptr<PlantStepper> {
    PlantFmuVars v = vars;
    add_node_vars(*fmu, ep.nodes, v);
    try {
      return std::make_unique<FmuPlant>(fmu, std::move(v), ep);
    } catch (const FmuError& e) {  // instantiation or initialisation refused
      throw InputError(std::string("plant.fmu: ") + e.what());
    }
  };
}

}  // namespace fjr::fmi
