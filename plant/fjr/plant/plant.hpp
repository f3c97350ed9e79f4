#pragma once
// The single-link flexible-joint robot, eq. (1) of the paper:
//   x1' = x2
//   x2' = f1(x1) + nu3 x3          f1 = nu1 x1 + nu2 sin x1
//   x3' = x4
//   x4' = f2(x1,x3) + nu5 u        f2 = nu4 (x1 - x3)
// with nu1 = -k/I, nu2 = s Mgl/I, nu3 = k/I, nu4 = k/Jm, nu5 = 1/Jm.
#include <cmath>

#include "fjr/core/model.hpp"
#include "fjr/core/spec.hpp"

namespace fjr {

// Torques acting on the plant beside the control input.
struct ExtraTorque {
  double motor = 0.0;  // added to u [N m]
  double link = 0.0;   // on the link [N m]: x2' += link / I
};

// The plant's immutable coefficients, computed once from its parameters.
struct PlantModel {
  Nu nu;
  double inv_I;
  explicit PlantModel(const PlantParams& p) : nu(Nu::of(p)), inv_I(1.0 / p.I) {}
};

// x' of eq. (1) for input u and extra torques w.
inline Vec4 plant_rhs(const PlantModel& m, const Vec4& x, double u, const ExtraTorque& w = {}) {
  // x2' = nu1 x1 + nu2 sin x1 + nu3 x3 + w_link / I
  // x4' = nu4 (x1 - x3) + nu5 (u + w_motor)
  const Nu& nu = m.nu;
  return {x[1], nu.nu1 * x[0] + nu.nu2 * std::sin(x[0]) + nu.nu3 * x[2] + w.link * m.inv_I, x[3],
          nu.nu4 * (x[0] - x[2]) + nu.nu5 * (u + w.motor)};
}
Vec4 plant_rhs(const PlantParams& p, const Vec4& x, double u, const ExtraTorque& w = {});

// Total energy E = I x2^2/2 + Jm x4^2/2 + k (x1 - x3)^2/2 + s Mgl cos x1, conserved for u = 0.
double plant_energy(const PlantParams& p, const Vec4& x);

}  // namespace fjr
