#pragma once
// modelDescription.xml of fjr's FMUs, FMI 2.0 or 3.0, from the variable table
// (fmi/fjr/fmi/variables.hpp) with the scenario's values as start values.
#include <string>

#include "fjr/core/spec.hpp"
#include "fjr/fmi/variables.hpp"

namespace fjr::fmi {

// "fjr_controller" / "fjr_plant": the model identifier and the shared library's name.
std::string model_identifier(FmuRole role);

struct DescriptionInput {
  FmuRole role = FmuRole::controller;
  int fmi_version = 2;     // 2 or 3
  std::string model_name;  // the scenario's name (escaped here)
  EpisodeSpec spec;        // one member, the values to export
};

// The token (FMI 2 guid, FMI 3 instantiationToken): a hash of everything else in the file,
// as "{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}", so equal exports have equal tokens.
std::string description_token(const DescriptionInput& in);
std::string model_description_xml(const DescriptionInput& in, const std::string& token);

}  // namespace fjr::fmi
