#include "fjr/plant/plant.hpp"

#include <cmath>

namespace fjr {

Vec4 plant_rhs(const PlantParams& p, const Vec4& x, double u, const ExtraTorque& w) {
  return plant_rhs(PlantModel(p), x, u, w);
}

double plant_energy(const PlantParams& p, const Vec4& x) {
  const double dq = x[0] - x[2];
  return 0.5 * p.I * x[1] * x[1] + 0.5 * p.Jm * x[3] * x[3] + 0.5 * p.k * dq * dq +
         p.gravity_sign * p.Mgl * std::cos(x[0]);
}

}  // namespace fjr
