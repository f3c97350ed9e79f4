#pragma once
// The FMU's start values, resources/fjr_fmu.txt: the scenario's values that the exporter put
// in modelDescription.xml as start attributes, in a form the FMU reads without an XML parser.
//   fjr-fmu 1
//   role controller|plant
//   token <the guid / instantiationToken>
//   nodes N / kind K / terms M      (the Shape)
//   <vr> <value, 17 significant digits>     one line per variable with a start value
#include <string>

#include "fjr/core/spec.hpp"
#include "fjr/fmi/variables.hpp"

namespace fjr::fmi {

inline constexpr const char* kStartFile = "fjr_fmu.txt";

struct StartValues {
  FmuRole role = FmuRole::controller;
  std::string token;
  Shape shape;
  EpisodeSpec spec;  // shape.blank() with every start value set
};

std::string start_values_text(FmuRole role, const EpisodeSpec& spec, const std::string& token);
// Parses the text; throws std::runtime_error with the line at fault.
StartValues parse_start_values(const std::string& text);

}  // namespace fjr::fmi
