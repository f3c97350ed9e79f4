#pragma once
// A co-simulation FMU as the plant of a lane (`plant: {fmu: ...}`, docs/fmi.md): the second
// implementation of PlantStepper beside PlantRole. One FMU instance per ensemble member; at
// every step the member's u_k is set on the FMU's input and DoStep is called from t_k = k h
// with the scenario's h (zero-order hold); x1..x4 and the Gauss-Legendre node states are the
// FMU's outputs. An FMU is native code run inside this process: it is trusted code.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fjr/core/plant_fmu.hpp"
#include "fjr/fmi/importer.hpp"
#include "fjr/plant/plant_stepper.hpp"

namespace fjr::fmi {

// The value references the plant needs, checked against the FMU's description.
struct PlantFmuVars {
  std::uint32_t u = 0;
  std::array<std::uint32_t, 4> x{};
  std::vector<std::array<std::uint32_t, 4>> nodes;  // node<j>.x<i>, j = 1..nodes
};

// The variables of `spec` in `fmu`: u an input, x1..x4 outputs; throws InputError naming
// what is missing (the FMU's path, the variable, the scenario key that maps it).
PlantFmuVars plant_fmu_vars(const Fmu& fmu, const PlantFmuSpec& spec);
// Adds node<j>.x<i> for the episode's nodes j = 1..n; throws InputError when the FMU lacks them
// or has more (its nodes would not be the episode's Gauss-Legendre nodes).
void add_node_vars(const Fmu& fmu, int n, PlantFmuVars& vars);

class FmuPlant final : public PlantStepper {
 public:
  // Instantiates and initialises one instance per member (throws FmuError).
  FmuPlant(std::shared_ptr<const Fmu> fmu, PlantFmuVars vars, const EpisodeSpec& spec);
  const PlantStateData& initial() override;
  // A member whose command is not ok or not finite is masked (rejected) and never stepped; an
  // FMU call that fails masks its member (rejected, the FMU's message on stderr); a non-finite
  // output masks it as diverged.
  const PlantStateData& advance(const CommandData& cmd) override;
  std::int64_t step() const override { return out_.step; }

 private:
  void read_outputs(std::size_t m, bool with_nodes);
  std::shared_ptr<const Fmu> fmu_;
  PlantFmuVars vars_;
  EpisodeSpec spec_;
  std::vector<std::unique_ptr<FmuInstance>> inst_;
  PlantStateData x0_, out_;
};

// Loads the FMU of `spec` once and checks its variables (InputError, exit 2, when the file is
// not an FMU or lacks them); the factory makes an FmuPlant per episode on that FMU.
PlantFactory fmu_plant_factory(const PlantFmuSpec& spec);

}  // namespace fjr::fmi
