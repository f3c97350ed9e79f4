#pragma once
// The single-link flexible-joint robot, eq. (1) of the paper:
//   x1' = x2
//   x2' = f1(x1) + nu3 x3          f1 = nu1 x1 + nu2 sin x1
//   x3' = x4
//   x4' = f2(x1,x3) + nu5 u        f2 = nu4 (x1 - x3)
// with nu1 = -k/I, nu2 = s Mgl/I, nu3 = k/I, nu4 = k/Jm, nu5 = 1/Jm.
#include "fjr/spec.hpp"

namespace fjr {

struct Nu {
  double nu1, nu2, nu3, nu4, nu5;
  static Nu of(const PlantParams& p) {
    return {-p.k / p.I, p.gravity_sign * p.Mgl / p.I, p.k / p.I, p.k / p.Jm, 1.0 / p.Jm};
  }
};

// Torques acting on the plant beside the control input.
struct ExtraTorque {
  double motor = 0.0;  // added to u [N m]
  double link = 0.0;   // on the link [N m]: x2' += link / I
};

// x' of eq. (1) for input u and extra torques w.
Vec4 plant_rhs(const PlantParams& p, const Vec4& x, double u, const ExtraTorque& w = {});

// Total energy E = I x2^2/2 + Jm x4^2/2 + k (x1 - x3)^2/2 + s Mgl cos x1, conserved for u = 0.
double plant_energy(const PlantParams& p, const Vec4& x);

}  // namespace fjr
