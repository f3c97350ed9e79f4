#pragma once
// The hold: the input a command applies inside its step [t_k, t_k+1]. Shared by the plant
// (which applies it) and the controller (which integrates the cost of what was applied).
#include "fjr/core/spec.hpp"
#include "fjr/core/step_data.hpp"

namespace fjr {

// zoh:    u(t, x) = u_k
// affine: u(t, x) = u_k + K_k (x - x_k) + g_k (t - t_k)
inline double held_input(Hold hold, const MemberCommand& c, double t_k, double t, const Vec4& x) {
  if (hold == Hold::zoh) return c.u;
  double u = c.u;
  for (std::size_t i = 0; i < 4; ++i) u += c.K[i] * (x[i] - c.x_ref[i]);
  return u + c.g * (t - t_k);
}

}  // namespace fjr
