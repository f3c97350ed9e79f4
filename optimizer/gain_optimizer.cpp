#include "fjr/optimizer/gain_optimizer.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "fjr/config/objective.hpp"
#include "fjr/controller/backstepping.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/runtime/output.hpp"

namespace fjr {

namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::array<std::uint64_t, 4> bits_of(const Gains& g) {
  std::array<std::uint64_t, 4> b{};
  std::memcpy(b.data(), g.data(), sizeof(b));
  return b;
}

bool uses_constraints(const std::string& a) {
  for (const auto& alg : names::kAlgorithms)
    if (alg.name == a) return alg.constrained;
  return false;
}

// Barrier threshold on the normalised Routh-Hurwitz margins r_i = c_i(l) / c_i(l_0).
constexpr double kBarrierDelta = 1e-6;
// The stencil's Hessian step in the search coordinates: truncation O(D^2) ~ 1e-8 relative, rounding
// ~ 1e-16 |J| / D^2 ~ 5e-8 absolute.
constexpr double kHessStep = 1e-4;
// The polish's largest trust radius, in the search coordinates (it starts next to the optimum).
constexpr double kPolishRadius = 0.05;
// The preconditioner's eigenvalue floor, relative to the largest |eigenvalue| of H(z_0).
constexpr double kPreconditionFloor = 1e-3;
// phi(r) = (delta/r - 1)^2 for 0 < r < delta, else 0: C^1 at r = delta, infinite at r = 0.
double phi(double r) {
  return r < kBarrierDelta ? std::pow(kBarrierDelta / r - 1.0, 2) : 0.0;
}

}  // namespace

bool is_gradient_based(const std::string& algorithm) {
  return algorithm.rfind("LD_", 0) == 0;
}

GainOptimizer::GainOptimizer(const Scenario& s, EpisodeEvaluator& eval)
    : s_(s),
      eval_(eval),
      nu3_(Nu::of(s.episode.model).nu3),
      h_ns_(s.optimizer.h_ns),
      nodes_(s.optimizer.nodes) {
  objective_kind_ = objective_of(s_.optimizer.objective).value_or(ObjectiveKind{});
  robust_ = objective_kind_.kind != ObjectiveKind::nominal;
  if (robust_) {
    // The N sampled plants of `uncertainty:` (the controller keeps the nominal model).
    plants_ = sampled_episode(s_, s_.uncertainty.seed, s_.uncertainty.samples).members;
  } else {
    plants_ = {s_.episode.members.at(0)};
  }
  const Gains& g0 = s_.episode.members.at(0).gains;
  for (std::size_t i = 0; i < 4; ++i) scale_[i] = std::max(std::abs(g0[i]), 1.0);
  margin0_ = routh_hurwitz_margins(nu3_, g0);
  for (double& m : margin0_) m = std::max(std::abs(m), 1e-300);
}

Gains GainOptimizer::gains_of(const std::vector<double>& y) const {
  // lambda_i = z_i s_i, s_i = max(|lambda_i(0)|, 1): every z_i is of order one.
  // In the search coordinates y (precondition()): lambda_i = s_i sum_j M_ij y_j.
  Gains g;
  for (std::size_t i = 0; i < 4; ++i) {
    double zi = 0.0;
    for (std::size_t j = 0; j < 4; ++j) zi += pc_M_[i][j] * y[j];
    g[i] = zi * scale_[i];
  }
  return g;
}

std::vector<double> GainOptimizer::coords_of(const Gains& g) const {
  Eigen::Vector4d zc;
  for (int i = 0; i < 4; ++i) zc[i] = g[i] / scale_[i];
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = pc_M_[i][j];
  const Eigen::Vector4d y = M.fullPivLu().solve(zc);
  return {y[0], y[1], y[2], y[3]};
}

bool GainOptimizer::precondition() {
  // The search coordinates y, z = M y with M = V diag(1 / sqrt(max(|l_i|, floor))) from the
  // stencil's Hessian at the start, H(z_0) = V diag(l) V^T (one batch of 41 members): in y the
  // start's Hessian has eigenvalues +-1 (the floor, 1e-3 max |l_i|, keeps flat directions from
  // being stretched without bound). In z its eigenvalues span 6 decades at the paper's gains
  // (-770, 0.75, 3.2, 5.8e5), and L-BFGS took 211 episodes to the optimum; in y it takes ~100.
  // The finite-difference steps and the polish's trust radius are in y as well. Not with
  // bounds (a box in z is no box in y), an unusable stencil, or optimizer.precondition: none.
  if (s_.optimizer.precondition != "hessian" || s_.optimizer.lower || s_.optimizer.upper)
    return false;
  const Model m0 = stencil_at(coords_of(best_));
  Eigen::Matrix4d H;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      H(i, j) = m0.H[i][j];
      if (!std::isfinite(H(i, j))) return false;
    }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(H);
  const Eigen::Vector4d l = es.eigenvalues();
  const double floor = std::max(kPreconditionFloor * l.cwiseAbs().maxCoeff(), 1e-300);
  Eigen::Matrix4d M = es.eigenvectors();
  for (int j = 0; j < 4; ++j) M.col(j) /= std::sqrt(std::max(std::abs(l[j]), floor));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) pc_M_[i][j] = M(i, j);
  return true;
}

EpisodeSpec GainOptimizer::grid_episode() const {
  // T, the noise holds and the step-torque time stay what they are (validated at load).
  EpisodeSpec e = regridded(s_.episode, h_ns_);
  e.hold = s_.optimizer.hold;
  e.nodes = nodes_;
  if (stage_ == 0) e.max_substep_s = std::max(e.max_substep_s, s_.optimizer.max_substep_s);
  return e;
}

EpisodeSpec GainOptimizer::episode_for(const std::vector<Gains>& members) const {
  EpisodeSpec e = grid_episode();
  const MemberSpec proto = plants_.at(0);
  e.members.clear();
  for (const Gains& g : members) {
    MemberSpec m = proto;  // same plant, model and seed: common random numbers
    m.gains = g;
    e.members.push_back(m);
  }
  return e;
}

GainOptimizer::CacheKey GainOptimizer::key_of(std::size_t plant, const Gains& g) const {
  return {{stage_, static_cast<int>(plant)}, bits_of(g)};
}

void GainOptimizer::preload(const std::vector<HistoryRow>& rows) {
  for (const auto& r : rows) {
    // kind: <prefix>[finish-]<what>[@<plant>]
    const bool ours = r.kind.rfind(kind_prefix_, 0) == 0 &&
                      (!kind_prefix_.empty() || r.kind.rfind("nominal-", 0) != 0);
    if (!ours) continue;
    const std::string kind = r.kind.substr(kind_prefix_.size());
    const int stage = kind.rfind("finish-", 0) == 0 ? 1 : 0;
    const auto at = kind.rfind('@');
    const int plant = at == std::string::npos ? 0 : std::atoi(kind.c_str() + at + 1);
    cache_[{{stage, plant}, bits_of(r.gains)}] = Eval{r.J, r.status};
  }
}

std::vector<GainOptimizer::Eval> GainOptimizer::evaluate(const std::vector<Gains>& cands,
                                                         const std::vector<std::string>& kinds) {
  const std::size_t P = plants_.size();
  // Every (candidate, plant) member: from the cache, or to be run.
  std::vector<Eval> per(cands.size() * P);
  std::vector<std::size_t> todo;  // indices c P + p
  for (std::size_t c = 0; c < cands.size(); ++c)
    for (std::size_t p = 0; p < P; ++p) {
      auto it = cache_.find(key_of(p, cands[c]));
      if (it != cache_.end()) {
        per[c * P + p] = it->second;
        ++cached_hits_;  // cached: no episode
      } else {
        todo.push_back(c * P + p);
      }
    }
  if (!todo.empty()) {
    // The members go into E = max(ceil(M / 64), min(lanes, M)) episodes of nearly equal size,
    // one batch that the evaluator spreads over its live lanes. A member's bits do not depend
    // on its episode, so the split (and the number of lanes) never changes a result.
    const std::size_t M = todo.size();
    const std::size_t lanes = static_cast<std::size_t>(std::max(1, eval_.lanes()));
    const std::size_t E = std::max((M + kMaxMembers - 1) / kMaxMembers, std::min(lanes, M));
    const EpisodeSpec base = grid_episode();
    std::vector<EpisodeSpec> eps;
    std::vector<std::vector<std::size_t>> owner;
    for (std::size_t e = 0, next = 0; e < E; ++e) {
      const std::size_t n = M / E + (e < M % E ? 1 : 0);
      EpisodeSpec ep = base;
      ep.members.clear();
      owner.emplace_back();
      for (std::size_t j = 0; j < n; ++j, ++next) {
        const std::size_t idx = todo[next];
        MemberSpec m = plants_[idx % P];
        m.gains = cands[idx / P];
        ep.members.push_back(m);
        owner.back().push_back(idx);
      }
      eps.push_back(std::move(ep));
    }
    const auto res = eval_.run(eps);
    prog_.episodes += static_cast<int>(E);
    for (std::size_t e = 0; e < E; ++e)
      for (std::size_t j = 0; j < owner[e].size(); ++j) {
        const std::size_t idx = owner[e][j];
        const MemberResult& r = res.at(e).members.at(j);
        const Eval ev{r.status == Status::ok ? r.J : std::numeric_limits<double>::quiet_NaN(),
                      r.status};
        // A lost lane is not a property of the gains: never cache it.
        if (r.status == Status::ok || r.status == Status::diverged)
          cache_[key_of(idx % P, cands[idx / P])] = ev;
        if ((r.status == Status::timeout || r.status == Status::peer_lost ||
             r.status == Status::rejected) &&
            fatal_status_ == Status::ok) {
          fatal_status_ = r.status;
          fatal_reason_ =
              r.reason.empty() ? std::string("episode failed: ") + to_string(r.status) : r.reason;
        }
        per[idx] = ev;
        if (history_)
          history_(HistoryRow{prog_.evaluation,
                              kind_prefix_ + (stage_ == 1 ? "finish-" : "") + kinds[idx / P] +
                                  (robust_ ? "@" + std::to_string(idx % P) : ""),
                              cands[idx / P], ev.J, ev.status, false});
      }
  }
  // The objective per candidate: J of the one plant, or the aggregate over the sampled plants
  // (NaN as soon as one plant's member failed).
  std::vector<Eval> out(cands.size());
  for (std::size_t c = 0; c < cands.size(); ++c) {
    if (P == 1) {
      out[c] = per[c];
      continue;
    }
    std::vector<double> J(P);
    Status st = Status::ok;
    for (std::size_t p = 0; p < P; ++p) {
      J[p] = per[c * P + p].J;
      if (per[c * P + p].status != Status::ok && st == Status::ok) st = per[c * P + p].status;
    }
    out[c] = Eval{st == Status::ok ? aggregate_J(objective_kind_, J)
                                   : std::numeric_limits<double>::quiet_NaN(),
                  st};
  }
  return out;
}

double GainOptimizer::barrier(const Gains& g) const {
  if (uses_constraints(s_.optimizer.algorithm)) return 0.0;
  const auto m = routh_hurwitz_margins(nu3_, g);
  double b = 0.0;
  for (std::size_t i = 0; i < 6; ++i) b += phi(m[i] / margin0_[i]);
  return std::abs(best_J_) * b;
}

double GainOptimizer::objective(const std::vector<double>& z, std::vector<double>& grad) {
  // NLopt may call again before it notices a forced stop (inside a line search): no more
  // episodes after a run failure or once the budget is used up.
  if (fatal_status_ != Status::ok || prog_.evaluation >= s_.optimizer.max_evals)
    throw nlopt::forced_stop();
  ++prog_.evaluation;
  const Gains g = gains_of(z);
  const bool want_grad = !grad.empty();
  double J = 0.0;
  auto violation = [&](const Gains& gg) {  // sum of max(0, -r_i): 0 inside the stable region
    const auto m = routh_hurwitz_margins(nu3_, gg);
    double v = 0.0;
    for (std::size_t i = 0; i < 6; ++i) v += std::max(0.0, -m[i] / margin0_[i]);
    return v;
  };
  if (!is_hurwitz(nu3_, g)) {
    // Never simulated: a large finite value that grows with the violation, and its gradient.
    J = penalty_ * (1.0 + violation(g));
    if (want_grad)
      for (std::size_t i = 0; i < 4; ++i) {
        std::vector<double> zp = z, zm = z;
        const double d = 1e-7;
        zp[i] += d;
        zm[i] -= d;
        grad[i] = penalty_ * (violation(gains_of(zp)) - violation(gains_of(zm))) / (2 * d);
      }
  } else {
    std::vector<Gains> members{g};
    std::vector<std::string> kinds{"point"};
    const bool central = s_.optimizer.gradient == "central";
    const double d = s_.optimizer.fd_step;
    std::vector<int> usable;  // per member: 1 if Hurwitz (simulated)
    if (want_grad) {
      for (std::size_t i = 0; i < 4; ++i) {
        for (int sgn : central ? std::vector<int>{1, -1} : std::vector<int>{1}) {
          std::vector<double> zz = z;
          zz[i] += sgn * d;
          members.push_back(gains_of(zz));
          kinds.push_back((sgn > 0 ? "fd+" : "fd-") + std::to_string(i + 1));
        }
      }
    }
    // Only Hurwitz candidates are simulated.
    std::vector<Gains> sim;
    std::vector<std::string> sim_kinds;
    std::vector<std::size_t> idx(members.size(), SIZE_MAX);
    for (std::size_t i = 0; i < members.size(); ++i)
      if (is_hurwitz(nu3_, members[i])) {
        idx[i] = sim.size();
        sim.push_back(members[i]);
        sim_kinds.push_back(kinds[i]);
      }
    const auto ev = evaluate(sim, sim_kinds);
    if (fatal_status_ != Status::ok) throw nlopt::forced_stop();  // stop the search (run())
    auto J_of = [&](std::size_t i) {
      return idx[i] == SIZE_MAX ? std::numeric_limits<double>::quiet_NaN()
                                : ev[idx[i]].J + barrier(members[i]);
    };
    J = J_of(0);
    if (!std::isfinite(J)) {
      J = penalty_;  // a diverged point: a failed point, handled
      if (want_grad) std::fill(grad.begin(), grad.end(), 0.0);
    } else if (want_grad) {
      for (std::size_t i = 0; i < 4; ++i) {
        const std::size_t ip = central ? 1 + 2 * i : 1 + i;
        const double Jp = J_of(ip);
        const double Jm = central ? J_of(ip + 1) : J;
        if (std::isfinite(Jp) && std::isfinite(Jm))
          grad[i] = (Jp - Jm) / (central ? 2 * d : d);
        else if (std::isfinite(Jp))  // one-sided where the other side is unusable
          grad[i] = (Jp - J) / d;
        else if (std::isfinite(Jm))
          grad[i] = (J - Jm) / d;
        else
          grad[i] = 0.0;
      }
    }
    if (std::isfinite(ev.empty() ? NAN : ev[0].J) && idx[0] != SIZE_MAX && ev[0].J < best_J_) {
      best_J_ = ev[0].J;
      best_ = g;
      ++prog_.iteration;
    }
  }
  prog_.J = J;
  prog_.best_J = best_J_;
  prog_.elapsed_s = now_s() - t0_;
  const int left = s_.optimizer.max_evals - prog_.evaluation;
  prog_.eta_s = prog_.evaluation > 0 ? prog_.elapsed_s / prog_.evaluation * left : -1.0;
  if (progress_) progress_(prog_);
  if (prog_.evaluation >= s_.optimizer.max_evals) throw nlopt::forced_stop();
  return J;
}

GainOptimizer::Model GainOptimizer::stencil_at(const std::vector<double>& z) {
  // Members, in scaled gains (d = fd_step, D = kHessStep, e_i the unit vectors):
  //   z; z +- d e_i; z +- D e_i; z + D (s e_i + t e_j) for i < j, s, t = +-1   (1 + 8 + 8 + 24)
  // f_i = J + barrier; then
  //   g_i  = (f(z + d e_i) - f(z - d e_i)) / 2d
  //   H_ii = (f(z + D e_i) - 2 f(z) + f(z - D e_i)) / D^2
  //   H_ij = (f(++) - f(+-) - f(-+) + f(--)) / 4 D^2
  // A stencil member that fails the Hurwitz test is not simulated (NaN); a gradient falls back
  // to one side, a Hessian with a NaN to steepest descent (in trust_region()).
  ++prog_.evaluation;
  const double d = s_.optimizer.fd_step, D = kHessStep;
  std::vector<std::vector<double>> pts{z};
  std::vector<std::string> kinds{"point"};
  auto add = [&](std::vector<double> x, std::string kind) {
    pts.push_back(std::move(x));
    kinds.push_back(std::move(kind));
  };
  for (std::size_t i = 0; i < 4; ++i)
    for (int sg : {1, -1}) {
      std::vector<double> x = z;
      x[i] += sg * d;
      add(x, (sg > 0 ? "fd+" : "fd-") + std::to_string(i + 1));
    }
  for (std::size_t i = 0; i < 4; ++i)
    for (int sg : {1, -1}) {
      std::vector<double> x = z;
      x[i] += sg * D;
      add(x, (sg > 0 ? "hd+" : "hd-") + std::to_string(i + 1));
    }
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = i + 1; j < 4; ++j)
      for (int si : {1, -1})
        for (int sj : {1, -1}) {
          std::vector<double> x = z;
          x[i] += si * D;
          x[j] += sj * D;
          add(x, std::string("h") + (si > 0 ? "+" : "-") + std::to_string(i + 1) +
                     (sj > 0 ? "+" : "-") + std::to_string(j + 1));
        }
  std::vector<Gains> sim;
  std::vector<std::string> sim_kinds;
  std::vector<std::size_t> idx(pts.size(), SIZE_MAX);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const Gains g = gains_of(pts[k]);
    if (is_hurwitz(nu3_, g)) {
      idx[k] = sim.size();
      sim.push_back(g);
      sim_kinds.push_back(kinds[k]);
    }
  }
  const auto ev = evaluate(sim, sim_kinds);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> f(pts.size(), nan);
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (idx[k] != SIZE_MAX && ev[idx[k]].status == Status::ok)
      f[k] = ev[idx[k]].J + barrier(sim[idx[k]]);
  Model m;
  m.f = f[0];
  for (std::size_t i = 0; i < 4; ++i) {
    const double fp = f[1 + 2 * i], fm = f[2 + 2 * i];
    m.g[i] = std::isfinite(fp) && std::isfinite(fm) ? (fp - fm) / (2 * d)
             : std::isfinite(fp)                    ? (fp - m.f) / d
             : std::isfinite(fm)                    ? (m.f - fm) / d
                                                    : nan;
    m.H[i][i] = (f[9 + 2 * i] - 2 * m.f + f[10 + 2 * i]) / (D * D);
  }
  for (std::size_t i = 0, k = 17; i < 4; ++i)
    for (std::size_t j = i + 1; j < 4; ++j, k += 4)
      m.H[i][j] = m.H[j][i] = (f[k] - f[k + 1] - f[k + 2] + f[k + 3]) / (4 * D * D);
  if (idx[0] != SIZE_MAX && ev[idx[0]].status == Status::ok && ev[idx[0]].J < best_J_) {
    best_J_ = ev[idx[0]].J;
    best_ = gains_of(z);
    ++prog_.iteration;
  }
  prog_.J = m.f;
  prog_.best_J = best_J_;
  prog_.elapsed_s = now_s() - t0_;
  const int left = s_.optimizer.max_evals - prog_.evaluation;
  prog_.eta_s = prog_.elapsed_s / prog_.evaluation * left;
  if (progress_) progress_(prog_);
  return m;
}

namespace {

// The trust-region step p(Delta) = argmin_{|p| <= Delta} m(p), m(p) = g.p + p.H p / 2, solved
// exactly in 4 dimensions (Nocedal & Wright, Sec. 4.3): from H = V diag(l) V^T and q = V^T g,
//   p(mu) = -V diag(1 / (l_i + mu)) q,   mu >= max(0, -l_min),
// with mu = 0 when H is positive definite and the Newton step -H^-1 g lies inside, otherwise the
// mu with |p(mu)| = Delta (|p(mu)| falls monotonically in mu; bisection). In the "hard case"
// (q has no component along the most negative eigenvector v) the step is p(-l_min) + tau v,
// |p| = Delta. Negative curvature is followed to the boundary, so a saddle-shaped valley is
// left at the full radius instead of being crept along (the |l_i| rule took 1e-3 steps here).
Eigen::Vector4d trust_region_step(const Eigen::Vector4d& g, const Eigen::Matrix4d& H,
                                  double delta) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(H);
  const Eigen::Vector4d l = es.eigenvalues();  // ascending
  const Eigen::Matrix4d V = es.eigenvectors();
  const Eigen::Vector4d q = V.transpose() * g;
  auto step = [&](double mu) {
    Eigen::Vector4d c;
    for (int i = 0; i < 4; ++i) c[i] = l[i] + mu > 0 ? -q[i] / (l[i] + mu) : 0.0;
    return Eigen::Vector4d(V * c);
  };
  const double scale = std::max(l.cwiseAbs().maxCoeff(), 1e-300);
  if (l[0] > 1e-12 * scale) {
    const Eigen::Vector4d pn = step(0.0);
    if (pn.norm() <= delta) return pn;  // the Newton step
  }
  double lo = std::max(0.0, -l[0]);
  const double eps = 1e-12 * scale;
  if (step(lo + eps).norm() < delta) {
    // Hard case: the boundary is reached along the most negative eigenvector.
    const Eigen::Vector4d p = step(lo + eps);
    const double tau = std::sqrt(std::max(delta * delta - p.squaredNorm(), 0.0));
    return p + tau * V.col(0);
  }
  double hi = lo + q.norm() / delta + eps;  // |p(hi)| <= |q| / (hi + l_min) <= delta
  lo += eps;
  for (int it = 0; it < 200 && hi - lo > 1e-15 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (step(mid).norm() > delta ? lo : hi) = mid;
  }
  return step(hi);
}

}  // namespace

bool GainOptimizer::trust_region(std::vector<double>& z, double radius) {
  // A trust-region Newton search with the radii tried as one batch, two batches per iterate:
  //   1. the stencil at z (stencil_at: f, g, H);
  //   2. the candidates z + p(Delta_k), Delta_k = Delta 2^-k (k = 0..kRadii-1, p from
  //      trust_region_step; a Hessian with a NaN counts as 0, which gives steepest-descent steps
  //      of length Delta_k), as ONE batch: the best of them that lowers f is the next iterate,
  //      and the next Delta is 2 Delta_k of the winner (at most `radius`), so the next batch
  //      brackets the radius that worked. Near the optimum the Newton step wins and the
  //      convergence is quadratic.
  // Stops when the predicted decrease -m(p(Delta)) is below tol |f|, when the step taken lowered
  // f by less than tol |f|, or when no candidate lowers f; tol = max(ftol_rel, 1e-10): below
  // that, the differences of the stencil are round-off of the episodes' J, and the iterates
  // only wander (the polish used to spend ~100 batches at J equal to 10 digits).
  constexpr int kRadii = 8;
  const double tol = std::max(s_.optimizer.ftol_rel, 1e-10);
  auto stop = [&] {
    return fatal_status_ != Status::ok || prog_.evaluation >= s_.optimizer.max_evals;
  };
  double delta = radius;
  Model m = stencil_at(z);
  if (!std::isfinite(m.f)) return !stop();
  while (!stop()) {
    Eigen::Vector4d g;
    Eigen::Matrix4d H;
    bool h_ok = true;
    for (int i = 0; i < 4; ++i) {
      g[i] = std::isfinite(m.g[i]) ? m.g[i] : 0.0;
      for (int j = 0; j < 4; ++j) {
        H(i, j) = m.H[i][j];
        h_ok = h_ok && std::isfinite(m.H[i][j]);
      }
    }
    if (!h_ok) H.setZero();
    const Eigen::Vector4d p0 = trust_region_step(g, H, delta);
    const double pred = -(g.dot(p0) + 0.5 * p0.dot(H * p0));
    if (!(pred > tol * std::abs(m.f))) break;  // converged
    // The radii, one batch (candidates that fail the Hurwitz test are never simulated).
    ++prog_.evaluation;
    std::vector<std::vector<double>> cz;
    std::vector<Gains> sim;
    std::vector<std::string> kinds;
    std::vector<double> radii;
    double r = delta;
    for (int k = 0; k < kRadii; ++k, r *= 0.5) {
      const Eigen::Vector4d p = k == 0 ? p0 : trust_region_step(g, H, r);
      std::vector<double> x = z;
      for (int i = 0; i < 4; ++i) x[i] += p[i];
      if (!cz.empty() && x == cz.back()) continue;  // the Newton step, inside several radii
      if (!is_hurwitz(nu3_, gains_of(x))) continue;
      cz.push_back(x);
      sim.push_back(gains_of(x));
      kinds.push_back("ls" + std::to_string(k));
      radii.push_back(std::min(r, p.norm()));
    }
    const auto ev = evaluate(sim, kinds);
    if (stop()) break;
    std::size_t best = SIZE_MAX;
    double fbest = m.f;
    for (std::size_t k = 0; k < sim.size(); ++k) {
      if (ev[k].status != Status::ok) continue;
      const double f = ev[k].J + barrier(sim[k]);
      if (f < fbest) {
        fbest = f;
        best = k;
      }
    }
    if (best == SIZE_MAX) break;  // no candidate lowers f: as far as the grid's J allows
    const bool negligible = !(fbest < m.f - tol * std::abs(m.f));
    z = cz[best];
    delta = std::min(2.0 * radii[best], radius);
    if (negligible) {  // converged: keep this iterate without another stencil
      if (ev[best].J < best_J_) {
        best_J_ = ev[best].J;
        best_ = sim[best];
      }
      break;
    }
    m = stencil_at(z);
    if (!std::isfinite(m.f)) break;
  }
  z = coords_of(best_);
  return !stop();
}

bool GainOptimizer::search(std::vector<double>& z, OptimizeOutcome& out) {
  // The polish starts next to the optimum, where J is convex: Newton's method gets there in a
  // few batches whatever the search's algorithm.
  if (stage_ == 1) return trust_region(z, kPolishRadius);
  const auto alg =
      static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(out.algorithm.c_str()));
  for (int r = 0; r <= s_.optimizer.restarts; ++r) {
    prog_.restart = r;
    const double before = best_J_;
    nlopt::opt opt(alg, 4);
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>& g, void* self) {
          return static_cast<GainOptimizer*>(self)->objective(x, g);
        },
        this);
    opt.set_ftol_rel(s_.optimizer.ftol_rel);
    opt.set_xtol_rel(s_.optimizer.xtol_rel);
    if (s_.optimizer.lower) {
      std::vector<double> lb(4);
      for (std::size_t i = 0; i < 4; ++i) lb[i] = (*s_.optimizer.lower)[i] / scale_[i];
      opt.set_lower_bounds(lb);
    }
    if (s_.optimizer.upper) {
      std::vector<double> ub(4);
      for (std::size_t i = 0; i < 4; ++i) ub[i] = (*s_.optimizer.upper)[i] / scale_[i];
      opt.set_upper_bounds(ub);
    }
    if (!is_gradient_based(out.algorithm)) opt.set_initial_step(std::vector<double>(4, 0.01));
    if (uses_constraints(out.algorithm)) {
      // Routh-Hurwitz: c_i(lambda)/|c_i(lambda_0)| >= 1e-9, as -r_i + 1e-9 <= 0.
      for (std::size_t c = 0; c < 6; ++c) {
        opt.add_inequality_constraint(
            [](const std::vector<double>& x, std::vector<double>& g, void* data) {
              auto* ctx = static_cast<std::pair<GainOptimizer*, std::size_t>*>(data);
              GainOptimizer& self = *ctx->first;
              auto r = [&](const std::vector<double>& xx) {
                return routh_hurwitz_margins(self.nu3_, self.gains_of(xx))[ctx->second] /
                       self.margin0_[ctx->second];
              };
              if (!g.empty())
                for (std::size_t i = 0; i < 4; ++i) {
                  std::vector<double> xp = x, xm = x;
                  xp[i] += 1e-7;
                  xm[i] -= 1e-7;
                  g[i] = -(r(xp) - r(xm)) / 2e-7;
                }
              return -r(x) + 1e-9;
            },
            &constraint_ctx_[c], 0.0);
      }
    }
    double f = 0.0;
    bool stop = false;
    try {
      opt.optimize(z, f);
    } catch (const nlopt::forced_stop&) {
      stop = true;  // evaluation budget used up, or a run failure
    } catch (const std::exception&) {
      // roundoff-limited or a failed line search: restart from the best point below
    }
    out.restarts += r > 0 ? 1 : 0;
    z = coords_of(best_);
    if (stop) return false;
    if (r > 0 && !(best_J_ < before - 1e-13 * std::abs(before))) break;  // a restart gained nothing
  }
  return fatal_status_ == Status::ok;
}

OptimizeOutcome GainOptimizer::run() {
  t0_ = now_s();
  OptimizeOutcome out;
  out.algorithm = s_.optimizer.algorithm;
  const auto describe = [&](std::int64_t h_ns, int nodes) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "J of the sampled loop (%s hold, h = %g ms, %d Gauss-Legendre nodes per step)",
                  hold_word(s_.optimizer.hold), static_cast<double>(h_ns) * 1e-6, nodes);
    return std::string(buf);
  };
  out.objective = describe(h_ns_, nodes_);
  out.start = s_.episode.members.at(0).gains;
  if (!is_hurwitz(nu3_, out.start)) {
    out.status = Status::invalid_input;
    out.reason = "the starting gains fail the Hurwitz test of eq. (8)";
    return out;
  }
  // The start: its J sets the scale of the penalty for never-simulated candidates.
  const auto e0 = evaluate({out.start}, {"start"});
  if (e0[0].status != Status::ok) {
    out.status = e0[0].status == Status::diverged ? Status::diverged : e0[0].status;
    out.reason = fatal_status_ != Status::ok
                     ? fatal_reason_
                     : "the starting gains give no finite J in the optimiser's episodes";
    out.best_gains = out.start;
    out.evaluations = prog_.evaluation;
    out.episodes = prog_.episodes;
    out.wall_s = now_s() - t0_;
    return out;
  }
  best_J_ = out.start_J = e0[0].J;
  best_ = out.start;
  penalty_ = 10.0 * std::abs(best_J_) + 1.0;

  out.preconditioned = precondition();
  std::vector<double> z = coords_of(best_);
  bool go_on = search(z, out);
  out.search_gains = best_;
  out.search_J = best_J_;
  // The finish: the same search once more from the best gains, on the finer grid.
  if (go_on && s_.optimizer.finish == "polish" &&
      (s_.optimizer.finish_h_ns != h_ns_ || s_.optimizer.finish_nodes != nodes_)) {
    stage_ = 1;
    h_ns_ = s_.optimizer.finish_h_ns;
    nodes_ = s_.optimizer.finish_nodes;
    const auto p0 = evaluate({best_}, {"start"});
    if (p0[0].status == Status::ok) {
      best_J_ = p0[0].J;
      penalty_ = 10.0 * std::abs(best_J_) + 1.0;
      search(z, out);
      out.polished = true;
      out.objective = describe(h_ns_, nodes_) + ", polished from the optimum of the " +
                      describe(s_.optimizer.h_ns, s_.optimizer.nodes);
    } else if (fatal_status_ == Status::ok) {
      out.status = p0[0].status;
      out.reason = "the search's best gains give no finite J on the polish grid (finish_h)";
    }
  }
  if (fatal_status_ != Status::ok) {
    out.status = fatal_status_;
    out.reason = fatal_reason_;
  }
  out.best_gains = best_;
  out.best_J = best_J_;
  out.evaluations = prog_.evaluation;
  out.episodes = prog_.episodes;
  out.cached = cached_hits_;
  // The paper's J (continuous mode, in this process) at the start and at the answer, when the
  // scenario has a continuous mode (NaN otherwise: null in summary.json).
  EpisodeSpec c = s_.episode;
  c.members = {c.members.at(0)};
  out.start_J_continuous = out.best_J_continuous = std::nan("");
  if (has_continuous_mode(s_)) {
    c.members[0].gains = out.start;
    out.start_J_continuous = run_continuous(c, s_.continuous).members[0].J;
    c.members[0].gains = best_;
    out.best_J_continuous = run_continuous(c, s_.continuous).members[0].J;
  }
  out.wall_s = now_s() - t0_;
  return out;
}

const char* history_header() {
  return "evaluation,kind,l1,l2,l3,l4,J,status";
}

std::string history_line(const HistoryRow& r) {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%s", r.evaluation,
                r.kind.c_str(), r.gains[0], r.gains[1], r.gains[2], r.gains[3], r.J,
                to_string(r.status));
  return buf;
}

std::vector<HistoryRow> read_history(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot read the optimisation history");
  std::vector<HistoryRow> rows;
  std::string line;
  int n = 0;
  while (std::getline(f, line)) {
    ++n;
    if (n == 1 || line.empty()) continue;
    std::stringstream ss(line);
    std::vector<std::string> c;
    std::string cell;
    while (std::getline(ss, cell, ',')) c.push_back(cell);
    // A last line cut by an interruption is dropped; anything else malformed is an error.
    try {
      if (c.size() != 8) throw std::invalid_argument("columns");
      HistoryRow r;
      r.evaluation = std::stoi(c[0]);
      r.kind = c[1];
      for (std::size_t i = 0; i < 4; ++i) r.gains[i] = std::stod(c[2 + i]);
      r.J = std::strtod(c[6].c_str(), nullptr);
      r.status = c[7] == "ok"         ? Status::ok
                 : c[7] == "diverged" ? Status::diverged
                                      : Status::timeout;
      if (r.status == Status::ok || r.status == Status::diverged) rows.push_back(r);
    } catch (const std::exception&) {
      if (f.peek() != EOF)
        throw InputError(path, "line " + std::to_string(n), "8 comma-separated fields", line);
    }
  }
  return rows;
}

}  // namespace fjr
