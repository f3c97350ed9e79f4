#pragma once
// The backstepping law (7) of the paper, templated on the scalar type so that Eigen's
// AutoDiffScalar gives its exact partial derivatives with respect to x and t.
#include <Eigen/Dense>
#include <cmath>

#include "fjr/core/model.hpp"
#include "fjr/core/spec.hpp"

namespace fjr {

template <class T>
struct LawTerms {
  T e1, e2, e3, e4;  // error coordinates (2)-(5)
  T phi1, phi2, phi3;
  T u;  // control law (7)
};

// Eq. (7) with the recursion of Sec. 3.1 (d[i] = x_d^(i), i = 0..4):
//   e1 = x1 - x_d,  phi1 = x_d' - l1 e1,  e2 = x2 - phi1
//   phi2 = (-f1 + phi1' - e1 - l2 e2)/nu3,  e3 = x3 - phi2
//   phi3 = phi2' - nu3 e2 - l3 e3,  e4 = x4 - phi3
//   u = (-f2 + phi3' - e3 - l4 e4)/nu5
// every time derivative taken along eq. (1), which leaves u out of phi1'..phi3'.
template <class T, class D>
LawTerms<T> backstepping_law(const Nu& nu, const Gains& l, const T* x, const D* d) {
  using std::cos;
  using std::sin;
  const T& x1 = x[0];
  const T& x2 = x[1];
  const T& x3 = x[2];
  const T& x4 = x[3];
  const T s1 = sin(x1), c1 = cos(x1);
  const T f1 = nu.nu1 * x1 + nu.nu2 * s1;
  const T df1 = (nu.nu1 + nu.nu2 * c1) * x2;  // f1' = (nu1 + nu2 cos x1) x2
  const T x2dot = f1 + nu.nu3 * x3;           // x2'
  const T x2ddot = df1 + nu.nu3 * x4;         // x2''
  const T ddf1 = (nu.nu1 + nu.nu2 * c1) * x2dot - nu.nu2 * s1 * x2 * x2;  // f1''
  const T e1 = x1 - d[0];
  const T de1 = x2 - d[1];
  const T dde1 = x2dot - d[2];
  const T ddde1 = x2ddot - d[3];
  const T phi1 = d[1] - l[0] * e1;
  const T dphi1 = d[2] - l[0] * de1;
  const T ddphi1 = d[3] - l[0] * dde1;
  const T dddphi1 = d[4] - l[0] * ddde1;
  const T e2 = x2 - phi1;
  const T de2 = x2dot - dphi1;
  const T dde2 = x2ddot - ddphi1;
  const T phi2 = (-f1 + dphi1 - e1 - l[1] * e2) / nu.nu3;
  const T dphi2 = (-df1 + ddphi1 - de1 - l[1] * de2) / nu.nu3;
  const T ddphi2 = (-ddf1 + dddphi1 - dde1 - l[1] * dde2) / nu.nu3;
  const T e3 = x3 - phi2;
  const T de3 = x4 - dphi2;
  const T phi3 = dphi2 - nu.nu3 * e2 - l[2] * e3;
  const T dphi3 = ddphi2 - nu.nu3 * de2 - l[2] * de3;
  const T e4 = x4 - phi3;
  const T f2 = nu.nu4 * (x1 - x3);
  const T u = (-f2 + dphi3 - e3 - l[3] * e4) / nu.nu5;
  return {e1, e2, e3, e4, phi1, phi2, phi3, u};
}

// The law and its exact partial derivatives at (t_k, x_k): what the affine hold needs.
struct LawLinearisation {
  double u = 0.0;
  Vec4 e{};
  Vec4 K{};        // du/dx
  double g = 0.0;  // du/dt = sum_i du/d(x_d^(i)) x_d^(i+1), involves x_d^(5)
};

// Value of the law (7) and the error coordinates, in doubles.
LawTerms<double> law(const Nu& nu, const Gains& l, const Vec4& x, const RefPoint& d);
// u and its partial derivatives by forward-mode automatic differentiation.
LawLinearisation law_linearised(const Nu& nu, const Gains& l, const Vec4& x, const RefPoint& d);

// Steady-state input of Sec. 3.3 (the law at e = 0):
//   u_ss = (x_d^(4) - nu1 nu4 x_d - nu3 nu4 x_d + nu4 x_d'' - nu1 x_d'' - nu2 x_d'' cos x_d
//           - nu2 nu4 sin x_d + nu2 x_d'^2 sin x_d) / (nu3 nu5)
double u_ss(const Nu& nu, const RefPoint& d);

// The closed form of Sec. 3.3: u = (sum gamma_i + sum alpha_i e_i)/(nu3 nu5).
double law_closed_form(const Nu& nu, const Gains& l, const Vec4& e, const RefPoint& d);

// The state at which every e_i = 0 at reference point d (x1 = x_d, x2 = x_d', x3 = phi2,
// x4 = phi3): where the law equals u_ss.
Vec4 zero_error_state(const Nu& nu, const Gains& l, const RefPoint& d);

// The error matrix A of eq. (8): e' = A e.
Eigen::Matrix4d error_matrix(double nu3, const Gains& l);
// Eigenvalues of A and the Hurwitz test (every real part < 0).
Eigen::Vector4cd error_eigenvalues(double nu3, const Gains& l);
bool is_hurwitz(double nu3, const Gains& l);
// Routh-Hurwitz conditions of det(sI - A) = s^4 + a3 s^3 + a2 s^2 + a1 s + a0: all > 0 iff
// Hurwitz. Returned as c_i(l) > 0 (for constraints and barriers).
std::array<double, 6> routh_hurwitz_margins(double nu3, const Gains& l);

}  // namespace fjr
