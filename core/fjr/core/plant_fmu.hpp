#pragma once
// `plant: {fmu: FILE.fmu, inputs: {u: NAME}, outputs: {x1: NAME, ..., x4: NAME}}`: a
// co-simulation FMU as the plant of a lane instead of eq. (1) (docs/fmi.md). Plain struct;
// an empty path is the built-in plant.
#include <array>
#include <string>

namespace fjr {

struct PlantFmuSpec {
  std::string path;     // absolute (relative paths are taken from the scenario file's folder)
  std::string u = "u";  // the FMU's input for the torque u
  std::array<std::string, 4> x{"x1", "x2", "x3", "x4"};  // its outputs for x1..x4
  bool enabled() const { return !path.empty(); }
};

}  // namespace fjr
