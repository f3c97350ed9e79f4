#pragma once
// One instance of fjr's FMU, whatever the FMI version: the controller (the reference generator
// and the law (7) of ControllerRole) or the plant (PlantRole's fixed RK4 sequence of eq. (1)),
// behind get/set by value reference and a communication step. fmu_fmi2.cpp and fmu_fmi3.cpp
// are the two C interfaces around it. No math here: the roles are fjr's own objects, so the
// FMUs in a zero-order-hold master give the bits of `fjr run --in-process`.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fjr/controller/controller_role.hpp"
#include "fjr/core/step_data.hpp"
#include "fjr/fmi/start_values.hpp"
#include "fjr/plant/plant_role.hpp"
#include "fjr/reference/reference.hpp"

namespace fjr::fmi {

class FmuModel {
 public:
  explicit FmuModel(StartValues start);
  FmuRole role() const { return role_; }
  const std::string& token() const { return token_; }
  // Each returns false with error() set on a value reference that does not exist, a value
  // that may not be set now, or a step that is not the next one on the grid of h.
  bool set(std::uint32_t vr, double value);
  bool get(std::uint32_t vr, double& value);
  // n values at once (FMI's GetReal / GetFloat64 and SetReal / SetFloat64), stopping at the
  // first failure.
  bool get(const std::uint32_t* vr, std::size_t n, double* values);
  bool set(const std::uint32_t* vr, std::size_t n, const double* values);
  bool exit_initialization();
  // One communication step [t, t + h]: t must be t_k = k h and h the parameter h.
  bool do_step(double t, double h);
  void reset();
  const std::string& error() const { return error_; }

 private:
  bool fail(std::string why);
  void build();     // the role objects from spec_, at step 0
  void evaluate();  // controller: the law at the inputs of step k, if they changed
  EpisodeSpec spec_;
  EpisodeSpec start_spec_;
  FmuRole role_;
  std::string token_;
  std::vector<Variable> vars_;
  std::uint32_t in0_ = 0, out0_ = 0;  // the first input and the first output
  std::vector<double> values_;        // by value reference (inputs, outputs, parameters)
  bool initialized_ = false;
  bool built_ = false;
  bool dirty_ = true;
  std::int64_t k_ = 0;
  std::unique_ptr<ReferenceRole> reference_;
  std::unique_ptr<ControllerRole> controller_;
  std::unique_ptr<PlantRole> plant_;
  std::string error_;
};

// The FMU's start values from its resources folder (kStartFile in it); throws
// std::runtime_error naming the file when it is missing or malformed.
StartValues read_start_values(const std::string& resource_dir);
// A file: URI (FMI 2's fmuResourceLocation) as a path: "file:///a/b", "file:/a/b",
// "file://localhost/a/b", with %XX decoded; a plain path is returned as it is.
std::string path_of_file_uri(const std::string& uri);

}  // namespace fjr::fmi
