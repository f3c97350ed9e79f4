#pragma once
// The two single-process modes: continuous (the law inside CVODE) and in-process sampled
// (the lock-step loop of the three roles without DDS). The distributed mode runs the same
// roles in separate processes.
#include <optional>
#include <string>
#include <vector>

#include "fjr/core/spec.hpp"
#include "fjr/core/trace_row.hpp"
#include "fjr/plant/cvode_solver.hpp"
#include "fjr/plant/plant_stepper.hpp"

namespace fjr {

struct EpisodeOutcome {
  std::vector<MemberResult> members;
  double wall_s = 0.0;
  long integrator_steps = 0;            // continuous mode: CVODE steps
  std::optional<TimingSummary> timing;  // real-time pacing: the plant's statistics
};

// An episode that produced no result: every one of its B members gets `status` and `reason`
// and no metrics (NaN), as the result contract wants for a failed run.
EpisodeOutcome failed_outcome(std::size_t B, Status status, const std::string& reason);

// Sampled-data loop in one process: reference -> controller -> plant, step by step. With
// spec.pacing.mode realtime the same loop is paced by run_realtime_loop (pacing.hpp), the
// controller answering inside wait_command; `hold_steps` (sorted; a test hook) are steps at
// which the plant applies the previous command as after a missed deadline (also lock-step).
// `plant_factory` makes the plant (empty: the built-in PlantRole; fmi::fmu_plant_factory: an FMU).
EpisodeOutcome run_in_process(const EpisodeSpec& spec, const TraceSink& sink = {},
                              const std::vector<std::uint32_t>& trace_members = {0},
                              int trace_every = 1, const std::vector<std::int64_t>& hold_steps = {},
                              const PlantFactory& plant_factory = {});

// The paper's mathematics: x' = f(x, u(t,x)) with the law evaluated inside the right-hand
// side, J integrated as two extra states. Output (trace, tube times) every spec.h.
EpisodeOutcome run_continuous(const EpisodeSpec& spec, const CvodeOptions& opt = {},
                              const TraceSink& sink = {},
                              const std::vector<std::uint32_t>& trace_members = {0},
                              int trace_every = 1);

}  // namespace fjr
