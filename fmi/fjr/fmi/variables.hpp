#pragma once
// The variables of fjr's two FMUs, one table for the model description (the exporter), the
// start-value file and the FMU itself, so a name, a value reference and the EpisodeSpec field
// behind it are written once. Every variable is a Float64 (FMI 2: Real); its value reference is
// its position in the table (the 1-based index of FMI 2's ModelStructure is vr + 1).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"

namespace fjr::fmi {

enum class FmuRole : std::uint8_t { controller, plant };
enum class Causality : std::uint8_t { independent, input, output, parameter, local };
enum class Variability : std::uint8_t { constant, fixed, continuous };

const char* to_string(FmuRole r);
const char* to_string(Causality c);
const char* to_string(Variability v);

struct Variable {
  std::string name;
  std::uint32_t vr = 0;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  std::string unit;  // "" for none
  std::string description;
  // A parameter or constant: the EpisodeSpec field it is (seconds for integer-ns fields), read
  // and written; an input: its start value, read only.
  std::function<double(const EpisodeSpec&)> get;
  std::function<void(EpisodeSpec&, double)> set;
  // The "initial" attribute of FMI: exact for parameters and constants, calculated for
  // outputs, none for inputs and the independent variable.
  const char* initial() const;
  bool has_start() const;  // inputs, parameters, constants
};

// What fixes the table's length: the Gauss-Legendre nodes (the plant's node outputs) and the
// reference kind with its number of sine terms (the controller's reference parameters).
struct Shape {
  int nodes = 2;
  ReferenceKind kind = ReferenceKind::paper;
  std::size_t terms = 0;
  static Shape of(const EpisodeSpec& s);
  // A spec of fjr's defaults with this shape (what set() then fills in).
  EpisodeSpec blank() const;
};

std::vector<Variable> variables(FmuRole role, const Shape& shape);

// The value reference of `name` in the table; throws std::out_of_range naming it when absent.
std::uint32_t vr_of(const std::vector<Variable>& vars, const std::string& name);

// The value references of the plant's node outputs "node<j>.x<i>", j = 1..nodes.
std::string node_output_name(int j, int i);

}  // namespace fjr::fmi
