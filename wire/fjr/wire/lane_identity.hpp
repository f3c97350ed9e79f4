#pragma once
// Who may talk to a lane (DDS-free): DDS participant GUID prefixes as hex text, the pinned
// peers that Control(start) carries ("plant=<hex>;reference=<hex>;controller=<hex>"), the
// "key=value;..." details of claims, and run scopes.
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>

namespace fjr {

using GuidPrefixBytes = std::array<std::uint8_t, 12>;

// 24 lower-case hex digits.
std::string prefix_hex(const GuidPrefixBytes& p);
// Exactly 24 hex digits (either case); nullopt otherwise.
std::optional<GuidPrefixBytes> parse_prefix_hex(const std::string& text);

// "k1=v1;k2=v2" <-> map; parse ignores empty items and items without '='.
std::string format_kv(const std::map<std::string, std::string>& kv);
std::map<std::string, std::string> parse_kv(const std::string& text);

// The participants of a lane's three roles, as pinned at the ready barrier.
struct LanePins {
  std::string plant, reference, controller;  // prefix_hex of each role's participant
};
std::string format_pins(const LanePins& p);
// nullopt unless all three roles are given as valid prefixes.
std::optional<LanePins> parse_pins(const std::string& text);

// A run scope: 12 random hex digits (partitions fjr.lane.<lane>.<scope>, fjr.status.<scope>).
std::string random_scope();
// A valid scope: 1..32 characters of [0-9a-zA-Z_-].
bool valid_scope(const std::string& s);

}  // namespace fjr
