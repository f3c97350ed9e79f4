// A fuzz driver for fuzz_scenario.cpp that needs no libFuzzer: it runs LLVMFuzzerTestOneInput
// over a generated corpus, for a bounded number of inputs or seconds, whichever ends first.
//
//   fuzz_scenario_driver [--seeds DIR] [--iterations N] [--seconds S] [--rng-seed R]
//                        [--crash-file PATH] [FILE...]
//
// The corpus: every DIR/*.yaml, a few hand-written tricky inputs, then deterministic mutations
// of them (a fixed PRNG, so a failure reproduces): byte flips, byte insertions, truncations,
// duplicated, deleted and swapped lines, numbers replaced by huge, negative, non-finite and
// malformed values, flow-mapping entries deleted, scalars replaced by other YAML nodes, keys
// inserted, files spliced. Up to four mutations are stacked per input. FILE... are run as they
// are (to reproduce a saved crash). Before each input the driver keeps its bytes; if the target
// aborts or crashes, a signal handler writes them to the crash file (default
// fuzz_scenario_crash.yaml in the working directory) and the process dies with the signal.
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
// A target may bring its own starting inputs (fuzz_wire.cpp: one serialized sample of every
// wire type); they then replace the hand-written YAML ones below.
__attribute__((weak)) std::vector<std::string> fjr_fuzz_seeds();
// And a summary of what became of the inputs, printed at the end.
__attribute__((weak)) std::string fjr_fuzz_report();

namespace {

namespace fs = std::filesystem;

// ---- crash capture (async-signal-safe: a preallocated buffer, open/write/close only)
std::vector<char> g_current;  // the input being run
std::size_t g_current_size = 0;
char g_crash_path[4096] = "fuzz_scenario_crash.yaml";

extern "C" void on_fatal_signal(int sig) {
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0) {
    std::size_t off = 0;
    while (off < g_current_size) {
      const ssize_t n = ::write(fd, g_current.data() + off, g_current_size - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    ::close(fd);
  }
  static const char msg[] = "fuzz driver: the failing input was written to the crash file\n";
  [[maybe_unused]] const ssize_t ignored = ::write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void run_one(const std::string& input) {
  if (g_current.size() < input.size() + 1) g_current.resize(input.size() * 2 + 1);
  std::memcpy(g_current.data(), input.data(), input.size());
  g_current_size = input.size();
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// ---- the corpus

std::vector<std::string> hand_written() {
  std::string deep_list = "x: " + std::string(5000, '[');
  std::string deep_map = "plant: ";
  for (int i = 0; i < 3000; ++i) deep_map += "{a: ";
  std::string many_members = "members: [";
  for (int i = 0; i < 70; ++i) many_members += "{}, ";
  many_members += "{}]\n";
  std::string ok_members = "members:\n";
  for (int i = 0; i < 64; ++i)
    ok_members += "  - {gains: [3.28, -703.66, 1416.4, 25.2], seed: " + std::to_string(i) + "}\n";
  return {
      "",
      "~",
      "---\n",
      "...\n",
      "T: 7\n---\nT: 8\n",
      "- 1\n- 2\n",
      "just a string",
      "T: !!str 7\n",
      "T: !!float 7\n",
      "T: !custom 7\n",
      "T: &a 7\nh: *a\n",
      "gains: &g [1, 2, 3, 4]\nmembers: [{gains: *g}, {gains: *g}]\n",
      "base: &b {k: 1}\nplant: {<<: *b}\n",
      "? [a, b]\n: 1\n",
      "{T: 7, T: 7}\n",
      "plant: {k: \"3\\n1\"}\n",
      "\"a\\nb\": 1\n",
      "hold: |\n  zoh\n  affine\n",
      "name: \"\\x00\\x1b[31m\\u00e9\"\n",
      "name: \"\xff\xfe\"\n",
      "\xef\xbb\xbfT: 7\n",
      "T: 7\x00h: 0.001\n",
      "T: 9.2e9\nh: 1e-9\n",
      "T: 1e9\n",
      "T: 0.3\nh: 0.1\n",
      "T: 7\nh: 7\n",
      "seed: 18446744073709551615\nmembers: [{}, {}]\n",
      "seed: 18446744073709551616\n",
      "continuous: {max_steps: 9223372036854775807}\n",
      "continuous: {max_steps: 9223372036854775808}\n",
      "disturbances: {motor_noise: {sigma: 1e308, hold: 9e9}}\n",
      "disturbances: {step_torque: {enabled: false, time: -1}}\n",
      "disturbances: {step_torque: {time: 9.2e9}}\n",
      "reference: {type: sines, terms: []}\n",
      "reference: {type: sines, offset: 1e308, terms: [{amplitude: 1e308, omega: 1e308}]}\n",
      "reference: {type: rest_to_rest, start: -1, duration: 1e-9}\n",
      "metrics: {settle_time: -1}\n",
      "dds: {profile: /}\n",
      "dds: {profile: .}\n",
      "dds: {profile: ~}\n",
      "optimizer: {lower: [0, 0, 0, 0]}\n",
      "optimizer: {lower: [1e308, 0, 0, 0], upper: [.inf, 1, 1, 1]}\n",
      deep_list,
      deep_map,
      many_members,
      ok_members,
  };
}

const std::vector<std::string> kNumbers{
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "64",
    "65",
    "1e308",
    "-1e308",
    "1e400",
    "-1e400",
    "1e-320",
    "5e-324",
    ".nan",
    ".NaN",
    ".inf",
    "-.inf",
    "+.inf",
    "nan",
    "inf",
    "NaN",
    "0x10",
    "0o17",
    "1_000",
    "+.5",
    "-.5",
    "1.",
    ".",
    "e5",
    "1e",
    "7.0005",
    "0.0000000001",
    "1e-12",
    "9.2e9",
    "9.3e9",
    "9223372036854775807",
    "9223372036854775808",
    "-9223372036854775809",
    "18446744073709551615",
    "18446744073709551616",
    "2147483648",
    "-2147483649",
    "\"1\"",
    "'1'",
    "[1]",
    "{}",
    "~",
    "",
    "true",
    "- 1",
    "&x 1",
    "*x",
    "!!str 1",
    "!!int 1.5",
    "1 # comment",
};

const std::vector<std::string> kKeys{"name",
                                     "T",
                                     "h",
                                     "hold",
                                     "nodes",
                                     "max_substep",
                                     "x0",
                                     "plant",
                                     "model",
                                     "reference",
                                     "cost",
                                     "metrics",
                                     "gains",
                                     "members",
                                     "seed",
                                     "disturbances",
                                     "continuous",
                                     "dds",
                                     "optimizer",
                                     "trace_every",
                                     "k",
                                     "Mgl",
                                     "Jm",
                                     "I",
                                     "gravity_sign",
                                     "type",
                                     "terms",
                                     "offset",
                                     "from",
                                     "to",
                                     "start",
                                     "duration",
                                     "Q",
                                     "R",
                                     "tube_radius",
                                     "settle_time",
                                     "motor_noise",
                                     "link_noise",
                                     "sensor_noise",
                                     "step_torque",
                                     "sigma",
                                     "enabled",
                                     "channel",
                                     "value",
                                     "time",
                                     "rtol",
                                     "atol",
                                     "max_steps",
                                     "domain",
                                     "profile",
                                     "transport",
                                     "data_sharing",
                                     "ready_timeout",
                                     "step_timeout",
                                     "lanes",
                                     "algorithm",
                                     "gradient",
                                     "fd_step",
                                     "max_evals",
                                     "ftol_rel",
                                     "xtol_rel",
                                     "restarts",
                                     "lower",
                                     "upper",
                                     "finish",
                                     "unknown_key",
                                     "<<",
                                     "?"};

const std::vector<std::string> kNodes{"[1, 2, 3, 4]",
                                      "[.nan, 0, 0, 0]",
                                      "[1, 2, 3]",
                                      "[]",
                                      "{}",
                                      "{k: -1}",
                                      "{type: sines}",
                                      "{type: rest_to_rest, duration: 0}",
                                      "[{}, {}]",
                                      "affine",
                                      "zoh",
                                      "foh",
                                      "LN_BOBYQA",
                                      "GN_DIRECT",
                                      "link",
                                      "motor",
                                      "udp",
                                      "shm",
                                      "tcp",
                                      "in-process",
                                      "forward",
                                      "|\n  text\n",
                                      ">\n  folded\n",
                                      "\"\\t\\n\"",
                                      "!!binary aGVsbG8=",
                                      "null",
                                      "~",
                                      "yes",
                                      "no",
                                      "on"};

const char kSpecial[] = ":-[]{},#&*!|>'\"%@`\n\t ?~.0123456789e+";

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string mutate(const std::vector<std::string>& pool) {
    std::string s = pick(pool);
    const int n = 1 + static_cast<int>(below(4));
    for (int i = 0; i < n; ++i) s = step(s, pool);
    if (s.size() > 64 * 1024) s.resize(64 * 1024);  // keep single inputs fast
    return s;
  }

 private:
  std::uint64_t below(std::uint64_t n) { return n == 0 ? 0 : rng_() % n; }
  template <class T>
  const T& pick(const std::vector<T>& v) {
    return v[below(v.size())];
  }

  static std::vector<std::string> lines_of(const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : s) {
      cur += c;
      if (c == '\n') {
        out.push_back(cur);
        cur.clear();
      }
    }
    if (!cur.empty()) out.push_back(cur);
    return out;
  }
  static std::string join(const std::vector<std::string>& v) {
    std::string out;
    for (const auto& l : v) out += l;
    return out;
  }

  // [begin, end) of every number-like token.
  static std::vector<std::pair<std::size_t, std::size_t>> numbers_of(const std::string& s) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    std::size_t i = 0;
    while (i < s.size()) {
      const char c = s[i];
      const bool start =
          (c >= '0' && c <= '9') || ((c == '-' || c == '.' || c == '+') && i + 1 < s.size() &&
                                     s[i + 1] >= '0' && s[i + 1] <= '9');
      if (!start) {
        ++i;
        continue;
      }
      std::size_t j = i + 1;
      while (j < s.size() && (std::isdigit(static_cast<unsigned char>(s[j])) || s[j] == '.' ||
                              s[j] == 'e' || s[j] == 'E' || s[j] == '-' || s[j] == '+'))
        ++j;
      out.emplace_back(i, j);
      i = j;
    }
    return out;
  }

  // [begin, end) of the value after every ": " (up to , } ] or end of line).
  static std::vector<std::pair<std::size_t, std::size_t>> values_of(const std::string& s) {
    std::vector<std::pair<std::size_t, std::size_t>> out;
    for (std::size_t i = s.find(": "); i != std::string::npos; i = s.find(": ", i + 1)) {
      std::size_t b = i + 2, e = b;
      while (e < s.size() && s[e] != ',' && s[e] != '}' && s[e] != ']' && s[e] != '\n') ++e;
      out.emplace_back(b, e);
    }
    return out;
  }

  std::string step(std::string s, const std::vector<std::string>& pool) {
    switch (below(12)) {
      case 0:  // flip a bit
        if (!s.empty()) s[below(s.size())] ^= static_cast<char>(1u << below(8));
        return s;
      case 1:  // overwrite or insert a special or random byte
      {
        const char c =
            below(4) == 0 ? static_cast<char>(below(256)) : kSpecial[below(sizeof kSpecial - 1)];
        const std::size_t at = below(s.size() + 1);
        if (below(2) && at < s.size())
          s[at] = c;
        else
          s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), c);
        return s;
      }
      case 2:  // truncate
        s.resize(below(s.size() + 1));
        return s;
      case 3: {  // duplicate a line (a key given twice, or an extra list item)
        auto l = lines_of(s);
        if (l.empty()) return s;
        const auto i = below(l.size());
        l.insert(l.begin() + static_cast<std::ptrdiff_t>(below(l.size() + 1)), l[i]);
        return join(l);
      }
      case 4: {  // delete a line (a key deleted)
        auto l = lines_of(s);
        if (l.empty()) return s;
        l.erase(l.begin() + static_cast<std::ptrdiff_t>(below(l.size())));
        return join(l);
      }
      case 5: {  // swap two lines
        auto l = lines_of(s);
        if (l.size() < 2) return s;
        std::swap(l[below(l.size())], l[below(l.size())]);
        return join(l);
      }
      case 6:
      case 7: {  // replace a number
        const auto nums = numbers_of(s);
        if (nums.empty()) return s + "T: " + pick(kNumbers) + "\n";
        const auto [b, e] = pick(nums);
        return s.substr(0, b) + pick(kNumbers) + s.substr(e);
      }
      case 8: {  // replace a value by another node
        const auto vals = values_of(s);
        if (vals.empty()) return s;
        const auto [b, e] = pick(vals);
        const std::string& with = below(2) ? pick(kNodes) : pick(kNumbers);
        return s.substr(0, b) + with + s.substr(e);
      }
      case 9: {  // delete a flow-mapping entry "key: value" (up to the next , or })
        const auto vals = values_of(s);
        if (vals.empty()) return s;
        auto [b, e] = pick(vals);
        // The key starts after the previous '{', ',' or newline.
        const std::size_t colon = b - 2;
        const std::size_t prev = colon == 0 ? std::string::npos : s.find_last_of("{,\n", colon - 1);
        const std::size_t kb = prev == std::string::npos ? 0 : prev + 1;
        if (e < s.size() && s[e] == ',') ++e;
        return s.substr(0, kb) + s.substr(e);
      }
      case 10: {  // insert a key with some value, at the top or indented
        std::string line = (below(3) == 0 ? "  " : "") + pick(kKeys) + ": " +
                           (below(2) ? pick(kNumbers) : pick(kNodes)) + "\n";
        auto l = lines_of(s);
        l.insert(l.begin() + static_cast<std::ptrdiff_t>(below(l.size() + 1)), line);
        return join(l);
      }
      default: {  // splice with another input
        const std::string& o = pick(pool);
        return s.substr(0, below(s.size() + 1)) + o.substr(below(o.size() + 1));
      }
    }
  }

  std::mt19937_64 rng_;
};

}  // namespace

int main(int argc, char** argv) {
  const std::string name = fs::path(argv[0]).filename().string();
  std::string seeds_dir;
  long long iterations = 20000;
  double seconds = 60.0;
  std::uint64_t rng_seed = 20240501;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << name << ": " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--seeds")
      seeds_dir = value();
    else if (a == "--iterations")
      iterations = std::stoll(value());
    else if (a == "--seconds")
      seconds = std::stod(value());
    else if (a == "--rng-seed")
      rng_seed = std::stoull(value());
    else if (a == "--crash-file") {
      const std::string p = value();
      std::snprintf(g_crash_path, sizeof g_crash_path, "%s", p.c_str());
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "fuzz_scenario_driver: unknown option " << a << "\n";
      return 2;
    } else {
      files.push_back(a);
    }
  }
  g_current.resize(1 << 20);
  for (int sig : {SIGABRT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) std::signal(sig, on_fatal_signal);

  // Reproduce given files and stop.
  if (!files.empty()) {
    for (const auto& f : files) {
      run_one(read_file(f));
      std::cout << "ok " << f << "\n";
    }
    return 0;
  }

  std::vector<std::string> pool = fjr_fuzz_seeds ? fjr_fuzz_seeds() : hand_written();
  std::size_t n_seed_files = 0;
  if (!seeds_dir.empty()) {
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(seeds_dir))
      if (e.path().extension() == ".yaml") paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());  // deterministic order
    for (const auto& p : paths) pool.push_back(read_file(p));
    n_seed_files = paths.size();
    if (n_seed_files == 0) {
      std::cerr << "fuzz_scenario_driver: no *.yaml in " << seeds_dir << "\n";
      return 2;
    }
  }

  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  long long runs = 0;
  for (const auto& s : pool) {  // every seed as it is
    run_one(s);
    ++runs;
  }
  Mutator mut(rng_seed);
  while (runs < iterations && elapsed() < seconds) {
    run_one(mut.mutate(pool));
    ++runs;
  }
  std::cout << name << ": " << runs << " inputs (" << n_seed_files << " seed files, "
            << pool.size() - n_seed_files << (fjr_fuzz_seeds ? " built-in" : " hand-written")
            << ") in " << elapsed() << " s, rng seed " << rng_seed << ": no crash\n";
  if (fjr_fuzz_report) std::cout << fjr_fuzz_report();
  return 0;
}
