#pragma once
// What the plant role does, whoever computes it: PlantState(0), then PlantState(k+1) from
// ControlCommand(k). Two implementations: PlantRole (eq. (1), plant_role.hpp) and fmi::FmuPlant
// (a co-simulation FMU, fmi/fjr/fmi/fmu_plant.hpp). The in-process loop and the plant node
// both step the plant through this interface only.
#include <cstdint>
#include <functional>
#include <memory>

#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

class PlantStepper {
 public:
  virtual ~PlantStepper() = default;
  // PlantState(0): x0 and its measurement.
  virtual const PlantStateData& initial() = 0;
  // Applies ControlCommand(k) over [t_k, t_{k+1}] and returns PlantState(k+1).
  virtual const PlantStateData& advance(const CommandData& cmd) = 0;
  virtual std::int64_t step() const = 0;
};

// Makes the plant of one episode; an empty factory means the built-in PlantRole.
using PlantFactory = std::function<std::unique_ptr<PlantStepper>(const EpisodeSpec&)>;
std::unique_ptr<PlantStepper> make_plant(const PlantFactory& f, const EpisodeSpec& spec);

}  // namespace fjr
