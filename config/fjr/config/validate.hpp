#pragma once
// Validation of a Scenario; the keys in messages are the YAML keys.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fjr/config/scenario.hpp"

namespace fjr {

// Checks physical sanity: positive inertias and stiffness, h > 0, T a whole number of steps,
// finite gains, 1..64 members, nodes 1..8, noise holds a whole number of steps, the trace
// within trace_max_bytes, ...; the optimizer section only when `use` is optimize or all.
void validate(const Scenario& s, Use use = Use::all);
// rows * kTraceRowBytes for `traced_members` trace files, rows = steps / trace_every + 1.
std::int64_t estimated_trace_bytes(const Scenario& s, std::size_t traced_members);
// Throws InputError(where, key, ...) with the estimate and how to lower it (trace_every) when
// estimated_trace_bytes(s, traced_members) > s.trace_max_bytes.
void check_trace_size(const Scenario& s, std::size_t traced_members, const std::string& where,
                      const std::string& key);

}  // namespace fjr
