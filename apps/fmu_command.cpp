#include "fmu_command.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/core/exit_codes.hpp"
#include "fjr/core/input_error.hpp"
#include "fjr/fmi/export.hpp"
#include "fjr/fmi/master.hpp"

namespace fs = std::filesystem;

namespace fjr {

std::pair<CLI::App*, CLI::App*> add_fmu_command(CLI::App& app, FmuArgs& a) {
  auto* fmu = app.add_subcommand("fmu", "FMI 2.0 / 3.0 co-simulation FMUs (docs/fmi.md)");
  fmu->require_subcommand(1);
  auto* ex = fmu->add_subcommand("export", "write the scenario's controller or plant as an FMU");
  ex->add_option("scenario", a.scenario, "scenario YAML file")->required();
  ex->add_option("--role", a.role, "controller | plant")
      ->required()
      ->check(CLI::IsMember({"controller", "plant"}));
  ex->add_option("--fmi", a.fmi, "FMI version: 2 | 3")->check(CLI::IsMember({2, 3}));
  ex->add_option("--out", a.out, "output directory");
  auto* run = fmu->add_subcommand(
      "run", "run a controller FMU against a plant FMU (zoh), or any FMUs with --connect");
  run->add_option("fmus", a.fmus, "controller.fmu plant.fmu, or the FMUs of --connect")
      ->required()
      ->expected(2, 64);
  run->add_option("--connect", a.connect,
                  "NAME.OUTPUT=NAME.INPUT (NAME: the file name without .fmu; repeatable)");
  run->add_option("--step", a.step, "communication step h [s]")->required();
  run->add_option("--stop", a.stop, "stop time T [s] (a whole number of steps)")->required();
  run->add_option("--trace", a.trace, "CSV file to write");
  return {ex, run};
}

namespace {
// The FMU library beside the program (in the build tree) or installed (lib/fjr/fmu of the prefix).
std::string fmu_library() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  for (const fs::path& p : {self / "fmu" / "libfjr_fmu.so",
                            self.parent_path() / "lib" / "fjr" / "fmu" / "libfjr_fmu.so"})
    if (fs::is_regular_file(p, ec)) return p.string();
  throw std::runtime_error("the FMU library libfjr_fmu.so is neither in " +
                           (self / "fmu").string() + " nor in ../lib/fjr/fmu");
}
// --connect: the general master (fmi/fjr/fmi/master.hpp); the FMUs are named by their file
// names without .fmu, which must differ. The trace: k, t, every Float64 output "NAME.VAR".
int run_connected(const FmuArgs& a, const std::vector<std::unique_ptr<fmi::Fmu>>& fmus,
                  std::int64_t h_ns, std::int64_t steps, std::ofstream& out) {
  std::vector<std::string> names;
  std::vector<const fmi::Fmu*> ptrs;
  for (std::size_t i = 0; i < fmus.size(); ++i) {
    const std::string name = fs::path(a.fmus[i]).stem().string();
    for (const std::string& n : names)
      if (n == name)
        throw InputError("command line", "FMU",
                         "FMUs with different file names (--connect names them)", name + " twice");
    names.push_back(name);
    ptrs.push_back(fmus[i].get());
  }
  std::vector<fmi::Connection> conns;
  try {
    for (const std::string& c : a.connect) conns.push_back(fmi::parse_connection(c, names));
  } catch (const fmi::ConnectionError& e) {
    throw InputError("command line", "--connect", "FMU.OUTPUT=FMU.INPUT of the FMUs given",
                     e.what());
  }
  std::vector<std::string> columns;
  std::string line;
  char num[40];
  try {
    fmi::run_connected(ptrs, names, conns, h_ns, steps, columns,
                       [&](std::int64_t k, const std::vector<double>& v) {
                         if (k == 0) {
                           out << "k,t";
                           for (const auto& c : columns) out << "," << c;
                           out << "\n";
                         }
                         std::snprintf(num, sizeof num, "%lld,%.17g", static_cast<long long>(k),
                                       static_cast<double>(k * h_ns) * 1e-9);
                         line = num;
                         for (double x : v) {
                           std::snprintf(num, sizeof num, ",%.17g", x);
                           line += num;
                         }
                         out << line << "\n";
                       });
  } catch (const fmi::ConnectionError& e) {
    throw InputError("command line", "--connect", "FMU.OUTPUT=FMU.INPUT of the FMUs given",
                     e.what());
  } catch (const fmi::FmuError& e) {
    std::cerr << "fjr: fmu run: " << e.what() << "\n";
    return exit_code::diverged;
  }
  std::cout << a.trace << "\n";
  return exit_code::ok;
}

}  // namespace

int cmd_fmu_export(const FmuArgs& a) {
  const Scenario s = load_scenario(a.scenario, Use::run);
  if (const std::string why = fmi::export_problem(s.episode); !why.empty())
    throw InputError(a.scenario, "fmu export", "a scenario an FMU can hold", why);
  fmi::ExportRequest r;
  r.spec = s.episode;
  r.name = s.name;
  r.role = a.role == "plant" ? fmi::FmuRole::plant : fmi::FmuRole::controller;
  r.fmi_version = a.fmi;
  r.out_dir = a.out;
  r.binary = fmu_library();
  std::cout << fmi::export_fmu(r) << "\n";
  return exit_code::ok;
}

int cmd_fmu_run(const FmuArgs& a) {
  const std::int64_t h_ns = std::llround(a.step * 1e9);
  const std::int64_t T_ns = std::llround(a.stop * 1e9);
  if (!(a.step > 0.0) || h_ns <= 0)
    throw InputError("command line", "--step", "a positive step of at least 1 ns",
                     std::to_string(a.step));
  if (!(a.stop > 0.0) || T_ns % h_ns != 0)
    throw InputError("command line", "--stop", "a positive whole number of steps",
                     std::to_string(a.stop));
  if (a.connect.empty() && a.fmus.size() != 2)
    throw InputError("command line", "FMU",
                     "two FMUs (controller, plant) without --connect, any number with it",
                     std::to_string(a.fmus.size()) + " FMUs");
  std::vector<std::unique_ptr<fmi::Fmu>> fmus;
  try {
    for (const std::string& f : a.fmus) fmus.push_back(std::make_unique<fmi::Fmu>(f));
  } catch (const fmi::FmuError& e) {
    throw InputError("command line", "FMU", "a co-simulation FMU (FMI 2.0 or 3.0)", e.what());
  }
  std::error_code ec;
  if (fs::path(a.trace).has_parent_path())
    fs::create_directories(fs::path(a.trace).parent_path(), ec);
  std::ofstream out(a.trace);
  if (!out) throw InputError("command line", "--trace", "a writable file", a.trace);
  if (!a.connect.empty()) return run_connected(a, fmus, h_ns, T_ns / h_ns, out);
  const fmi::Fmu *c = fmus[0].get(), *p = fmus[1].get();
  out << "k,t,x1,x2,x3,x4,u,u_ss,e1,e2,e3,e4\n";
  char line[512];
  try {
    fmi::run_pair(*c, *p, h_ns, T_ns / h_ns, [&](const fmi::PairStep& s) {
      std::snprintf(line, sizeof line,
                    "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                    static_cast<long long>(s.k), static_cast<double>(s.k * h_ns) * 1e-9, s.x[0],
                    s.x[1], s.x[2], s.x[3], s.u, s.u_ss, s.e[0], s.e[1], s.e[2], s.e[3]);
      out << line;
    });
  } catch (const fmi::FmuError& e) {
    std::cerr << "fjr: fmu run: " << e.what() << "\n";
    return exit_code::diverged;
  }
  std::cout << a.trace << "\n";
  return exit_code::ok;
}

}  // namespace fjr
