// The FMI 2.0 Co-Simulation interface of fjr's FMU (fmi/fjr/fmi/fmi2_functions.h), around
// FmuModel (fmi/fjr/fmi/fmu_model.hpp). Every standard function of a co-simulation FMU is
// exported; those fjr does not implement (FMU state, directional derivatives, input
// derivatives, asynchronous steps) return fmi2Error with a log message.
#include <exception>
#include <memory>
#include <string>

#include "fjr/fmi/fmi2_functions.h"
#include "fjr/fmi/fmu_model.hpp"

#define FJR_FMI2_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

struct Component {
  std::string name;
  fmi2CallbackFunctions cb{};
  std::unique_ptr<fjr::fmi::FmuModel> model;
};

void log(const fmi2CallbackFunctions* cb, const char* instance, fmi2Status s,
         const std::string& msg) {
  if (cb != nullptr && cb->logger != nullptr)
    cb->logger(cb->componentEnvironment, instance, s, s == fmi2OK ? "logAll" : "logStatusError",
               "%s", msg.c_str());
}

fmi2Status status(Component* c, bool ok) {
  if (ok) return fmi2OK;
  log(&c->cb, c->name.c_str(), fmi2Error, c->model->error());
  return fmi2Error;
}

// f() of the model, with no C++ exception crossing the C interface.
template <class F>
fmi2Status guarded(fmi2Component c, F f) {
  auto* comp = static_cast<Component*>(c);
  if (comp == nullptr) return fmi2Error;
  try {
    return status(comp, f(*comp->model));
  } catch (const std::exception& e) {
    log(&comp->cb, comp->name.c_str(), fmi2Error, e.what());
    return fmi2Error;
  }
}

fmi2Status unsupported(fmi2Component c, const char* what) {
  auto* comp = static_cast<Component*>(c);
  if (comp != nullptr)
    log(&comp->cb, comp->name.c_str(), fmi2Error, std::string(what) + " is not supported");
  return fmi2Error;
}

}  // namespace

FJR_FMI2_EXPORT const char* fmi2GetTypesPlatform(void) {
  return "default";
}
FJR_FMI2_EXPORT const char* fmi2GetVersion(void) {
  return "2.0";
}
FJR_FMI2_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component, fmi2Boolean, size_t,
                                               const fmi2String[]) {
  return fmi2OK;
}

FJR_FMI2_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                              fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                              const fmi2CallbackFunctions* functions, fmi2Boolean,
                                              fmi2Boolean) {
  const char* name = instanceName != nullptr ? instanceName : "";
  if (fmuType != fmi2CoSimulation) {
    log(functions, name, fmi2Error, "fjr's FMU is a co-simulation FMU (no model exchange)");
    return nullptr;
  }
  try {
    if (fmuResourceLocation == nullptr) throw std::runtime_error("no fmuResourceLocation");
    auto sv = fjr::fmi::read_start_values(fjr::fmi::path_of_file_uri(fmuResourceLocation));
    if (fmuGUID == nullptr || sv.token != fmuGUID)
      throw std::runtime_error(std::string("GUID ") + (fmuGUID ? fmuGUID : "(null)") +
                               " is not this FMU's " + sv.token);
    auto* c = new Component;
    c->name = name;
    if (functions != nullptr) c->cb = *functions;
    c->model = std::make_unique<fjr::fmi::FmuModel>(std::move(sv));
    return c;
  } catch (const std::exception& e) {
    log(functions, name, fmi2Error, e.what());
    return nullptr;
  }
}

FJR_FMI2_EXPORT void fmi2FreeInstance(fmi2Component c) {
  delete static_cast<Component*>(c);
}

FJR_FMI2_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean, fmi2Real,
                                               fmi2Real startTime, fmi2Boolean, fmi2Real) {
  if (startTime != 0.0) return unsupported(c, "a start time other than 0");
  return fmi2OK;
}
FJR_FMI2_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component) {
  return fmi2OK;
}
FJR_FMI2_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
  return guarded(c, [](fjr::fmi::FmuModel& m) { return m.exit_initialization(); });
}
FJR_FMI2_EXPORT fmi2Status fmi2Terminate(fmi2Component) {
  return fmi2OK;
}
FJR_FMI2_EXPORT fmi2Status fmi2Reset(fmi2Component c) {
  static_cast<Component*>(c)->model->reset();
  return fmi2OK;
}

FJR_FMI2_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       fmi2Real value[]) {
  return guarded(c, [&](fjr::fmi::FmuModel& m) { return m.get(vr, nvr, value); });
}
FJR_FMI2_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                       const fmi2Real value[]) {
  return guarded(c, [&](fjr::fmi::FmuModel& m) { return m.set(vr, nvr, value); });
}
FJR_FMI2_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference[], size_t n,
                                          fmi2Integer[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetInteger (every variable is a Real)");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference[], size_t n,
                                          fmi2Boolean[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetBoolean (every variable is a Real)");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference[], size_t n,
                                         fmi2String[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2GetString (every variable is a Real)");
}
FJR_FMI2_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference[], size_t n,
                                          const fmi2Integer[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetInteger (every variable is a Real)");
}
FJR_FMI2_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference[], size_t n,
                                          const fmi2Boolean[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetBoolean (every variable is a Real)");
}
FJR_FMI2_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference[], size_t n,
                                         const fmi2String[]) {
  return n == 0 ? fmi2OK : unsupported(c, "fmi2SetString (every variable is a Real)");
}

FJR_FMI2_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2GetFMUstate");
}
FJR_FMI2_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate) {
  return unsupported(c, "fmi2SetFMUstate");
}
FJR_FMI2_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate*) {
  return unsupported(c, "fmi2FreeFMUstate");
}
FJR_FMI2_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate, size_t*) {
  return unsupported(c, "fmi2SerializedFMUstateSize");
}
FJR_FMI2_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate, fmi2Byte[],
                                                 size_t) {
  return unsupported(c, "fmi2SerializeFMUstate");
}
FJR_FMI2_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte[], size_t,
                                                   fmi2FMUstate*) {
  return unsupported(c, "fmi2DeSerializeFMUstate");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference[],
                                                        size_t, const fmi2ValueReference[], size_t,
                                                        const fmi2Real[], fmi2Real[]) {
  return unsupported(c, "fmi2GetDirectionalDerivative");
}

FJR_FMI2_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference[],
                                                       size_t, const fmi2Integer[],
                                                       const fmi2Real[]) {
  return unsupported(c, "fmi2SetRealInputDerivatives (zero-order hold only)");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference[],
                                                        size_t, const fmi2Integer[], fmi2Real[]) {
  return unsupported(c, "fmi2GetRealOutputDerivatives");
}
FJR_FMI2_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                      fmi2Real communicationStepSize, fmi2Boolean) {
  return guarded(c, [&](fjr::fmi::FmuModel& m) {
    return m.do_step(currentCommunicationPoint, communicationStepSize);
  });
}
FJR_FMI2_EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
  return unsupported(c, "fmi2CancelStep (steps are synchronous)");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind, fmi2Status*) {
  return unsupported(c, "fmi2GetStatus");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind, fmi2Real*) {
  return unsupported(c, "fmi2GetRealStatus");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind,
                                                fmi2Integer*) {
  return unsupported(c, "fmi2GetIntegerStatus");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind,
                                                fmi2Boolean*) {
  return unsupported(c, "fmi2GetBooleanStatus");
}
FJR_FMI2_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind, fmi2String*) {
  return unsupported(c, "fmi2GetStringStatus");
}
