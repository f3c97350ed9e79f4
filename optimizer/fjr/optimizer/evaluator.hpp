#pragma once
// Something that runs episodes: in this process, or on lanes of node processes over DDS. The
// optimiser only sees this interface, so both modes run the same optimisation code.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "fjr/core/spec.hpp"
#include "fjr/runtime/runners.hpp"

namespace fjr {

class EpisodeEvaluator {
 public:
  virtual ~EpisodeEvaluator() = default;
  // Runs every episode (each an ensemble: its members are the candidates) and returns their
  // outcomes in order. Independent episodes may run in parallel where several lanes are live.
  // A failed episode (peer lost, timeout) is retried elsewhere by the evaluator; what cannot be
  // run is returned with the failure status on every member.
  virtual std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& episodes) = 0;
  virtual std::string mode() const = 0;  // "in-process" | "distributed"
  virtual int lanes() const { return 1; }
  // Samples the evaluator ignored because they did not come from its lanes, by kind (the
  // distributed evaluator: docs/wire.md, "Who a lane obeys"); empty in-process.
  virtual std::vector<std::pair<std::string, std::uint64_t>> ignored() const { return {}; }
};

// In this process, on `lanes` threads (in-process lanes): the episodes of a batch are handed out
// to the threads in order; each episode's mathematics is the same, so the bits are the same
// whatever the number of threads.
class InProcessEvaluator final : public EpisodeEvaluator {
 public:
  // plant_factory: the plant of every episode (empty: the built-in one; an FMU plant,
  // fmi::fmu_plant_factory: then the episodes run one after the other on this thread, so that
  // an FMU refusing an instance is an InputError of the caller, not of a worker thread).
  explicit InProcessEvaluator(int lanes = 1, PlantFactory plant_factory = {})
      : lanes_(lanes < 1 ? 1 : lanes), factory_(std::move(plant_factory)) {}
  std::vector<EpisodeOutcome> run(const std::vector<EpisodeSpec>& episodes) override {
    std::vector<EpisodeOutcome> out(episodes.size());
    const std::size_t threads = factory_ ? 1 : std::min<std::size_t>(lanes_, episodes.size());
    if (threads <= 1) {
      for (std::size_t i = 0; i < episodes.size(); ++i)
        out[i] = run_in_process(episodes[i], {}, {0}, 1, {}, factory_);
      return out;
    }
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i; (i = next.fetch_add(1)) < episodes.size();)
        out[i] = run_in_process(episodes[i]);
    };
    std::vector<std::thread> pool;
    for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return out;
  }
  std::string mode() const override { return "in-process"; }
  int lanes() const override { return factory_ ? 1 : lanes_; }

 private:
  int lanes_;
  PlantFactory factory_;
};

}  // namespace fjr
