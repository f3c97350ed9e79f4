#include "fjr/core/time_grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fjr {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct LegendreValue {
  double p;   // P_n(x)
  double dp;  // P_n'(x)
};

// Three-term recurrence: (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}, P_0 = 1, P_1 = x;
// derivative: P_n'(x) = n (x P_n - P_{n-1}) / (x^2 - 1)   (|x| < 1 at the roots).
LegendreValue legendre(int n, double x) {
  double p_prev = 1.0;
  double p = x;
  for (int k = 1; k < n; ++k) {
    const double p_next = ((2.0 * k + 1.0) * x * p - k * p_prev) / (k + 1.0);
    p_prev = p;
    p = p_next;
  }
  const double dp = n * (x * p - p_prev) / (x * x - 1.0);
  return {p, dp};
}

// The i-th root (descending, i = 0 largest) of P_n on [-1,1] by Newton's method from the
// classical guess x0 = cos(pi (i + 3/4) / (n + 1/2)). A fixed iteration cap keeps it deterministic.
double legendre_root(int n, int i) {
  double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
  for (int iter = 0; iter < 100; ++iter) {
    const LegendreValue v = legendre(n, x);
    const double dx = v.p / v.dp;
    x -= dx;
    if (std::fabs(dx) <= 1e-16) break;
  }
  return x;
}

}  // namespace

// On [-1,1]: nodes x_i are the roots of P_n, weights W_i = 2 / ((1 - x_i^2) P_n'(x_i)^2).
// Mapped to [0,1]: c = (1 + x)/2, w = W/2. The rule is symmetric, so only the upper half is
// computed and mirrored (c_{n-1-i} = 1 - c_i, equal weights); odd n has the node 1/2 exactly.
GaussLegendre GaussLegendre::make(int n) {
  if (n < 1 || n > kMaxNodes) {
    throw std::invalid_argument("GaussLegendre: nodes must be in 1.." + std::to_string(kMaxNodes) +
                                ", got " + std::to_string(n));
  }
  GaussLegendre gl;
  gl.n = n;
  for (int i = 0; i < (n + 1) / 2; ++i) {
    const bool middle = (2 * i + 1 == n);
    const double x = middle ? 0.0 : legendre_root(n, i);
    const double dp = legendre(n, x).dp;
    const double w = 1.0 / ((1.0 - x * x) * dp * dp);  // W/2
    const int hi = n - 1 - i;                          // x_i > 0 maps to the upper half
    gl.c[hi] = middle ? 0.5 : 0.5 * (1.0 + x);
    gl.w[hi] = w;
    gl.c[i] = middle ? 0.5 : 0.5 * (1.0 - x);
    gl.w[i] = w;
  }
  return gl;
}

TimeGrid::TimeGrid(std::int64_t h_ns, int nodes)
    : h_ns_(h_ns), h_(static_cast<double>(h_ns) * 1e-9), gl_(GaussLegendre::make(nodes)) {}

}  // namespace fjr
