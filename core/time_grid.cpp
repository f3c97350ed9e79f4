#include "fjr/core/time_grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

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

std::string ns_text(std::int64_t ns) {
  const bool neg = ns < 0;
  const std::uint64_t a =
      neg ? static_cast<std::uint64_t>(-(ns + 1)) + 1u : static_cast<std::uint64_t>(ns);
  std::string s = std::to_string(a / 1'000'000'000u);
  if (std::uint64_t frac = a % 1'000'000'000u) {
    std::string f = std::to_string(frac);
    f.insert(f.begin(), 9 - f.size(), '0');
    while (f.back() == '0') f.pop_back();
    s += "." + f;
  }
  if (neg) s.insert(s.begin(), '-');
  return s;
}

std::string regrid_problem(const EpisodeSpec& e, std::int64_t h_ns) {
  if (h_ns <= 0) return "a positive step";
  const std::int64_t T_ns = e.steps * e.h_ns;
  if (T_ns % h_ns != 0) return "a step that divides T = " + ns_text(T_ns) + " s into whole steps";
  const Disturbances& d = e.disturbances;
  const auto holds = [&](const NoiseSpec& n) { return n.sigma > 0 && n.hold_ns % h_ns != 0; };
  if (holds(d.motor))
    return "a step that divides disturbances.motor_noise.hold = " + ns_text(d.motor.hold_ns) + " s";
  if (holds(d.link))
    return "a step that divides disturbances.link_noise.hold = " + ns_text(d.link.hold_ns) + " s";
  if (d.step.enabled && d.step.start_ns % h_ns != 0)
    return "a step that divides disturbances.step_torque.time = " + ns_text(d.step.start_ns) + " s";
  // The effects counted in steps keep their time K h = K' h' (core/fjr/core/effects.hpp).
  const EffectsSpec& f = e.effects;
  const std::pair<const char*, std::int64_t> counted[] = {
      {"disturbances.delay.steps", f.command.delay_steps},
      {"disturbances.jitter.max_steps", f.command.jitter_max_steps},
      {"sensor.delay_steps", f.sensor.delay_steps}};
  for (const auto& [key, K] : counted)
    if ((K * e.h_ns) % h_ns != 0)
      return std::string("a step that divides ") + key + " = " + std::to_string(K) +
             " steps = " + ns_text(K * e.h_ns) + " s";
  return "";
}

EpisodeSpec regridded(const EpisodeSpec& e, std::int64_t h_ns) {
  const std::string problem = regrid_problem(e, h_ns);
  if (!problem.empty())
    throw std::invalid_argument("h = " + ns_text(h_ns) + " s: expected " + problem);
  EpisodeSpec r = e;
  r.steps = e.steps * e.h_ns / h_ns;  // T = N h = N' h'
  r.h_ns = h_ns;
  r.effects.command.delay_steps = e.effects.command.delay_steps * e.h_ns / h_ns;
  r.effects.command.jitter_max_steps = e.effects.command.jitter_max_steps * e.h_ns / h_ns;
  r.effects.sensor.delay_steps = e.effects.sensor.delay_steps * e.h_ns / h_ns;
  return r;
}

}  // namespace fjr
