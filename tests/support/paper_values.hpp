#pragma once
// Reads ../shared/reference/paper_values.json (the independently computed reference values).
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace fjr::testing {

inline const nlohmann::json& paper_values() {
  static const nlohmann::json j = [] {
    const std::string candidates[] = {
        std::string(FJR_SOURCE_ROOT) + "/tests/data/paper_values.json",
        std::string(FJR_SOURCE_ROOT) + "/../shared/reference/paper_values.json"};
    for (const auto& p : candidates) {
      std::ifstream f(p);
      if (f) return nlohmann::json::parse(f);
    }
    throw std::runtime_error("paper_values.json not found");
  }();
  return j;
}

}  // namespace fjr::testing
