#include "fjr/core/scheduling.hpp"

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace fjr {

namespace {

std::atomic<bool> g_locked{false};

int native_policy(SchedPolicy p) {
  switch (p) {
    case SchedPolicy::fifo:
      return SCHED_FIFO;
    case SchedPolicy::rr:
      return SCHED_RR;
    case SchedPolicy::other:
      break;
  }
  return SCHED_OTHER;
}

SchedPolicy from_native(int p) {
  if (p == SCHED_FIFO) return SchedPolicy::fifo;
  if (p == SCHED_RR) return SchedPolicy::rr;
  return SchedPolicy::other;
}

std::string err_text(int e) {
  return std::string(std::strerror(e));
}

std::vector<int> thread_cpus() {
  std::vector<int> v;
  cpu_set_t set;
  CPU_ZERO(&set);
  if (pthread_getaffinity_np(pthread_self(), sizeof set, &set) != 0) return v;
  for (int c = 0; c < CPU_SETSIZE && v.size() < kMaxSchedCpus; ++c)
    if (CPU_ISSET(c, &set)) v.push_back(c);
  return v;
}

void add(std::string& w, const std::string& s) {
  w += (w.empty() ? "" : "; ") + s;
}

// Policy, priority and affinity of the calling thread; refusals appended to `w`.
void apply_thread(const SchedulingSpec& s, std::string& w) {
  if (!s.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : s.cpus)
      if (c >= 0 && c < CPU_SETSIZE) CPU_SET(c, &set);
    if (const int e = pthread_setaffinity_np(pthread_self(), sizeof set, &set); e != 0) {
      std::string list;
      for (int c : s.cpus) list += (list.empty() ? "" : ",") + std::to_string(c);
      add(w, "cpu [" + list + "] not granted: " + err_text(e) + " (this machine has " +
                 std::to_string(sysconf(_SC_NPROCESSORS_ONLN)) +
                 " CPUs online); the thread keeps its affinity");
    }
  }
  if (s.policy != SchedPolicy::other || s.priority != 0) {
    sched_param sp{};
    sp.sched_priority = s.policy == SchedPolicy::other ? 0 : s.priority;
    if (const int e = pthread_setschedparam(pthread_self(), native_policy(s.policy), &sp); e != 0) {
      add(w, std::string("policy ") + to_string(s.policy) + " priority " +
                 std::to_string(s.priority) + " not granted: " + err_text(e) +
                 (e == EPERM ? " (needs root or CAP_SYS_NICE, or RLIMIT_RTPRIO)" : "") +
                 "; the thread runs under its old policy");
    }
  }
}

void lock_memory(std::string& w, bool& locked) {
  if (g_locked.load()) {
    locked = true;
    return;
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    add(w, "lock_memory not granted: mlockall: " + err_text(errno) +
               " (needs CAP_IPC_LOCK or a large enough RLIMIT_MEMLOCK); memory may page");
    locked = false;
    return;
  }
  // Keep freed heap in the process (no trimming, no mmap'ed chunks given back and faulted
  // again), then pre-fault a stack reserve of the calling thread.
  mallopt(M_TRIM_THRESHOLD, -1);
  mallopt(M_MMAP_MAX, 0);
  constexpr std::size_t kStackReserve = 256 * 1024;
  unsigned char stack[kStackReserve];
  for (std::size_t i = 0; i < kStackReserve; i += 4096) stack[i] = 0;
  asm volatile("" : : "r"(stack) : "memory");  // the writes happen
  g_locked = true;
  locked = true;
}

}  // namespace

const char* to_string(SchedPolicy p) {
  switch (p) {
    case SchedPolicy::fifo:
      return "fifo";
    case SchedPolicy::rr:
      return "rr";
    case SchedPolicy::other:
      break;
  }
  return "other";
}

std::string scheduling_problem(const SchedulingSpec& s) {
  if (s.policy == SchedPolicy::other && s.priority != 0)
    return "priority: 0 with policy other (got " + std::to_string(s.priority) + ")";
  if (s.policy != SchedPolicy::other &&
      (s.priority < kMinRtPriority || s.priority > kMaxRtPriority))
    return "priority: an integer in [1, 99] with policy " + std::string(to_string(s.policy)) +
           " (got " + std::to_string(s.priority) + ")";
  if (s.cpus.size() > kMaxSchedCpus) return "cpu: at most 64 CPU indices";
  for (int c : s.cpus)
    if (c < 0 || c > kMaxCpuIndex)
      return "cpu: CPU indices in [0, 1023] (got " + std::to_string(c) + ")";
  return "";
}

bool sched_paced_only() {
  static const bool v = [] {
    const char* e = std::getenv("FJR_SCHED_PACED_ONLY");
    return e != nullptr && std::string(e) == "1";
  }();
  return v;
}

SchedulingReport current_scheduling() {
  SchedulingReport r;
  int pol = SCHED_OTHER;
  sched_param sp{};
  if (pthread_getschedparam(pthread_self(), &pol, &sp) == 0) {
    r.policy = from_native(pol);
    r.priority = sp.sched_priority;
  }
  r.cpus = thread_cpus();
  r.memory_locked = g_locked.load();
  return r;
}

SchedulingReport apply_scheduling(const SchedulingSpec& s) {
  std::string w;
  bool locked = false;
  if (s.requested()) {
    apply_thread(s, w);
    // 1 ns timer slack instead of the default 50 us for this thread's absolute sleeps (the
    // kernel ignores the slack of SCHED_FIFO / SCHED_RR threads anyway).
    prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  }
  if (s.lock_memory) lock_memory(w, locked);
  SchedulingReport r = current_scheduling();
  r.requested = s.requested();
  r.policy_requested = s.policy;
  r.priority_requested = s.priority;
  r.lock_requested = s.lock_memory;
  r.memory_locked = locked || g_locked.load();
  r.warning = w;
  return r;
}

bool apply_scheduling_once_per_thread(const SchedulingSpec& s, std::string* warning) {
  thread_local bool done = false;
  if (done) return false;
  done = true;
  std::string w;
  if (s.requested()) apply_thread(s, w);
  if (warning) *warning = w;
  return true;
}

ScopedScheduling::ScopedScheduling(const SchedulingSpec& s) {
  if (!s.requested()) {
    report_ = current_scheduling();
    return;
  }
  sched_param sp{};
  if (pthread_getschedparam(pthread_self(), &policy_, &sp) == 0) priority_ = sp.sched_priority;
  cpus_ = thread_cpus();
  active_ = true;
  report_ = apply_scheduling(s);
}

ScopedScheduling::~ScopedScheduling() {
  if (!active_) return;
  sched_param sp{};
  sp.sched_priority = priority_;
  pthread_setschedparam(pthread_self(), policy_, &sp);
  if (!cpus_.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int c : cpus_) CPU_SET(c, &set);
    pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  }
}

}  // namespace fjr
