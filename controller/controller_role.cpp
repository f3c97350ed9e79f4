#include "fjr/controller/controller_role.hpp"

#include <cmath>
#include <limits>

namespace fjr {

ControllerRole::ControllerRole(const EpisodeSpec& spec)
    : spec_(spec), grid_(spec.h_ns, spec.nodes) {
  const std::size_t B = spec_.members.size();
  for (std::size_t m = 0; m < B; ++m) {
    nu_.push_back(Nu::of(spec_.model_of(m)));
    acc_.emplace_back(spec_.R, spec_.tube_radius, static_cast<double>(spec_.settle_ns) * 1e-9);
  }
  status_.assign(B, Status::ok);
  reason_.assign(B, "");
  diverged_step_.assign(B, -1);
  cmd_.members.resize(B);
}

void ControllerRole::set_trace(TraceSink sink, std::vector<std::uint32_t> members, int every) {
  sink_ = std::move(sink);
  trace_members_ = std::move(members);
  trace_every_ = every < 1 ? 1 : every;
}

namespace {
bool finite4(const Vec4& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}
}  // namespace

void ControllerRole::trace(std::uint32_t m, std::int64_t k, const Vec4& x, const RefPoint& d,
                           const Vec4& e, double u) {
  if (!sink_ || k % trace_every_ != 0) return;
  bool wanted = false;
  for (auto tm : trace_members_) wanted = wanted || tm == m;
  if (!wanted) return;
  sink_(m, TraceRow{k, grid_.t(k), x, d[0], e, u, u_ss(nu_[m], d)});
}

const CommandData& ControllerRole::on_state(const PlantStateData& s, const ReferenceData& ref_k) {
  const std::int64_t k = s.step;
  const std::int64_t N = spec_.steps;
  const auto& rule = grid_.rule();
  for (std::size_t m = 0; m < acc_.size(); ++m) {
    if (status_[m] != Status::ok) continue;
    const MemberState& ms = s.members[m];
    if (ms.status != Status::ok) {
      status_[m] = ms.status;
      reason_[m] = ms.status == Status::diverged ? "plant state diverged" : "input rejected";
      diverged_step_[m] = k;
      continue;
    }
    const Gains& l = spec_.members[m].gains;
    if (k > 0) {
      // J over [t_{k-1}, t_k]: h sum_j w_j [e^T Q e + R (u - u_ss)^2](t_{k-1} + c_j h), with u
      // the input the hold applied at the node state.
      const MemberCommand& c = cmd_.members[m];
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
    // The law (7) on the measured state y_k; the metrics on the true state x_k.
    MemberCommand& c = cmd_.members[m];
    LawLinearisation lin;
    if (spec_.hold == Hold::affine && k < N) {
      lin = law_linearised(nu_[m], l, ms.y, ref_k.at_step);
    } else {
      const auto L = law(nu_[m], l, ms.y, ref_k.at_step);
      lin.u = L.u;
      lin.e = {L.e1, L.e2, L.e3, L.e4};
    }
    Vec4 e_true = lin.e;
    if (ms.y != ms.x) {
      const auto L = law(nu_[m], l, ms.x, ref_k.at_step);
      e_true = {L.e1, L.e2, L.e3, L.e4};
    }
    acc_[m].observe(grid_.t(k), e_true);
    if (k == 0) acc_[m].set_u0(lin.u);
    if (!std::isfinite(lin.u) || !finite4(lin.K) || !std::isfinite(lin.g)) {
      status_[m] = Status::diverged;
      reason_[m] = "control law not finite";
      diverged_step_[m] = k;
    }
    c.status = status_[m];
    c.u = lin.u;
    c.K = lin.K;
    c.g = lin.g;
    c.x_ref = ms.y;
    trace(static_cast<std::uint32_t>(m), k, ms.x, ref_k.at_step, e_true, lin.u);
  }
  for (std::size_t m = 0; m < acc_.size(); ++m)
    if (status_[m] != Status::ok) cmd_.members[m].status = status_[m];
  cmd_.step = k;
  prev_ref_ = ref_k;
  if (k >= N) done_ = true;
  return cmd_;
}

std::vector<MemberResult> ControllerRole::results() const {
  std::vector<MemberResult> out;
  for (std::size_t m = 0; m < acc_.size(); ++m) {
    MemberResult r = acc_[m].result();
    r.status = status_[m];
    r.reason = reason_[m];
    r.diverged_step = diverged_step_[m];
    if (r.status != Status::ok) r.fail(r.status, r.reason);
    out.push_back(r);
  }
  return out;
}

}  // namespace fjr
