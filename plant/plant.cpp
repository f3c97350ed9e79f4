#include "fjr/plant.hpp"

#include <cmath>

namespace fjr {

Vec4 plant_rhs(const PlantParams& p, const Vec4& x, double u, const ExtraTorque& w) {
  const Nu nu = Nu::of(p);
  // x2' = nu1 x1 + nu2 sin x1 + nu3 x3 + w_link / I
  // x4' = nu4 (x1 - x3) + nu5 (u + w_motor)
  return {x[1], nu.nu1 * x[0] + nu.nu2 * std::sin(x[0]) + nu.nu3 * x[2] + w.link / p.I, x[3],
          nu.nu4 * (x[0] - x[2]) + nu.nu5 * (u + w.motor)};
}

double plant_energy(const PlantParams& p, const Vec4& x) {
  const double dq = x[0] - x[2];
  return 0.5 * p.I * x[1] * x[1] + 0.5 * p.Jm * x[3] * x[3] + 0.5 * p.k * dq * dq +
         p.gravity_sign * p.Mgl * std::cos(x[0]);
}

}  // namespace fjr
