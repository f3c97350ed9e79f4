#include "fjr/core/spec.hpp"

#include <cmath>
#include <limits>

namespace fjr {

const char* to_string(Status s) {
  switch (s) {
    case Status::ok:
      return "ok";
    case Status::diverged:
      return "diverged";
    case Status::timeout:
      return "timeout";
    case Status::peer_lost:
      return "peer_lost";
    case Status::rejected:
      return "rejected";
    case Status::invalid_input:
      return "invalid_input";
    case Status::deadline_missed:
      return "deadline_missed";
  }
  return "unknown";  // a value outside the enumeration (e.g. a corrupt wire byte)
}

void MemberResult::fail(Status s, std::string why) {
  status = s;
  reason = std::move(why);
  J = J_e = int_du2 = std::numeric_limits<double>::quiet_NaN();
}

MemberResult MemberResult::never_ran(Status s, std::string why) {
  MemberResult m;
  m.fail(s, std::move(why));
  m.u0 = std::numeric_limits<double>::quiet_NaN();
  return m;
}

bool diverged(const Vec4& x) {
  for (double v : x)
    if (!std::isfinite(v) || std::abs(v) > kDivergenceBound) return true;
  return false;
}

}  // namespace fjr
