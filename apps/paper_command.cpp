#include "paper_command.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <vector>

#include "fjr/config/scenario.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/stop.hpp"

extern char** environ;

namespace fjr {
namespace fs = std::filesystem;

namespace {
fs::path self_exe() {
  std::error_code ec;
  return fs::read_symlink("/proc/self/exe", ec);
}
}  // namespace

// share/fjr/<installed> beside the binary, else the source tree's <source>.
fs::path find_data(const std::string& installed, const std::string& source) {
  std::error_code ec;
  for (const fs::path& p :
       {self_exe().parent_path() / "../share/fjr" / installed, fs::path(FJR_SOURCE_ROOT) / source})
    if (fs::exists(p, ec)) return fs::weakly_canonical(p, ec);
  return {};
}

namespace {

struct PaperCase {
  const char* name;               // folder under DIR
  const char* what;               // progress text
  std::vector<std::string> args;  // fjr arguments; "{S}" = scenarios folder, "{D}" = case folder
};

// Runs argv[0] with argv (no shell), stdout and stderr into `log`; returns the exit code (128 +
// the signal when a stop signal ended it; internal_error when it could not start or crashed).
int run_logged(const std::vector<std::string>& argv, const fs::path& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  std::vector<char*> av;
  for (const auto& s : argv) av.push_back(const_cast<char*>(s.c_str()));
  av.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, av[0], &fa, nullptr, av.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) return exit_code::internal_error;
  int st = 0;
  while (waitpid(pid, &st, 0) < 0)
    if (errno != EINTR) return exit_code::internal_error;
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st) && signal_of_stopped_exit(128 + WTERMSIG(st)) != 0)
    return exit_code::interrupted_by(WTERMSIG(st));
  return exit_code::internal_error;
}

}  // namespace

CLI::App* add_paper_command(CLI::App& app, PaperArgs& a) {
  auto* c = app.add_subcommand(
      "paper", "reproduce the paper: run its cases and write DIR/report.md and report.html");
  c->add_option("--out", a.out, "output directory");
  c->add_option("--scenarios", a.scenarios, "folder with paper_r10.yaml, paper_r0.1.yaml, ...");
  c->add_option("--domain", a.domain, "DDS domain id of the distributed case");
  c->add_flag("--no-distributed{false}", a.distributed, "skip the case over DDS");
  return c;
}

int cmd_paper(const PaperArgs& a) {
  std::error_code ec;
  const fs::path sdir =
      a.scenarios.empty() ? find_data("scenarios", "scenarios") : fs::path(a.scenarios);
  for (const char* f : {"paper_r10.yaml", "paper_r0.1.yaml", "paper_r10_noise.yaml"})
    if (sdir.empty() || !fs::exists(sdir / f, ec))
      throw InputError("command line", "--scenarios", std::string("a folder with ") + f,
                       sdir.empty() ? "(none found)" : sdir.string());
  const fs::path report = find_data("paper_report.py", "scripts/paper_report.py");
  if (report.empty())
    throw InputError("fjr paper: scripts/paper_report.py not found (installed: share/fjr/)");
  fs::create_directories(a.out, ec);
  if (ec || !fs::is_directory(a.out))
    throw InputError("command line", "--out", "a directory that can be created", a.out);

  const std::string S = sdir.string();
  std::vector<PaperCase> cases = {
      {"r10_continuous",
       "R = 10, continuous (Figs. 2-7)",
       {"run", S + "/paper_r10.yaml", "--continuous"}},
      {"r01_continuous",
       "R = 0.1, continuous (Figs. 8-9)",
       {"run", S + "/paper_r0.1.yaml", "--continuous"}},
      {"noise_continuous",
       "R = 10 under motor-torque noise, continuous (Figs. 10-11)",
       {"run", S + "/paper_r10_noise.yaml", "--continuous"}},
      {"r10_in_process",
       "R = 10, sampled loop in one process",
       {"run", S + "/paper_r10.yaml", "--in-process"}},
  };
  if (a.distributed) {
    PaperCase d{"r10_distributed",
                "R = 10, sampled loop over Fast DDS (3 processes)",
                {"run", S + "/paper_r10.yaml"}};
    if (a.domain) d.args.insert(d.args.end(), {"--domain", std::to_string(*a.domain)});
    cases.push_back(d);
  }
  cases.push_back({"r10_optimum",
                   "R = 10, optimum from the paper's gains (in process)",
                   {"optimize", S + "/paper_r10.yaml", "--in-process"}});
  cases.push_back({"r01_optimum",
                   "R = 0.1, optimum from the paper's gains (in process)",
                   {"optimize", S + "/paper_r0.1.yaml", "--in-process"}});

  const std::string exe = self_exe().string();
  int first_failure = 0;
  const auto t_all = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const PaperCase& c = cases[i];
    const fs::path dir = fs::path(a.out) / c.name;
    fs::create_directories(dir, ec);
    std::vector<std::string> argv{exe};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    argv.insert(argv.end(), {"--out", dir.string(), "--no-plot"});
    std::cerr << "fjr paper: [" << i + 1 << "/" << cases.size() << "] " << c.what << " ..."
              << std::flush;
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = run_logged(argv, dir / "log.txt");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.1f s", s);
    std::cerr << buf
              << (rc == 0 ? ""
                          : ", FAILED with exit code " + std::to_string(rc) + " (see " +
                                (dir / "log.txt").string() + ")")
              << "\n";
    if (rc != 0 && first_failure == 0) first_failure = rc;
  }
  std::cerr << "fjr paper: writing the report ..." << std::flush;
  const int rc =
      run_logged({"python3", report.string(), "--", a.out}, fs::path(a.out) / "report_log.txt");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
  char buf[64];
  std::snprintf(buf, sizeof buf, " done in %.1f s total", s);
  std::cerr << (rc == 0 ? std::string(buf) : " FAILED (see report_log.txt)") << "\n";
  if (rc == 0)
    std::cout << (fs::path(a.out) / "report.md").string() << "\n"
              << (fs::path(a.out) / "report.html").string() << "\n";
  if (first_failure != 0) return first_failure;
  return rc == 0 ? exit_code::ok : exit_code::internal_error;
}

}  // namespace fjr
