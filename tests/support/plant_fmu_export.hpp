#pragma once
// A scenario's plant exported by `fjr fmu export --role plant` into a fresh temporary folder
// (removed with the object), for the tests that import it back as the plant of a lane.
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "fjr/config/scenario.hpp"
#include "fjr/fmi/export.hpp"

namespace fjr::testing {

struct ExportedPlant {
  std::filesystem::path dir;
  std::string fmu;
  ~ExportedPlant() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
};

inline std::unique_ptr<ExportedPlant> export_plant(const Scenario& s, int version,
                                                   const std::string& tag) {
  auto e = std::make_unique<ExportedPlant>();
  e->dir = std::filesystem::temp_directory_path() /
           ("fjr-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(version));
  const fmi::ExportRequest r{s.episode, s.name,          fmi::FmuRole::plant,
                             version,   e->dir.string(), FJR_FMU_LIBRARY};
  e->fmu = fmi::export_fmu(r);
  return e;
}

}  // namespace fjr::testing
