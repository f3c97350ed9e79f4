#pragma once
// A plain fixed-step master for fjr's controller and plant FMUs: at every communication point
// t_k = k h the plant's outputs x1..x4 go to the controller's inputs, its output u to the
// plant's input u (held over the step: zero-order hold), then both step to t_k+1. This is the
// loop of `fjr run --in-process` with FMUs for the roles (docs/fmi.md).
#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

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

// A wire the FMUs given cannot take (a name, an output or an input that is not there): the
// user's input, not a failure of an FMU's call.
struct ConnectionError : FmuError {
  using FmuError::FmuError;
};

// A connection of a general master: FMU `from`'s output variable to FMU `to`'s input.
struct Connection {
  std::size_t from = 0, to = 0;  // indices into the FMUs
  std::string output, input;     // variable names
};

// "NAME.VAR=NAME2.VAR2" (NAME: an FMU's name in `names`; a variable name may itself contain dots,
// the FMU's name may not) -> a Connection; ConnectionError naming the flag's text when a name is
// not an FMU of `names`.
Connection parse_connection(const std::string& text, const std::vector<std::string>& names);

// The general fixed-step master (`fjr fmu run A.fmu B.fmu ... --connect ...`): at every
// communication point t_k = k h, Gauss-Seidel in the order of `fmus`: each FMU gets its inputs
// from the newest values of the outputs connected to them (an output not read yet leaves the
// input at its start value), then its outputs are read; before the step every input is set once
// more from the newest outputs (so a plant listed before its controller still steps with u_k),
// then every FMU steps to t_k+1. For fjr's controller and plant FMUs this is run_pair's loop.
// `on_step(k, values)` gets every FMU's Float64 outputs at t_k in the order of `columns`
// ("NAME.VAR", filled before the first call). Throws ConnectionError for a wire to a variable
// that is not an output / input, FmuError from the FMUs' calls.
void run_connected(const std::vector<const Fmu*>& fmus, const std::vector<std::string>& names,
                   const std::vector<Connection>& connections, std::int64_t h_ns,
                   std::int64_t steps, std::vector<std::string>& columns,
                   const std::function<void(std::int64_t, const std::vector<double>&)>& on_step);

}  // namespace fjr::fmi
