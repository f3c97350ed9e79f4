#pragma once
// A plain fixed-step master for fjr's controller and plant FMUs: at every communication point
// t_k = k h the plant's outputs x1..x4 go to the controller's inputs, its output u to the
// plant's input u (held over the step: zero-order hold), then both step to t_k+1. This is the
// loop of `fjr run --in-process` with FMUs for the roles (docs/fmi.md).
#include <array>
#include <cstdint>
#include <functional>

#include "fjr/core/spec.hpp"
#include "fjr/fmi/importer.hpp"

namespace fjr::fmi {

// What the master saw at t_k: the plant's outputs (x at t_k and at the nodes of the step that
// led there, unused at k = 0) and the controller's (u, u_ss, e1..e4 at those x).
struct PairStep {
  std::int64_t k = 0;
  Vec4 x{};
  std::array<Vec4, kMaxNodes> nodes{};
  int n_nodes = 0;
  double u = 0.0, u_ss = 0.0;
  Vec4 e{};
};

// Runs steps 0..N (N = steps; at k = N only the outputs are read) and calls on_step at every
// communication point; throws FmuError from the FMUs' calls.
void run_pair(const Fmu& controller, const Fmu& plant, std::int64_t h_ns, std::int64_t steps,
              const std::function<void(const PairStep&)>& on_step);

}  // namespace fjr::fmi
