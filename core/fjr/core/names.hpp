#pragma once
// The one table of each set of names the user types: the roles, the transports and the
// optimiser algorithms. The scenario parser (config/), the command line (apps/, lane/node_cli.cpp),
// the nodes and the launchers (dds/, lane/, launch/) all check against these, so a name is added
// in one place. In core/ because dds/ and wire/ use them and link neither YAML nor NLopt.
#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace fjr::names {

// ---- roles
inline constexpr std::string_view kPlant = "plant";
inline constexpr std::string_view kReference = "reference";
inline constexpr std::string_view kController = "controller";
inline constexpr std::string_view kOptimizer = "optimizer";
inline constexpr std::string_view kLauncher = "launcher";
inline constexpr std::string_view kObserver = "observer";
// The three node roles of a lane, in launch order: what `dds.external` and `--external` may name.
inline constexpr std::array<std::string_view, 3> kLaneRoles{kPlant, kReference, kController};
// The lane roles and the two lane clients (the optimiser node and `fjr run`'s launcher): every
// participant with a DDS-Security identity of its own (`fjr security init` makes one each).
inline constexpr std::array<std::string_view, 5> kSecurityRoles{kPlant, kReference, kController,
                                                                kOptimizer, kLauncher};

// ---- transports (`dds.transport`, `--transport`)
inline constexpr std::string_view kShmUdp = "shm+udp";
inline constexpr std::string_view kUdp = "udp";
inline constexpr std::string_view kShm = "shm";
inline constexpr std::array<std::string_view, 3> kTransports{kShmUdp, kUdp, kShm};
inline constexpr std::string_view kDefaultTransport = kShmUdp;
// The node programs also accept this spelling of shm+udp (parse_transport in dds/dds.cpp).
inline constexpr std::string_view kTransportAlias = "udp+shm";

// ---- optimiser algorithms (`optimizer.algorithm`, `--algorithm`): NLopt names
struct Algorithm {
  std::string_view name;
  bool constrained;  // takes the Routh-Hurwitz margins as inequality constraints
};
inline constexpr std::array<Algorithm, 7> kAlgorithms{{{"LD_LBFGS", false},
                                                       {"LD_SLSQP", true},
                                                       {"LD_MMA", true},
                                                       {"LN_BOBYQA", false},
                                                       {"LN_SBPLX", false},
                                                       {"LN_NELDERMEAD", false},
                                                       {"LN_COBYLA", true}}};
inline constexpr std::string_view kDefaultAlgorithm = kAlgorithms[0].name;
inline constexpr std::array<std::string_view, kAlgorithms.size()> kAlgorithmNames = [] {
  std::array<std::string_view, kAlgorithms.size()> n{};
  for (std::size_t i = 0; i < n.size(); ++i) n[i] = kAlgorithms[i].name;
  return n;
}();

// ---- helpers
template <class Names>
constexpr bool contains(const Names& names, std::string_view v) {
  return std::find(std::begin(names), std::end(names), v) != std::end(names);
}
// The names as std::string (for CLI11's IsMember and message builders).
template <class Names>
std::vector<std::string> strings(const Names& names) {
  return std::vector<std::string>(std::begin(names), std::end(names));
}
// "a, b, c" with `sep`; the last separator is `last` when given ("a, b or c").
template <class Names>
std::string join(const Names& names, std::string_view sep = ", ", std::string_view last = {}) {
  std::string out;
  std::size_t i = 0;
  const std::size_t n = static_cast<std::size_t>(std::end(names) - std::begin(names));
  for (const auto& v : names) {
    if (i) out += (i + 1 == n && !last.empty()) ? last : sep;
    out += v;
    ++i;
  }
  return out;
}

}  // namespace fjr::names
