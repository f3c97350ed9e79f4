#include "fjr/optimizer/gain_optimizer.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "fjr/controller/backstepping.hpp"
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
  return a == "LD_SLSQP" || a == "LD_MMA" || a == "LN_COBYLA";
}

// Barrier threshold on the normalised Routh-Hurwitz margins r_i = c_i(l) / c_i(l_0).
constexpr double kBarrierDelta = 1e-6;
// phi(r) = (delta/r - 1)^2 for 0 < r < delta, else 0: C^1 at r = delta, infinite at r = 0.
double phi(double r) {
  return r < kBarrierDelta ? std::pow(kBarrierDelta / r - 1.0, 2) : 0.0;
}

}  // namespace

bool is_gradient_based(const std::string& algorithm) {
  return algorithm.rfind("LD_", 0) == 0;
}

GainOptimizer::GainOptimizer(const Scenario& s, EpisodeEvaluator& eval)
    : s_(s), eval_(eval), nu3_(Nu::of(s.episode.model).nu3) {
  const Gains& g0 = s_.episode.members.at(0).gains;
  for (std::size_t i = 0; i < 4; ++i) scale_[i] = std::max(std::abs(g0[i]), 1.0);
  margin0_ = routh_hurwitz_margins(nu3_, g0);
  for (double& m : margin0_) m = std::max(std::abs(m), 1e-300);
}

Gains GainOptimizer::gains_of(const std::vector<double>& z) const {
  // lambda_i = z_i s_i, s_i = max(|lambda_i(0)|, 1): every z_i is of order one.
  Gains g;
  for (std::size_t i = 0; i < 4; ++i) g[i] = z[i] * scale_[i];
  return g;
}

EpisodeSpec GainOptimizer::episode_for(const std::vector<Gains>& members) const {
  EpisodeSpec e = s_.episode;
  const std::int64_t T_ns = e.steps * e.h_ns;
  e.hold = s_.optimizer.hold;
  e.h_ns = s_.optimizer.h_ns;
  e.steps = T_ns / e.h_ns;
  e.nodes = s_.optimizer.nodes;
  const MemberSpec proto = e.members.at(0);
  e.members.clear();
  for (const Gains& g : members) {
    MemberSpec m = proto;  // same plant, model and seed: common random numbers
    m.gains = g;
    e.members.push_back(m);
  }
  return e;
}

void GainOptimizer::preload(const std::vector<HistoryRow>& rows) {
  for (const auto& r : rows) cache_[bits_of(r.gains)] = Eval{r.J, r.status};
}

std::vector<GainOptimizer::Eval> GainOptimizer::evaluate(const std::vector<Gains>& members,
                                                         const std::vector<std::string>& kinds) {
  std::vector<Eval> out(members.size());
  std::vector<Gains> todo;
  std::vector<std::size_t> where;
  for (std::size_t i = 0; i < members.size(); ++i) {
    auto it = cache_.find(bits_of(members[i]));
    if (it != cache_.end()) {
      out[i] = it->second;
      ++cached_hits_;  // cached: no episode
    } else {
      todo.push_back(members[i]);
      where.push_back(i);
    }
  }
  if (!todo.empty()) {
    const auto res = eval_.run({episode_for(todo)});
    ++prog_.episodes;
    for (std::size_t j = 0; j < todo.size(); ++j) {
      const MemberResult& r = res.at(0).members.at(j);
      const Eval e{r.status == Status::ok ? r.J : std::numeric_limits<double>::quiet_NaN(),
                   r.status};
      // A lost lane is not a property of the gains: never cache it.
      if (r.status == Status::ok || r.status == Status::diverged) cache_[bits_of(todo[j])] = e;
      if ((r.status == Status::timeout || r.status == Status::peer_lost ||
           r.status == Status::rejected) &&
          fatal_status_ == Status::ok) {
        fatal_status_ = r.status;
        fatal_reason_ =
            r.reason.empty() ? std::string("episode failed: ") + to_string(r.status) : r.reason;
      }
      out[where[j]] = e;
      if (history_)
        history_(HistoryRow{prog_.evaluation, kinds[where[j]], todo[j], e.J, e.status, false});
    }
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

OptimizeOutcome GainOptimizer::run() {
  t0_ = now_s();
  OptimizeOutcome out;
  out.algorithm = s_.optimizer.algorithm;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "J of the sampled loop (%s hold, h = %g ms, %d Gauss-Legendre nodes per step)",
                hold_word(s_.optimizer.hold), static_cast<double>(s_.optimizer.h_ns) * 1e-6,
                s_.optimizer.nodes);
  out.objective = buf;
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

  const auto alg =
      static_cast<nlopt::algorithm>(nlopt_algorithm_from_string(out.algorithm.c_str()));
  std::vector<double> z(4);
  for (std::size_t i = 0; i < 4; ++i) z[i] = best_[i] / scale_[i];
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
    try {
      opt.optimize(z, f);
    } catch (const nlopt::forced_stop&) {
      break;  // evaluation budget used up
    } catch (const std::exception&) {
      // roundoff-limited or a failed line search: restart from the best point below
    }
    out.restarts = r;
    if (r > 0 && !(best_J_ < before - 1e-13 * std::abs(before))) break;  // a restart gained nothing
    for (std::size_t i = 0; i < 4; ++i) z[i] = best_[i] / scale_[i];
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
  // The paper's J (continuous mode, in this process) at the start and at the answer.
  EpisodeSpec c = s_.episode;
  c.members = {c.members.at(0)};
  c.members[0].gains = out.start;
  out.start_J_continuous = run_continuous(c, s_.continuous).members[0].J;
  c.members[0].gains = best_;
  out.best_J_continuous = run_continuous(c, s_.continuous).members[0].J;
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
