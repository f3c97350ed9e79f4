#pragma once
// The per-step data that the three roles exchange, as plain structs. The in-process loop
// passes these directly; cosim/ copies them to and from the IDL types field by field.
#include <cstdint>
#include <vector>

#include "fjr/core/spec.hpp"

namespace fjr {

// Per-member state of the plant at t_k, with the true state at the Gauss-Legendre nodes of
// the step [t_{k-1}, t_k] that led there (unused at k = 0).
struct MemberState {
  Status status = Status::ok;
  Vec4 x{};                             // true state x(t_k)
  Vec4 y{};                             // measured state (x plus sensor noise)
  std::array<Vec4, kMaxNodes> nodes{};  // x at t_{k-1} + c_j h, j < nodes
};

struct PlantStateData {
  std::int64_t step = 0;
  std::vector<MemberState> members;
};

// x_d and its derivatives at t_k and at the nodes of [t_k, t_{k+1}].
struct ReferenceData {
  std::int64_t step = 0;
  RefPoint at_step{};
  std::array<RefPoint, kMaxNodes> nodes{};
};

// The command for [t_k, t_{k+1}]: u(t,x) = u + K (x - x_k) + g (t - t_k) for the affine hold,
// u alone for the zero-order hold. x_k is the measured state the law was evaluated at.
struct MemberCommand {
  Status status = Status::ok;
  double u = 0.0;
  Vec4 K{};
  double g = 0.0;
  Vec4 x_ref{};  // the state x_k the affine terms are taken about
};

struct CommandData {
  std::int64_t step = 0;
  std::vector<MemberCommand> members;
};

}  // namespace fjr
