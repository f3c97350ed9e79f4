#include "fjr/fmi/importer.hpp"

#include <dlfcn.h>
#include <tinyxml2.h>

#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fjr/fmi/fmi2_functions.h"
#include "fjr/fmi/fmi3_functions.h"
#include "fjr/fmi/zip.hpp"

namespace fs = std::filesystem;

namespace fjr::fmi {

namespace {
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FmuError(path + ": cannot read the FMU");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

Fmu::Fmu(const std::string& path) : path_(path) {
  std::vector<ZipEntry> entries;
  try {
    entries = unzip_bytes(slurp(path));
  } catch (const std::runtime_error& e) {
    throw FmuError(path + ": " + e.what());
  }
  std::string tmpl = (fs::temp_directory_path() / "fjr-fmu-XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) throw FmuError("cannot make a temporary folder");
  dir_ = tmpl;
  const ZipEntry* description = nullptr;
  for (const ZipEntry& e : entries) {
    const fs::path p = fs::path(dir_) / e.name;
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary)
        .write(e.data.data(), static_cast<std::streamsize>(e.data.size()));
    if (e.name == "modelDescription.xml") description = &e;
  }
  if (description == nullptr) throw FmuError(path + ": no modelDescription.xml in the FMU");
  read_description(description->data);
  const std::string lib =
      dir_ + "/binaries/" + (version_ == 3 ? "x86_64-linux" : "linux64") + "/" + id_ + ".so";
  lib_ = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (lib_ == nullptr) throw FmuError(path + ": cannot load its library: " + dlerror());
}

Fmu::~Fmu() {
  if (lib_ != nullptr) dlclose(lib_);
  std::error_code ec;
  if (!dir_.empty()) fs::remove_all(dir_, ec);
}

void Fmu::read_description(const std::string& xml) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw FmuError(path_ + ": modelDescription.xml is not well-formed XML");
  const tinyxml2::XMLElement* root = doc.FirstChildElement("fmiModelDescription");
  const char* v = root != nullptr ? root->Attribute("fmiVersion") : nullptr;
  if (v == nullptr) throw FmuError(path_ + ": no fmiModelDescription with an fmiVersion");
  const std::string ver = v;
  version_ = ver.rfind("2.", 0) == 0 ? 2 : ver.rfind("3.", 0) == 0 ? 3 : 0;
  if (version_ == 0) throw FmuError(path_ + ": FMI version " + ver + " (2.0 and 3.0 are read)");
  const tinyxml2::XMLElement* cs = root->FirstChildElement("CoSimulation");
  if (cs == nullptr || cs->Attribute("modelIdentifier") == nullptr)
    throw FmuError(path_ + ": not a co-simulation FMU (no CoSimulation element)");
  id_ = cs->Attribute("modelIdentifier");
  const char* tok = root->Attribute(version_ == 3 ? "instantiationToken" : "guid");
  token_ = tok != nullptr ? tok : "";
  const tinyxml2::XMLElement* mv = root->FirstChildElement("ModelVariables");
  for (auto* e = mv != nullptr ? mv->FirstChildElement() : nullptr; e != nullptr;
       e = e->NextSiblingElement()) {
    const bool real = version_ == 3 ? std::string(e->Name()) == "Float64"
                                    : e->FirstChildElement("Real") != nullptr;
    if (!real || e->Attribute("name") == nullptr) continue;
    FmuVariable var;
    var.vr = e->UnsignedAttribute("valueReference");
    var.causality = e->Attribute("causality") != nullptr ? e->Attribute("causality") : "local";
    var.variability =
        e->Attribute("variability") != nullptr ? e->Attribute("variability") : "continuous";
    vars_[e->Attribute("name")] = var;
  }
}

std::uint32_t Fmu::vr(const std::string& name) const {
  const auto it = vars_.find(name);
  if (it == vars_.end()) throw FmuError(path_ + ": no Float64 variable named '" + name + "'");
  return it->second.vr;
}

void* Fmu::symbol(const char* name) const {
  void* s = dlsym(lib_, name);
  if (s == nullptr) throw FmuError(path_ + ": its library has no function " + name);
  return s;
}

struct FmuInstance::Api {
  fmi2CallbackFunctions cb2{};
};

namespace {
void log2(fmi2ComponentEnvironment env, fmi2String, fmi2Status, fmi2String, fmi2String fmt, ...) {
  char buf[2048];
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  *static_cast<std::string*>(env) += std::string(buf) + "\n";
}
void log3(fmi3InstanceEnvironment env, fmi3Status, fmi3String, fmi3String message) {
  *static_cast<std::string*>(env) += std::string(message != nullptr ? message : "") + "\n";
}
template <class F>
F* fn(const Fmu& f, const char* name) {
  return reinterpret_cast<F*>(f.symbol(name));
}
}  // namespace

FmuInstance::FmuInstance(const Fmu& fmu, const std::string& name)
    : fmu_(fmu), name_(name), api_(std::make_unique<Api>()) {
  const std::string res = fmu.resource_dir();
  if (fmu.fmi_version() == 2) {
    api_->cb2 = {log2, nullptr, nullptr, nullptr, &log_};
    instance_ = fn<fmi2InstantiateTYPE>(fmu, "fmi2Instantiate")(
        name.c_str(), fmi2CoSimulation, fmu.token().c_str(), ("file://" + res).c_str(), &api_->cb2,
        fmi2False, fmi2False);
  } else {
    instance_ = fn<fmi3InstantiateCoSimulationTYPE>(fmu, "fmi3InstantiateCoSimulation")(
        name.c_str(), fmu.token().c_str(), res.c_str(), false, false, false, false, nullptr, 0,
        &log_, log3, nullptr);
  }
  if (instance_ == nullptr) throw FmuError(fmu.path() + ": instantiation failed: " + log_);
}

FmuInstance::~FmuInstance() {
  if (instance_ == nullptr) return;
  if (fmu_.fmi_version() == 2) {
    fn<fmi2TerminateTYPE>(fmu_, "fmi2Terminate")(instance_);
    fn<fmi2FreeInstanceTYPE>(fmu_, "fmi2FreeInstance")(instance_);
  } else {
    fn<fmi3TerminateTYPE>(fmu_, "fmi3Terminate")(instance_);
    fn<fmi3FreeInstanceTYPE>(fmu_, "fmi3FreeInstance")(instance_);
  }
}

void FmuInstance::fail(const std::string& call) {
  throw FmuError(fmu_.path() + ": " + call + " failed" + (log_.empty() ? "" : ": " + log_));
}

void FmuInstance::begin_initialization(double stop_time) {
  stop_ = stop_time;
  bool ok = false;
  if (fmu_.fmi_version() == 2) {
    ok = fn<fmi2SetupExperimentTYPE>(fmu_, "fmi2SetupExperiment")(instance_, fmi2False, 0.0, 0.0,
                                                                  fmi2True, stop_time) == fmi2OK &&
         fn<fmi2EnterInitializationModeTYPE>(fmu_, "fmi2EnterInitializationMode")(instance_) ==
             fmi2OK;
  } else {
    ok = fn<fmi3EnterInitializationModeTYPE>(fmu_, "fmi3EnterInitializationMode")(
             instance_, false, 0.0, 0.0, true, stop_time) == fmi3OK;
  }
  if (!ok) fail("entering initialization mode");
}

void FmuInstance::end_initialization() {
  const bool ok = fmu_.fmi_version() == 2
                      ? fn<fmi2ExitInitializationModeTYPE>(
                            fmu_, "fmi2ExitInitializationMode")(instance_) == fmi2OK
                      : fn<fmi3ExitInitializationModeTYPE>(
                            fmu_, "fmi3ExitInitializationMode")(instance_) == fmi3OK;
  if (!ok) fail("ExitInitializationMode");
}

void FmuInstance::set(std::uint32_t vr, double value) {
  const bool ok =
      fmu_.fmi_version() == 2
          ? fn<fmi2SetRealTYPE>(fmu_, "fmi2SetReal")(instance_, &vr, 1, &value) == fmi2OK
          : fn<fmi3SetFloat64TYPE>(fmu_, "fmi3SetFloat64")(instance_, &vr, 1, &value, 1) == fmi3OK;
  if (!ok) fail("setting value reference " + std::to_string(vr));
}

double FmuInstance::get(std::uint32_t vr) {
  double value = 0.0;
  const bool ok =
      fmu_.fmi_version() == 2
          ? fn<fmi2GetRealTYPE>(fmu_, "fmi2GetReal")(instance_, &vr, 1, &value) == fmi2OK
          : fn<fmi3GetFloat64TYPE>(fmu_, "fmi3GetFloat64")(instance_, &vr, 1, &value, 1) == fmi3OK;
  if (!ok) fail("getting value reference " + std::to_string(vr));
  return value;
}

void FmuInstance::do_step(double t, double h) {
  bool ok = false;
  if (fmu_.fmi_version() == 2) {
    ok = fn<fmi2DoStepTYPE>(fmu_, "fmi2DoStep")(instance_, t, h, fmi2True) == fmi2OK;
  } else {
    bool event = false, terminate = false, early = false;
    double last = 0.0;
    ok = fn<fmi3DoStepTYPE>(fmu_, "fmi3DoStep")(instance_, t, h, true, &event, &terminate, &early,
                                                &last) == fmi3OK &&
         !terminate;
  }
  if (!ok) fail("DoStep at t = " + std::to_string(t));
}

}  // namespace fjr::fmi
