#pragma once
// Command-line overrides of scenario entries (`fjr run --gains ... --h ...`).
#include <cstdint>
#include <optional>
#include <string>

#include "fjr/config/scenario.hpp"

namespace fjr {

// Command-line overrides of scenario entries.
struct Overrides {
  std::optional<Gains> gains;          // --gains a,b,c,d (all members)
  std::optional<double> R;             // --R
  std::optional<double> h;             // --h [s]
  std::optional<Hold> hold;            // --hold zoh|affine
  std::optional<std::uint64_t> seed;   // --seed (member m gets seed + m)
  std::optional<int> nodes;            // --nodes
  std::optional<int> domain_id;        // --domain
  std::optional<int> lanes;            // --lanes
  std::optional<double> realtime_rtf;  // --realtime: pacing.mode realtime at the rtf of --rtf
  std::optional<int> trace_every;      // --trace-every
};
// Applies and re-validates; a bad value throws InputError naming the flag as the key.
void apply_overrides(Scenario& s, const Overrides& o, Use use = Use::all);
// Parses "a,b,c,d" for --gains, or "best-of:DIR": the best gains of `fjr optimize --out DIR`
// (DIR/summary.json, optimizer.best_gains, exactly); throws InputError("--gains", ...).
inline constexpr const char* kBestOfPrefix = "best-of:";
Gains parse_gains(const std::string& text);

}  // namespace fjr
