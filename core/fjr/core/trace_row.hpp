#pragma once
// One row of an episode's trace, as every runner produces it and trace.csv / the trace topic
// carry it.
#include <cstdint>
#include <functional>

#include "fjr/core/spec.hpp"

namespace fjr {

// t, x1..x4, x_d, e1..e4, u, u_ss at step k.
struct TraceRow {
  std::int64_t step = 0;
  double t = 0;
  Vec4 x{};
  double xd = 0;
  Vec4 e{};
  double u = 0;
  double uss = 0;
};
using TraceSink = std::function<void(std::uint32_t member, const TraceRow&)>;

}  // namespace fjr
