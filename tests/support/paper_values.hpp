#pragma once
// Reads tests/data/paper_values.json (the independently computed reference values).
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace fjr::testing {

inline const nlohmann::json& paper_values() {
  static const nlohmann::json j = [] {
    const std::string path = std::string(FJR_SOURCE_ROOT) + "/tests/data/paper_values.json";
    std::ifstream f(path);
    if (!f) throw std::runtime_error(path + ": not found");
    return nlohmann::json::parse(f);
  }();
  return j;
}

}  // namespace fjr::testing
