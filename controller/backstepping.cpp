#include "fjr/controller/backstepping.hpp"

#include <unsupported/Eigen/AutoDiff>

namespace fjr {

LawTerms<double> law(const Nu& nu, const Gains& l, const Vec4& x, const RefPoint& d) {
  return backstepping_law<double, double>(nu, l, x.data(), d.data());
}

LawLinearisation law_linearised(const Nu& nu, const Gains& l, const Vec4& x, const RefPoint& d) {
  // Forward mode over (x1, x2, x3, x4, t): x_i carries the unit vector e_i, and x_d^(i) carries
  // x_d^(i+1) in the t slot, so du/dt comes out as sum_i du/d(x_d^(i)) x_d^(i+1).
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, 5, 1>>;
  AD xa[4], da[5];
  for (int i = 0; i < 4; ++i) xa[i] = AD(x[static_cast<std::size_t>(i)], 5, i);
  for (int i = 0; i < 5; ++i) {
    da[i] = AD(d[static_cast<std::size_t>(i)], Eigen::Matrix<double, 5, 1>::Zero());
    da[i].derivatives()(4) = d[static_cast<std::size_t>(i) + 1];
  }
  const LawTerms<AD> r = backstepping_law<AD, AD>(nu, l, xa, da);
  LawLinearisation out;
  out.u = r.u.value();
  out.e = {r.e1.value(), r.e2.value(), r.e3.value(), r.e4.value()};
  for (int i = 0; i < 4; ++i) out.K[static_cast<std::size_t>(i)] = r.u.derivatives()(i);
  out.g = r.u.derivatives()(4);
  return out;
}

double u_ss(const Nu& nu, const RefPoint& d) {
  const double s = std::sin(d[0]), c = std::cos(d[0]);
  return (d[4] - nu.nu1 * nu.nu4 * d[0] - nu.nu3 * nu.nu4 * d[0] + nu.nu4 * d[2] - nu.nu1 * d[2] -
          nu.nu2 * d[2] * c - nu.nu2 * nu.nu4 * s + nu.nu2 * d[1] * d[1] * s) /
         (nu.nu3 * nu.nu5);
}

double law_closed_form(const Nu& nu, const Gains& lam, const Vec4& e, const RefPoint& d) {
  const double n1 = nu.nu1, n2 = nu.nu2, n3 = nu.nu3, n4 = nu.nu4;
  const double l1 = lam[0], l2 = lam[1], l3 = lam[2], l4 = lam[3];
  const double e1 = e[0], e2 = e[1], e3 = e[2], e4 = e[3];
  const double xd = d[0], dxd = d[1], ddxd = d[2], d4xd = d[4];
  const double s = std::sin(xd + e1), c = std::cos(xd + e1);
  const double l1s = l1 * l1;
  // alpha_1..alpha_4 of Sec. 3.3
  const double a1 = 1 + n3 * n3 - n3 * n4 - 3 * l1s + l1s * l1s + n4 * (l1s - 1) - 2 * l1 * l2 -
                    n1 * (n4 + l1s - 1) - l2 * l2;
  const double a2 = -(l1 + l2) * (n4 - l1s + l2 * l2) + n1 * (l1 + l2) +
                    n3 * n3 * (l1 + 2 * l2 + l3) - 2 * (l1s - 1) * (l1 + l2);
  const double a3 =
      n3 * (l1s + l1 * l2 + l2 * l2 + (l1 + l2) * l3 + l3 * l3) + n3 * (n4 - n1 - n3 * n3 - 2);
  const double a4 = -n3 * (l1 + l2 + l3 + l4);
  // gamma_1..gamma_5 of Sec. 3.3
  const double g1 = -n3 * n4 * xd + n4 * ddxd + d4xd - n1 * n4 * xd - n1 * ddxd;
  const double g2 =
      -n2 * ddxd * c - n2 * n4 * s + n2 * dxd * dxd * s + (e1 * l1 + e2) * (e1 * l1 + e2) * n2 * s;
  const double g3 = (-n2 * (l1s - 1) * c - 2 * n2 * (dxd + e2) * l1 * s) * e1;
  const double g4 = (n2 * (l1 + l2) * c + 2 * n2 * (dxd - e1 * l1) * s) * e2;
  const double g5 = -n3 * n2 * c * e3;
  return (g1 + g2 + g3 + g4 + g5 + a1 * e1 + a2 * e2 + a3 * e3 + a4 * e4) / (n3 * nu.nu5);
}

Vec4 zero_error_state(const Nu& nu, const Gains& l, const RefPoint& d) {
  // e1 = 0 and e2 = 0 give x1 = x_d, x2 = phi1 = x_d'; phi2 depends on x1, x2 only and phi3 on
  // x1..x3 only, so x3 = phi2 and then x4 = phi3.
  Vec4 x{d[0], d[1], 0.0, 0.0};
  x[2] = law(nu, l, x, d).phi2;
  x[3] = law(nu, l, x, d).phi3;
  return x;
}

Eigen::Matrix4d error_matrix(double nu3, const Gains& l) {
  Eigen::Matrix4d A;
  // eq. (8)
  A << -l[0], 1, 0, 0,    //
      -1, -l[1], nu3, 0,  //
      0, -nu3, -l[2], 1,  //
      0, 0, -1, -l[3];
  return A;
}

Eigen::Vector4cd error_eigenvalues(double nu3, const Gains& l) {
  Eigen::EigenSolver<Eigen::Matrix4d> es(error_matrix(nu3, l), false);
  return es.eigenvalues();
}

bool is_hurwitz(double nu3, const Gains& l) {
  for (double m : routh_hurwitz_margins(nu3, l))
    if (!(m > 0.0)) return false;
  return true;
}

std::array<double, 6> routh_hurwitz_margins(double nu3, const Gains& l) {
  // det(sI - A) = s^4 + a3 s^3 + a2 s^2 + a1 s + a0 by Faddeev-LeVerrier:
  //   M_1 = A, c_{n-k} = -tr(M_k)/k, M_{k+1} = A (M_k + c_{n-k} I).
  const Eigen::Matrix4d A = error_matrix(nu3, l);
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d M = A;
  const double a3 = -M.trace();
  M = A * (M + a3 * I);
  const double a2 = -M.trace() / 2.0;
  M = A * (M + a2 * I);
  const double a1 = -M.trace() / 3.0;
  M = A * (M + a1 * I);
  const double a0 = -M.trace() / 4.0;
  // Routh-Hurwitz for a quartic: a3, a2, a1, a0 > 0, a3 a2 - a1 > 0,
  // a1 (a3 a2 - a1) - a3^2 a0 > 0.
  return {a3, a2, a1, a0, a3 * a2 - a1, a1 * (a3 * a2 - a1) - a3 * a3 * a0};
}

}  // namespace fjr
