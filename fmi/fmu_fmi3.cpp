// The FMI 3.0 Co-Simulation interface of fjr's FMU (fmi/fjr/fmi/fmi3_functions.h), around
// FmuModel (fmi/fjr/fmi/fmu_model.hpp). Exported: the common functions, Float64 get/set, the
// co-simulation functions; every other typed get/set returns fmi3Error (all variables are
// Float64), as do FMU state, derivatives, event mode and the other interface types.
#include <cstdint>
#include <exception>
#include <memory>
#include <string>

#include "fjr/fmi/fmi3_functions.h"
#include "fjr/fmi/fmu_model.hpp"

#define FJR_FMI3_EXPORT extern "C" __attribute__((visibility("default")))

namespace {

struct Instance {
  std::string name;
  fmi3InstanceEnvironment env = nullptr;
  fmi3LogMessageCallback logger = nullptr;
  std::unique_ptr<fjr::fmi::FmuModel> model;
};

void log(fmi3LogMessageCallback logger, fmi3InstanceEnvironment env, const std::string& msg) {
  if (logger != nullptr) logger(env, fmi3Error, "logStatusError", msg.c_str());
}

template <class F>
fmi3Status guarded(fmi3Instance i, F f) {
  auto* inst = static_cast<Instance*>(i);
  if (inst == nullptr) return fmi3Error;
  try {
    if (f(*inst->model)) return fmi3OK;
    log(inst->logger, inst->env, inst->name + ": " + inst->model->error());
  } catch (const std::exception& e) {
    log(inst->logger, inst->env, inst->name + ": " + e.what());
  }
  return fmi3Error;
}

fmi3Status unsupported(fmi3Instance i, const char* what) {
  auto* inst = static_cast<Instance*>(i);
  if (inst != nullptr) log(inst->logger, inst->env, inst->name + ": " + what + " is not supported");
  return fmi3Error;
}

}  // namespace

FJR_FMI3_EXPORT const char* fmi3GetVersion(void) {
  return "3.0";
}
FJR_FMI3_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance, fmi3Boolean, size_t,
                                               const fmi3String[]) {
  return fmi3OK;
}

FJR_FMI3_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath, fmi3Boolean,
    fmi3Boolean, fmi3Boolean eventModeUsed, fmi3Boolean, const fmi3ValueReference[], size_t,
    fmi3InstanceEnvironment env, fmi3LogMessageCallback logMessage,
    fmi3IntermediateUpdateCallback) {
  const std::string name = instanceName != nullptr ? instanceName : "";
  try {
    if (eventModeUsed) throw std::runtime_error("event mode is not supported");
    if (resourcePath == nullptr) throw std::runtime_error("no resourcePath");
    auto sv = fjr::fmi::read_start_values(resourcePath);
    if (instantiationToken == nullptr || sv.token != instantiationToken)
      throw std::runtime_error(std::string("instantiationToken ") +
                               (instantiationToken ? instantiationToken : "(null)") +
                               " is not this FMU's " + sv.token);
    auto* inst = new Instance;
    inst->name = name;
    inst->env = env;
    inst->logger = logMessage;
    inst->model = std::make_unique<fjr::fmi::FmuModel>(std::move(sv));
    return inst;
  } catch (const std::exception& e) {
    log(logMessage, env, name + ": " + e.what());
    return nullptr;
  }
}
FJR_FMI3_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String, fmi3String, fmi3String,
                                                          fmi3Boolean, fmi3Boolean,
                                                          fmi3InstanceEnvironment env,
                                                          fmi3LogMessageCallback logMessage) {
  log(logMessage, env, "fjr's FMU is a co-simulation FMU (no model exchange)");
  return nullptr;
}

FJR_FMI3_EXPORT void fmi3FreeInstance(fmi3Instance i) {
  delete static_cast<Instance*>(i);
}

FJR_FMI3_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance i, fmi3Boolean, fmi3Float64,
                                                       fmi3Float64 startTime, fmi3Boolean,
                                                       fmi3Float64) {
  if (startTime != 0.0) return unsupported(i, "a start time other than 0");
  return fmi3OK;
}
FJR_FMI3_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance i) {
  return guarded(i, [](fjr::fmi::FmuModel& m) { return m.exit_initialization(); });
}
FJR_FMI3_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance) {
  return fmi3OK;
}
FJR_FMI3_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance i) {
  return unsupported(i, "fmi3EnterEventMode");
}
FJR_FMI3_EXPORT fmi3Status fmi3Terminate(fmi3Instance) {
  return fmi3OK;
}
FJR_FMI3_EXPORT fmi3Status fmi3Reset(fmi3Instance i) {
  return guarded(i, [](fjr::fmi::FmuModel& m) {
    m.reset();
    return true;
  });
}

FJR_FMI3_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                          fmi3Float64 values[], size_t nValues) {
  if (nValues != nvr) return unsupported(i, "an array variable");
  return guarded(i, [&](fjr::fmi::FmuModel& m) { return m.get(vr, nvr, values); });
}
FJR_FMI3_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance i, const fmi3ValueReference vr[], size_t nvr,
                                          const fmi3Float64 values[], size_t nValues) {
  if (nValues != nvr) return unsupported(i, "an array variable");
  return guarded(i, [&](fjr::fmi::FmuModel& m) { return m.set(vr, nvr, values); });
}

// The typed get/set of the other types: no variable has them.
#define FJR_FMI3_NO_TYPE(T, CT)                                                               \
  FJR_FMI3_EXPORT fmi3Status fmi3Get##T(fmi3Instance i, const fmi3ValueReference[], size_t n, \
                                        CT[], size_t) {                                       \
    return n == 0 ? fmi3OK : unsupported(i, "fmi3Get" #T " (every variable is a Float64)");   \
  }                                                                                           \
  FJR_FMI3_EXPORT fmi3Status fmi3Set##T(fmi3Instance i, const fmi3ValueReference[], size_t n, \
                                        const CT[], size_t) {                                 \
    return n == 0 ? fmi3OK : unsupported(i, "fmi3Set" #T " (every variable is a Float64)");   \
  }
FJR_FMI3_NO_TYPE(Float32, float)
FJR_FMI3_NO_TYPE(Int8, std::int8_t)
FJR_FMI3_NO_TYPE(UInt8, std::uint8_t)
FJR_FMI3_NO_TYPE(Int16, std::int16_t)
FJR_FMI3_NO_TYPE(UInt16, std::uint16_t)
FJR_FMI3_NO_TYPE(Int32, std::int32_t)
FJR_FMI3_NO_TYPE(UInt32, std::uint32_t)
FJR_FMI3_NO_TYPE(Int64, std::int64_t)
FJR_FMI3_NO_TYPE(UInt64, std::uint64_t)
FJR_FMI3_NO_TYPE(Boolean, fmi3Boolean)
FJR_FMI3_NO_TYPE(String, fmi3String)
#undef FJR_FMI3_NO_TYPE

FJR_FMI3_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance i, fmi3FMUState*) {
  return unsupported(i, "fmi3GetFMUState");
}
FJR_FMI3_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance i, fmi3FMUState) {
  return unsupported(i, "fmi3SetFMUState");
}
FJR_FMI3_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance i, fmi3FMUState*) {
  return unsupported(i, "fmi3FreeFMUState");
}
FJR_FMI3_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance i, const fmi3ValueReference[],
                                                    size_t, const std::int32_t[], fmi3Float64[],
                                                    size_t) {
  return unsupported(i, "fmi3GetOutputDerivatives");
}

FJR_FMI3_EXPORT fmi3Status fmi3DoStep(fmi3Instance i, fmi3Float64 currentCommunicationPoint,
                                      fmi3Float64 communicationStepSize, fmi3Boolean,
                                      fmi3Boolean* eventHandlingNeeded,
                                      fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
                                      fmi3Float64* lastSuccessfulTime) {
  if (eventHandlingNeeded != nullptr) *eventHandlingNeeded = false;
  if (terminateSimulation != nullptr) *terminateSimulation = false;
  if (earlyReturn != nullptr) *earlyReturn = false;
  const fmi3Status s = guarded(i, [&](fjr::fmi::FmuModel& m) {
    return m.do_step(currentCommunicationPoint, communicationStepSize);
  });
  if (lastSuccessfulTime != nullptr)
    *lastSuccessfulTime = currentCommunicationPoint + (s == fmi3OK ? communicationStepSize : 0.0);
  return s;
}
