// bench_network: the lock-step step time with the plant on another host (a network namespace
// joined by a veth, tests/support/netns.hpp) against all three nodes on the workstation's
// loopback, in the same run, for B = 1 and B = 9 members, and over the veth with 5 % of the UDP
// datagrams dropped both ways (nft). UDP only everywhere (the namespaces share /dev/shm).
// Prints the median over --repeat runs of each run's step time median and p99 (from
// summary.json's transport section) and the ratios to the loopback baseline.
//   bench_network [--repeat 3] [--domain 95]
// Needs root (network namespaces); prints why and exits 0 when they are not permitted.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "../../tests/support/netns.hpp"

namespace fs = std::filesystem;
using fjr::testing::NetHosts;
using fjr::testing::NsProc;

namespace {

const std::string kFjr = std::string(FJR_BINARY_ROOT) + "/apps/fjr";
const std::string kPlant = std::string(FJR_BINARY_ROOT) + "/apps/fjr-plant";

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Figures {
  std::vector<double> median_us, p99_us;
  int failed = 0;
};

}  // namespace

int main(int argc, char** argv) {
  int repeat = 3, domain = 95;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
    if (a == "--domain") domain = std::atoi(argv[i + 1]);
  }
  NetHosts h;
  if (!h.ok()) {
    std::printf("bench_network: skipped: %s\n", h.skip_reason().c_str());
    return 0;
  }
  const fs::path dir = fs::temp_directory_path() / ("fjr-bench-net-" + h.tag());
  fs::create_directories(dir);
  auto scenario = [&](const std::string& src, const std::string& name) {
    std::string y = slurp(std::string(FJR_SOURCE_ROOT) + "/scenarios/" + src);
    y += "dds: {domain: " + std::to_string(domain) +
         ", transport: udp, ready_timeout: 30, step_timeout: 10}\n";
    const std::string p = (dir / name).string();
    std::ofstream(p) << y;
    return p;
  };
  const std::string s1 = scenario("paper_r10.yaml", "b1.yaml");
  const std::string s9 = scenario("ensemble9.yaml", "b9.yaml");

  NsProc& plant = h.start(h.robot(), "robot",
                          {kPlant, "--lane", "0", "--domain", std::to_string(domain), "--transport",
                           "udp", "--interface", h.robot_ip()},
                          (dir / "plant.log").string());
  int n = 0;
  auto one = [&](const std::string& scn, bool remote, Figures& f) {
    const std::string out = (dir / ("run" + std::to_string(n++))).string();
    std::vector<std::string> a = {kFjr, "run", scn, "--no-plot", "--out", out};
    if (remote) a.insert(a.end(), {"--external", "plant", "--interface", h.ws_ip()});
    NsProc& r = h.start(h.ws(), "workstation", a, out + ".log");
    if (!r.wait(300) || r.exit_code() != 0) {
      ++f.failed;
      std::printf("run failed: %s\n", r.output().c_str());
      return;
    }
    const auto j = nlohmann::json::parse(slurp(fs::path(out) / "summary.json"));
    const auto& st = j["transport"]["lanes"][0]["step_time_us"];
    f.median_us.push_back(st["median"].get<double>());
    f.p99_us.push_back(st["p99"].get<double>());
  };
  Figures lo1, lo9, veth1, veth9, loss1;
  for (int r = 0; r < repeat; ++r) {  // interleaved, so that load changes hit every case alike
    one(s1, false, lo1);
    one(s1, true, veth1);
    one(s9, false, lo9);
    one(s9, true, veth9);
  }
  if (!h.add_loss(h.ws(), 5) || !h.add_loss(h.robot(), 5)) {
    std::printf("bench_network: cannot add the nft loss rules\n");
  } else {
    for (int r = 0; r < repeat; ++r) one(s1, true, loss1);
  }
  plant.signal(SIGTERM);
  plant.wait(5);
  const double base1 = median(lo1.median_us), base9 = median(lo9.median_us);
  std::printf(
      "\nbench_network: step time per step, median over %d runs of each run's median "
      "/ p99 (µs), UDP only\n",
      repeat);
  std::printf("%-44s %10s %10s %12s\n", "case", "median", "p99", "vs loopback");
  auto row = [&](const char* name, const Figures& f, double base) {
    std::printf("%-44s %10.1f %10.1f %12.2f%s\n", name, median(f.median_us), median(f.p99_us),
                base > 0 ? median(f.median_us) / base : 0.0,
                f.failed ? "  (some runs failed)" : "");
  };
  row("B = 1, all nodes on loopback", lo1, base1);
  row("B = 1, plant over the veth", veth1, base1);
  row("B = 1, plant over the veth, 5 % loss both ways", loss1, base1);
  row("B = 9, all nodes on loopback", lo9, base9);
  row("B = 9, plant over the veth", veth9, base9);
  std::error_code ec;
  fs::remove_all(dir, ec);
  return 0;
}
