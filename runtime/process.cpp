#include "fjr/runtime/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

extern char** environ;

namespace fjr {

namespace {

constexpr std::size_t kTailBytes = 2048;

std::string last_line(const std::string& text) {
  std::size_t end = text.find_last_not_of("\n\r \t");
  if (end == std::string::npos) return {};
  const std::size_t begin = text.rfind('\n', end);
  return text.substr(begin == std::string::npos ? 0 : begin + 1,
                     end + 1 - (begin == std::string::npos ? 0 : begin + 1));
}

}  // namespace

bool ProgramResult::ok() const {
  return started && !timed_out && WIFEXITED(wait_status) && WEXITSTATUS(wait_status) == 0;
}

std::string ProgramResult::describe() const {
  if (!started) return "could not start: " + error;
  std::string what;
  if (timed_out)
    what = "timed out";
  else if (WIFSIGNALED(wait_status))
    what = "was killed by signal " + std::to_string(WTERMSIG(wait_status));
  else
    what = "exited with code " + std::to_string(WEXITSTATUS(wait_status));
  const std::string line = last_line(stderr_tail);
  return line.empty() ? what : what + ": " + line;
}

ProgramResult run_program(const std::vector<std::string>& args, double timeout_s) {
  ProgramResult r;
  if (args.empty()) {
    r.error = "empty argument vector";
    return r;
  }
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);

  int err_pipe[2];
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    r.error = std::string("pipe: ") + std::strerror(errno);
    return r;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], 2);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = -1;
  const int rc = posix_spawnp(&pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  close(err_pipe[1]);
  if (rc != 0) {
    close(err_pipe[0]);
    r.error = args[0] + ": " + std::strerror(rc);
    return r;
  }
  r.started = true;

  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration<double>(timeout_s);
  bool open = true;
  while (open) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
    if (left <= 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    pollfd p{err_pipe[0], POLLIN, 0};
    const int n = poll(&p, 1, static_cast<int>(left));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) continue;
    char buf[1024];
    const ssize_t got = read(err_pipe[0], buf, sizeof buf);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) {
      open = false;
      break;
    }
    r.stderr_tail.append(buf, static_cast<std::size_t>(got));
    if (r.stderr_tail.size() > 2 * kTailBytes)
      r.stderr_tail.erase(0, r.stderr_tail.size() - kTailBytes);
  }
  close(err_pipe[0]);
  // stderr closed: the program is ending (or was killed); reap it within the time limit.
  while (waitpid(pid, &r.wait_status, WNOHANG) == 0) {
    if (!r.timed_out && Clock::now() > deadline) {
      r.timed_out = true;
      kill(pid, SIGKILL);
    }
    usleep(2000);
  }
  if (r.stderr_tail.size() > kTailBytes) r.stderr_tail.erase(0, r.stderr_tail.size() - kTailBytes);
  return r;
}

}  // namespace fjr
