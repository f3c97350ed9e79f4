#pragma once
// The coefficients of the paper's model, eq. (1), from the physical parameters: shared by the
// plant (which integrates eq. (1)) and the controller (whose law, eq. (7), is built on them).
//   nu1 = -k/I, nu2 = s Mgl/I, nu3 = k/I, nu4 = k/Jm, nu5 = 1/Jm   (s = gravity_sign)
#include "fjr/core/spec.hpp"

namespace fjr {

struct Nu {
  double nu1, nu2, nu3, nu4, nu5;
  static Nu of(const PlantParams& p) {
    return {-p.k / p.I, p.gravity_sign * p.Mgl / p.I, p.k / p.I, p.k / p.Jm, 1.0 / p.Jm};
  }
};

}  // namespace fjr
