#include "fjr/controller/controller_role.hpp"

#include <cmath>

namespace fjr {

ControllerRole::ControllerRole(const EpisodeSpec& spec) : spec_(spec) {
  const std::size_t B = spec_.members.size();
  for (std::size_t m = 0; m < B; ++m) nu_.push_back(Nu::of(spec_.model_of(m)));
  status_.assign(B, Status::ok);
  e_.assign(B, Vec4{});
  cmd_.members.resize(B);
}

namespace {
bool finite4(const Vec4& v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}
}  // namespace

const CommandData& ControllerRole::on_state(const PlantStateData& s, const ReferenceData& ref_k) {
  const std::int64_t k = s.step;
  const std::int64_t N = spec_.steps;
  for (std::size_t m = 0; m < status_.size(); ++m) {
    if (status_[m] != Status::ok) continue;
    const MemberState& ms = s.members[m];
    if (ms.status != Status::ok) {
      status_[m] = ms.status;
      continue;
    }
    // The law (7) on the measured state y_k; affine hold: with K = du/dx and g = du/dt.
    const Gains& l = spec_.members[m].gains;
    MemberCommand& c = cmd_.members[m];
    LawLinearisation lin;
    if (spec_.hold == Hold::affine && k < N) {
      lin = law_linearised(nu_[m], l, ms.y, ref_k.at_step);
    } else {
      const auto L = law(nu_[m], l, ms.y, ref_k.at_step);
      lin.u = L.u;
      lin.e = {L.e1, L.e2, L.e3, L.e4};
    }
    e_[m] = lin.e;
    if (!std::isfinite(lin.u) || !finite4(lin.K) || !std::isfinite(lin.g))
      status_[m] = Status::diverged;
    c.status = status_[m];
    c.u = lin.u;
    c.K = lin.K;
    c.g = lin.g;
    c.x_ref = ms.y;
  }
  for (std::size_t m = 0; m < status_.size(); ++m)
    if (status_[m] != Status::ok) cmd_.members[m].status = status_[m];
  cmd_.step = k;
  if (k >= N) done_ = true;
  return cmd_;
}

}  // namespace fjr
