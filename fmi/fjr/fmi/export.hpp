#pragma once
// `fjr fmu export`: a scenario's controller or plant as a Co-Simulation FMU (docs/fmi.md).
#include <string>

#include "fjr/core/spec.hpp"
#include "fjr/fmi/variables.hpp"

namespace fjr::fmi {

struct ExportRequest {
  EpisodeSpec spec;  // the scenario's episode; member 0 is exported
  std::string name;  // the scenario's name: the model name and the file's stem
  FmuRole role = FmuRole::controller;
  int fmi_version = 2;
  std::string out_dir;
  std::string binary;  // the built FMU library (libfjr_fmu.so)
};

// Why the episode cannot be an FMU ("" when it can): noise and step torques (the plant FMU
// takes its disturbances as inputs) and the affine hold (an FMU exchanges u at communication
// points: zero-order hold).
std::string export_problem(const EpisodeSpec& spec);
// The episode as the FMU sees it: member 0's gains, plant and model, and nothing else.
EpisodeSpec fmu_spec_of(const EpisodeSpec& spec);
// The file name of the FMU: the name's letters, digits, '-' and '_' (others as '_'),
// "_controller.fmu" or "_plant.fmu".
std::string fmu_file_name(const std::string& name, FmuRole role);
// Writes out_dir/fmu_file_name(...) and returns its path; throws std::runtime_error when a
// file cannot be read or written.
std::string export_fmu(const ExportRequest& r);

}  // namespace fjr::fmi
