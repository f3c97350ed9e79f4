#pragma once
// Loading a Co-Simulation FMU (FMI 2.0 or 3.0, detected from its modelDescription.xml) into
// this process: unzipped into a private temporary folder, its library opened with dlopen
// (RTLD_LOCAL), the folder removed when the Fmu goes. An FMU is native code running inside
// the importing process: it is as trusted as the program itself (docs/fmi.md).
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

namespace fjr::fmi {

// What went wrong with an FMU: the file, its description, its library or a call's status.
struct FmuError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct FmuVariable {
  std::uint32_t vr = 0;
  std::string causality, variability;
};

class Fmu {
 public:
  explicit Fmu(const std::string& path);  // throws FmuError
  ~Fmu();
  Fmu(const Fmu&) = delete;
  Fmu& operator=(const Fmu&) = delete;
  int fmi_version() const { return version_; }
  const std::string& model_identifier() const { return id_; }
  const std::string& token() const { return token_; }
  const std::string& path() const { return path_; }
  const std::map<std::string, FmuVariable>& variables() const { return vars_; }
  // The value reference of a Float64/Real variable; throws FmuError naming it when absent.
  std::uint32_t vr(const std::string& name) const;
  std::string resource_dir() const { return dir_ + "/resources/"; }
  void* symbol(const char* name) const;  // throws FmuError when the library lacks it

 private:
  void read_description(const std::string& xml);
  std::string path_, dir_, id_, token_;
  int version_ = 0;
  void* lib_ = nullptr;
  std::map<std::string, FmuVariable> vars_;
};

// One instance of a loaded FMU, through the calling sequence of its FMI version; every call
// that does not return OK throws FmuError with the FMU's own log messages.
class FmuInstance {
 public:
  FmuInstance(const Fmu& fmu, const std::string& name);
  ~FmuInstance();
  FmuInstance(const FmuInstance&) = delete;
  FmuInstance& operator=(const FmuInstance&) = delete;
  // Setup (start 0, stop T) and initialization mode; set parameters between begin and end.
  void begin_initialization(double stop_time);
  void end_initialization();
  void set(std::uint32_t vr, double value);
  double get(std::uint32_t vr);
  void do_step(double t, double h);
  const std::string& log() const { return log_; }

 private:
  struct Api;
  [[noreturn]] void fail(const std::string& call);
  const Fmu& fmu_;
  std::string name_;
  std::unique_ptr<Api> api_;
  void* instance_ = nullptr;
  std::string log_;
  double stop_ = 0.0;
};

}  // namespace fjr::fmi
