#include "fjr/runtime/episode_observer.hpp"

#include <cmath>

#include "fjr/core/hold.hpp"

namespace fjr {

CostSample cost_sample(const Vec4& Q, const Vec4& e, double u, double uss) {
  // e^T Q e with Q diagonal, and (u - u_ss)^2
  double eQe = 0.0;
  for (std::size_t i = 0; i < 4; ++i) eQe += Q[i] * e[i] * e[i];
  const double du = u - uss;
  return {eQe, du * du};
}

MetricsAccumulator::MetricsAccumulator(double R, double tube_radius, double settle_s)
    : R_(R), radius_(tube_radius), settle_(settle_s) {}

void MetricsAccumulator::add_integral(double weight, const CostSample& s) {
  J_e_ += weight * s.eQe;
  int_du2_ += weight * s.du2;
}

void MetricsAccumulator::observe(double t, const Vec4& e) {
  for (std::size_t i = 0; i < 4; ++i) {
    const double a = std::abs(e[i]);
    if (a > radius_) {
      tube_[i] = t;
    } else if (have_prev_ && abs_prev_[i] > radius_) {
      // |e_i| fell through the radius between the samples: interpolate the crossing.
      tube_[i] = t_prev_ + (t - t_prev_) * (abs_prev_[i] - radius_) / (abs_prev_[i] - a);
    }
    if (t >= settle_ && a > max_after_[i]) max_after_[i] = a;
    abs_prev_[i] = a;
  }
  t_prev_ = t;
  have_prev_ = true;
}

MemberResult MetricsAccumulator::result() const {
  MemberResult r;
  r.J_e = J_e_;
  r.int_du2 = int_du2_;
  r.J = J_e_ + R_ * int_du2_;
  r.u0 = u0_;
  r.tube_s = tube_;
  r.max_e_after = max_after_;
  return r;
}

EpisodeObserver::EpisodeObserver(const EpisodeSpec& spec)
    : spec_(spec), grid_(spec.h_ns, spec.nodes), path_(spec) {
  const std::size_t B = spec_.members.size();
  for (std::size_t m = 0; m < B; ++m) {
    nu_.push_back(Nu::of(spec_.model_of(m)));
    acc_.emplace_back(spec_.R, spec_.tube_radius, static_cast<double>(spec_.settle_ns) * 1e-9);
  }
  status_.assign(B, Status::ok);
  reason_.assign(B, "");
  end_step_.assign(B, -1);
  traced_.assign(B, false);
  prev_cmd_.members.resize(B);
}

void EpisodeObserver::set_trace(TraceSink sink, const std::vector<std::uint32_t>& members,
                                int every) {
  sink_ = std::move(sink);
  traced_.assign(traced_.size(), false);
  for (auto m : members)
    if (m < traced_.size()) traced_[m] = true;
  trace_every_ = every < 1 ? 1 : every;
}

void EpisodeObserver::on_step(const PlantStateData& s, const ReferenceData& ref_k,
                              const CommandData& sent, const std::vector<Vec4>& e_measured) {
  const std::int64_t k = s.step;
  const CommandData& cmd = path_.apply(sent);
  const auto& rule = grid_.rule();
  for (std::size_t m = 0; m < acc_.size(); ++m) {
    if (status_[m] != Status::ok) continue;
    const MemberState& ms = s.members[m];
    if (ms.status != Status::ok) {
      fail(m, ms.status, ms.status == Status::diverged ? "plant state diverged" : "input rejected",
           k);
      continue;
    }
    const Gains& l = spec_.members[m].gains;
    if (k > 0) {
      const MemberCommand& c = prev_cmd_.members[m];
      const double tk1 = grid_.t(k - 1);
      for (int j = 0; j < rule.n; ++j) {
        const auto ju = static_cast<std::size_t>(j);
        const double t = grid_.node_t(k - 1, j);
        const Vec4& x = ms.nodes[ju];
        const RefPoint& d = prev_ref_.nodes[ju];
        const auto L = law(nu_[m], l, x, d);
        const Vec4 e{L.e1, L.e2, L.e3, L.e4};
        const double u = held_input(spec_.hold, c, tk1, t, x);
        acc_[m].add_integral(rule.w[ju] * grid_.h(), cost_sample(spec_.Q, e, u, u_ss(nu_[m], d)));
        acc_[m].observe(t, e);
      }
    }
    Vec4 e = e_measured[m];
    if (ms.y != ms.x) {
      const auto L = law(nu_[m], l, ms.x, ref_k.at_step);
      e = {L.e1, L.e2, L.e3, L.e4};
    }
    const MemberCommand& c = cmd.members[m];
    at_instant(m, k, ms.x, ref_k.at_step, e, c.u);
    if (c.status != Status::ok) fail(m, c.status, "control law not finite", k);
  }
  prev_cmd_.step = cmd.step;
  prev_cmd_.members = cmd.members;
  prev_ref_ = ref_k;
}

void EpisodeObserver::at_instant(std::size_t m, std::int64_t k, const Vec4& x, const RefPoint& d,
                                 const Vec4& e, double u) {
  acc_[m].observe(grid_.t(k), e);
  if (k == 0) acc_[m].set_u0(u);
  if (sink_ && traced_[m] && k % trace_every_ == 0)
    sink_(static_cast<std::uint32_t>(m), TraceRow{k, grid_.t(k), x, d[0], e, u, u_ss(nu_[m], d)});
}

void EpisodeObserver::add_integrals(std::size_t m, double J_e, double int_du2) {
  acc_[m].add_integral(1.0, {J_e, int_du2});
}

void EpisodeObserver::fail(std::size_t m, Status s, std::string reason, std::int64_t step) {
  status_[m] = s;
  reason_[m] = std::move(reason);
  end_step_[m] = step;
}

std::vector<MemberResult> EpisodeObserver::results() const {
  std::vector<MemberResult> out;
  for (std::size_t m = 0; m < acc_.size(); ++m) {
    MemberResult r = acc_[m].result();
    r.diverged_step = end_step_[m];
    if (status_[m] != Status::ok) r.fail(status_[m], reason_[m]);
    out.push_back(r);
  }
  return out;
}

}  // namespace fjr
