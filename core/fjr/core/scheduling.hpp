#pragma once
// Scheduling of the real-time loop's threads (scenario key `pacing.scheduling`, node flags
// --sched-policy/--sched-priority/--sched-cpu/--lock-memory; docs/realtime.md). No DDS in here.
//
// apply_scheduling() gives the calling thread the requested policy and priority
// (pthread_setschedparam), places it on the requested CPUs (pthread_setaffinity_np) and, once
// per process, locks memory (mlockall(MCL_CURRENT | MCL_FUTURE)) and pre-faults a stack
// reserve. Whatever the kernel refuses (no root or CAP_SYS_NICE, a CPU that does not exist,
// RLIMIT_MEMLOCK) is not silently downgraded: the report says what is in force and carries a
// one-line warning that the node logs and the summary shows.
#include <cstdint>
#include <string>
#include <vector>

namespace fjr {

enum class SchedPolicy : std::uint8_t { other = 0, fifo = 1, rr = 2 };

const char* to_string(SchedPolicy p);

inline constexpr int kMinRtPriority = 1;  // SCHED_FIFO / SCHED_RR on Linux
inline constexpr int kMaxRtPriority = 99;
inline constexpr int kMaxCpuIndex = 1023;  // CPU_SETSIZE - 1
inline constexpr std::size_t kMaxSchedCpus = 64;

struct SchedulingSpec {
  SchedPolicy policy = SchedPolicy::other;
  int priority = 0;       // 1..99 for fifo / rr, 0 for other
  std::vector<int> cpus;  // affinity of the paced thread(s); empty: unchanged
  bool lock_memory = false;
  bool requested() const { return policy != SchedPolicy::other || !cpus.empty() || lock_memory; }
  bool operator==(const SchedulingSpec&) const = default;
};

// "" or what is wrong with the request (for InputError / the command line).
std::string scheduling_problem(const SchedulingSpec& s);

// What was in force on a thread after apply_scheduling (summary.json timing.scheduling).
struct SchedulingReport {
  bool requested = false;
  SchedPolicy policy_requested = SchedPolicy::other;
  int priority_requested = 0;
  SchedPolicy policy = SchedPolicy::other;  // read back from the thread
  int priority = 0;
  std::vector<int> cpus;  // the thread's affinity read back (every CPU allowed, if unrestricted)
  bool lock_requested = false;
  bool memory_locked = false;
  std::string warning;  // "" when everything requested was granted
  bool granted() const { return warning.empty(); }
  bool operator==(const SchedulingReport&) const = default;
};

// The calling thread's policy, priority and affinity now (memory_locked: this process's
// mlockall by apply_scheduling).
SchedulingReport current_scheduling();

// Applies `s` to the calling thread (see above); returns what is in force.
SchedulingReport apply_scheduling(const SchedulingSpec& s);

// Applies `s` (policy, priority, affinity; no memory lock) to the calling thread once per
// thread: for the middleware's receive threads, from within their callbacks. Returns true the
// first time on this thread; `warning` gets what was refused then.
bool apply_scheduling_once_per_thread(const SchedulingSpec& s, std::string* warning);

// A measuring aid (bench/bench_realtime.py): the environment variable FJR_SCHED_PACED_ONLY=1
// leaves the middleware's receive threads alone, so that only the plant's paced thread gets the
// request. Read once.
bool sched_paced_only();

// The calling thread's policy, priority and affinity before apply_scheduling, put back when
// it goes (the in-process runner paces on the caller's thread).
class ScopedScheduling {
 public:
  explicit ScopedScheduling(const SchedulingSpec& s);
  ~ScopedScheduling();
  ScopedScheduling(const ScopedScheduling&) = delete;
  ScopedScheduling& operator=(const ScopedScheduling&) = delete;
  const SchedulingReport& report() const { return report_; }

 private:
  bool active_ = false;
  int policy_ = 0, priority_ = 0;
  std::vector<int> cpus_;
  SchedulingReport report_;
};

}  // namespace fjr
