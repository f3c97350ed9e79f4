#pragma once
// Test hosts made of network namespaces: a "workstation" namespace joined to one or more
// "robot" namespaces by veth pairs with addresses in 10.77.0.0/24 that the test owns. Names
// carry the test's pid and a counter, so tests run in parallel; everything (processes,
// namespaces, veths) is removed in the destructor, also when an assertion fails. Processes
// started in a namespace also get their own UTS namespace with the host's name (so lane status
// names "robot" / "workstation"), PR_SET_PDEATHSIG (SIGKILL) and a log file.
#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fjr::testing {

inline int sh(const std::string& cmd) {
  return std::system((cmd + " >/dev/null 2>&1").c_str());
}
inline std::string sh_out(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen((cmd + " 2>&1").c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  return out;
}

// A process started in a namespace; killed (SIGKILL) and reaped by the destructor if running.
struct NsProc {
  pid_t pid = -1;
  std::string log;  // file with its stdout and stderr
  int status = 0;
  bool reaped = false;
  // Waits up to `seconds`; true when it has exited (status set).
  bool wait(double seconds) {
    if (reaped) return true;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    for (;;) {
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) return reaped = true;
      if (r < 0) return reaped = true;
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  int exit_code() const { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }
  void signal(int sig) const {
    if (pid > 0 && !reaped) ::kill(pid, sig);
  }
  std::string output() const {
    std::ifstream f(log);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  ~NsProc() {
    if (pid > 0 && !reaped) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
  }
};

class NetHosts {
 public:
  // robots: how many robot namespaces, each joined to the workstation by its own veth:
  // robot i has 10.77.0.<4i+1>/30, the workstation's end 10.77.0.<4i+2>/30.
  explicit NetHosts(int robots = 1) {
    static std::atomic<int> counter{0};
    tag_ = std::to_string(::getpid() % 100000) + "x" + std::to_string(counter++);
    ws_ = "fjrws" + tag_;
    if (sh("ip netns add " + ws_) != 0) {
      skip_ = "network namespaces are not permitted here (ip netns add failed; run as root)";
      return;
    }
    made_.push_back(ws_);
    for (int i = 0; i < robots; ++i) {
      const std::string r = "fjrrb" + std::to_string(i) + tag_;
      if (sh("ip netns add " + r) != 0) {
        skip_ = "cannot create a second network namespace";
        return;
      }
      made_.push_back(r);
      robots_.push_back(r);
      const std::string va = "fw" + std::to_string(i) + tag_, vb = "fr" + std::to_string(i) + tag_;
      if (va.size() > 15) {
        skip_ = "interface name too long: " + va;
        return;
      }
      if (sh("ip link add " + va + " netns " + ws_ + " type veth peer name " + vb + " netns " +
             r) != 0) {
        skip_ = "cannot create a veth pair here";
        return;
      }
      ws_if_.push_back(va);
      robot_if_.push_back(vb);
      robot_ip_.push_back("10.77.0." + std::to_string(4 * i + 1));
      ws_ip_.push_back("10.77.0." + std::to_string(4 * i + 2));
      setup_end(r, vb, robot_ip_.back());
      setup_end(ws_, va, ws_ip_.back());
    }
    sh("ip -n " + ws_ + " link set lo up");
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ok_ = true;
  }
  ~NetHosts() {
    procs_.clear();  // SIGKILL and reap first: nothing may hold the namespaces
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) sh("ip netns del " + *it);
  }
  NetHosts(const NetHosts&) = delete;
  NetHosts& operator=(const NetHosts&) = delete;

  bool ok() const { return ok_; }
  const std::string& skip_reason() const { return skip_; }
  const std::string& ws() const { return ws_; }
  const std::string& robot(int i = 0) const { return robots_.at(i); }
  const std::string& robot_ip(int i = 0) const { return robot_ip_.at(i); }
  const std::string& ws_ip(int i = 0) const { return ws_ip_.at(i); }
  const std::string& ws_if(int i = 0) const { return ws_if_.at(i); }
  const std::string& robot_if(int i = 0) const { return robot_if_.at(i); }
  const std::string& tag() const { return tag_; }

  // Interface names in a namespace (for "no other interface exists").
  std::vector<std::string> interfaces(const std::string& ns) const {
    std::vector<std::string> v;
    std::istringstream in(sh_out("ip -n " + ns + " -o link show"));
    for (std::string line; std::getline(in, line);) {
      // "1: lo: <LOOPBACK..." / "2: fw0x@if3: ..."
      const auto a = line.find(": ");
      const auto b = line.find(':', a + 2);
      if (a == std::string::npos || b == std::string::npos) continue;
      std::string name = line.substr(a + 2, b - a - 2);
      if (auto at = name.find('@'); at != std::string::npos) name.resize(at);
      v.push_back(name);
    }
    return v;
  }

  // Drops pct % of the UDP datagrams leaving this namespace through its veth ends (nft).
  bool add_loss(const std::string& ns, int pct) {
    const std::string t = "ip netns exec " + ns + " nft ";
    if (sh(t + "add table inet fjrloss") != 0) return false;
    if (sh(t + "'add chain inet fjrloss out { type filter hook output priority 0 ; }'") != 0)
      return false;
    for (const auto& i : (ns == ws_ ? ws_if_ : robot_if_for(ns)))
      if (sh(t + "add rule inet fjrloss out oifname " + i +
             " meta l4proto udp numgen random mod 100 '<' " + std::to_string(pct) + " drop") != 0)
        return false;
    return true;
  }

  // Starts argv in namespace ns with host name `host`; stdout+stderr to a log file.
  NsProc& start(const std::string& ns, const std::string& host,
                const std::vector<std::string>& argv, const std::string& log) {
    procs_.emplace_back(std::make_unique<NsProc>());
    NsProc& p = *procs_.back();
    p.log = log;
    // Everything the child needs is prepared before fork (no allocation after it).
    const std::string nspath = "/run/netns/" + ns;
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      const int nsfd = ::open(nspath.c_str(), O_RDONLY | O_CLOEXEC);
      if (nsfd < 0 || ::setns(nsfd, CLONE_NEWNET) != 0) ::_exit(125);
      if (::unshare(CLONE_NEWUTS) == 0) ::sethostname(host.c_str(), host.size());
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
      }
      ::execv(a[0], a.data());
      ::_exit(127);
    }
    p.pid = pid;
    return p;
  }

 private:
  void setup_end(const std::string& ns, const std::string& dev, const std::string& ip) {
    const std::string n = "ip -n " + ns + " ";
    sh("ip netns exec " + ns + " sysctl -w net.ipv6.conf.all.disable_ipv6=1");
    sh(n + "addr add " + ip + "/30 dev " + dev);
    sh(n + "link set " + dev + " up");
    sh(n + "link set lo up");
    // Multicast leaves through the veth (a real host has a default route for it).
    sh(n + "route add 224.0.0.0/4 dev " + dev);
  }
  std::vector<std::string> robot_if_for(const std::string& ns) const {
    for (std::size_t i = 0; i < robots_.size(); ++i)
      if (robots_[i] == ns) return {robot_if_[i]};
    return {};
  }

  bool ok_ = false;
  std::string skip_, tag_, ws_;
  std::vector<std::string> made_, robots_, robot_ip_, ws_ip_, ws_if_, robot_if_;
  std::vector<std::unique_ptr<NsProc>> procs_;
};

// Waits until `log` contains `text` (true) or `seconds` pass (false).
inline bool wait_for_text(const NsProc& p, const std::string& text, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (p.output().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

}  // namespace fjr::testing
