#include "fjr/core/spec.hpp"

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

}  // namespace fjr
