#include "fjr/core/ros2_namespace.hpp"

#include <cstddef>

namespace fjr::ros2 {

std::string namespace_problem(const std::string& ns) {
  if (ns.empty() || ns[0] != '/') return "a namespace starts with '/'";
  if (ns == "/") return "";
  if (ns.back() == '/') return "no '/' at the end";
  std::size_t i = 1;
  while (i <= ns.size()) {
    const std::size_t j = std::min(ns.find('/', i), ns.size());
    if (j == i) return "no empty token (\"//\")";
    if (ns[i] >= '0' && ns[i] <= '9') return "no token that starts with a digit";
    for (std::size_t k = i; k < j; ++k) {
      const char ch = ns[k];
      if (!((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
            ch == '_'))
        return "only letters, digits, '_' and '/'";
    }
    i = j + 1;
  }
  return "";
}

}  // namespace fjr::ros2
