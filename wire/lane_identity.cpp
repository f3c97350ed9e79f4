#include "fjr/wire/lane_identity.hpp"

#include <unistd.h>

#include <chrono>
#include <random>

namespace fjr {

std::string prefix_hex(const GuidPrefixBytes& p) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (auto b : p) {
    s += d[b >> 4];
    s += d[b & 15];
  }
  return s;
}

std::optional<GuidPrefixBytes> parse_prefix_hex(const std::string& t) {
  if (t.size() != 24) return std::nullopt;
  auto nib = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  GuidPrefixBytes p{};
  for (std::size_t i = 0; i < 12; ++i) {
    const int hi = nib(t[2 * i]), lo = nib(t[2 * i + 1]);
    if (hi < 0 || lo < 0) return std::nullopt;
    p[i] = static_cast<std::uint8_t>(hi * 16 + lo);
  }
  return p;
}

std::string format_kv(const std::map<std::string, std::string>& kv) {
  std::string s;
  for (const auto& [k, v] : kv) s += (s.empty() ? "" : ";") + k + "=" + v;
  return s;
}

std::map<std::string, std::string> parse_kv(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t j = text.find(';', i);
    if (j == std::string::npos) j = text.size();
    const std::string item = text.substr(i, j - i);
    const std::size_t eq = item.find('=');
    if (eq != std::string::npos && eq > 0) kv[item.substr(0, eq)] = item.substr(eq + 1);
    i = j + 1;
  }
  return kv;
}

std::string format_pins(const LanePins& p) {
  return "plant=" + p.plant + ";reference=" + p.reference + ";controller=" + p.controller;
}

std::optional<LanePins> parse_pins(const std::string& text) {
  auto kv = parse_kv(text);
  LanePins p;
  p.plant = kv["plant"];
  p.reference = kv["reference"];
  p.controller = kv["controller"];
  if (!parse_prefix_hex(p.plant) || !parse_prefix_hex(p.reference) ||
      !parse_prefix_hex(p.controller))
    return std::nullopt;
  return p;
}

std::string random_scope() {
  std::random_device rd;
  std::mt19937_64 g(
      (static_cast<std::uint64_t>(rd()) << 32) ^ rd() ^
      static_cast<std::uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()) ^
      (static_cast<std::uint64_t>(getpid()) << 17));
  static const char* d = "0123456789abcdef";
  std::string s;
  std::uint64_t x = g();
  for (int i = 0; i < 12; ++i, x >>= 4) s += d[x & 15];
  return s;
}

bool valid_scope(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' ||
          c == '-'))
      return false;
  return true;
}

}  // namespace fjr
