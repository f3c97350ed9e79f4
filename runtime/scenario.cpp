// Scenario files: parsing, validation, command-line overrides and the resolved form.
//
// Format (YAML; every key is optional and takes the default of the structs in
// core/fjr/core/spec.hpp, plant/fjr/plant/cvode_solver.hpp and runtime/fjr/runtime/scenario.hpp; an
// unknown key is an error that names the key and lists the allowed ones):
//
//   name: paper_r10          # default: the file name without its extension
//   T: 7.0                   # s, horizon; a whole number of steps h
//   h: 0.001                 # s, communication step (a whole number of nanoseconds)
//   hold: zoh                # zoh | affine
//   nodes: 2                 # Gauss-Legendre nodes per step, 1..8
//   max_substep: 2.5e-4      # s, the fixed integrator substep inside a step is at most this
//   x0: [0, 0, 0, 0]         # initial state x1..x4
//   plant: {k: 31.0, Mgl: 0.8, Jm: 0.004, I: 0.031, gravity_sign: 1}   # the truth
//   model: {...}             # the controller's copy; keys default to the values of `plant`
//   reference: {type: paper}
//              # or {type: sines, offset: 1, terms: [{amplitude: 0.5, omega: 1, phase: 0}]}
//              # or {type: rest_to_rest, from: 0, to: 1, start: 0.5, duration: 2}  (times in s)
//   cost: {Q: [1, 0.01, 0.01, 0.01], R: 10}      # Q is the diagonal
//   metrics: {tube_radius: 0.01, settle_time: 3.0}  # max |e_i| is reported for t >= settle_time
//   gains: [3.28, -703.66, 1416.4, 25.2]   # one member with these gains, or the default gains
//                                          # of the members that give none
//   members:                 # 1..64 members; every key optional
//     - {gains: [...], seed: 1, plant: {...}, model: {...}}
//                            # a member's plant keys default to `plant`, its model keys to `model`
//   seed: 1                  # member m's seed defaults to seed + m
//   disturbances:
//     motor_noise: {sigma: 0.1, hold: 0.001}   # N m; hold in s, a whole number of steps
//     link_noise: {sigma: 0.0, hold: 0.001}
//     sensor_noise: [0, 0, 0, 0]               # sigma per measured state component
//     step_torque: {channel: motor, value: 0.5, time: 2.0}   # motor | link; time in s, a whole
//                                              # number of steps; `enabled` defaults to true
//                                              # when the key is present
//   continuous: {rtol: 1.0e-10, atol: 1.0e-12, max_steps: 1000000}
//   dds: {domain: 42, profile: "", transport: shm+udp, data_sharing: false, ready_timeout: 10,
//         step_timeout: 3, lanes: 1, observers: 0}
//        # profile: a Fast DDS XML file; a relative path is taken relative to the scenario file
//        # security: DIR of `fjr security init` (DDS-Security on), relative like profile
//        # (stored absolute)
//   dds.network: {interfaces: [10.77.0.2], peers: [10.77.0.1], discovery_server: "10.77.0.1:11811",
//                 multicast: true, max_participants_per_host: 0}   # default: loopback only
//   dds.external: [plant]    # roles that run elsewhere: the launchers attach to them
//   optimizer: {algorithm: LD_LBFGS, gradient: central, fd_step: 1e-6, max_evals: 2000,
//               ftol_rel: 1e-12, xtol_rel: 1e-10, restarts: 8, lower: [...], upper: [...],
//               finish: polish}   # polish | none
//        # checked only when the scenario is loaded for `fjr optimize` (or `fjr validate`)
//   trace_every: 1           # write every n-th step to trace.csv
//   trace_max_bytes: 1000000000   # refuse a run whose trace would be larger (estimated)
//   pacing: {mode: lockstep, rtf: 1.0, deadline: 0.0005, on_miss: hold, watchdog: 0.01,
//            safe_torque: 0,   # realtime: the plant paces steps at h / rtf (pacing.hpp);
//                              # watchdog defaults to 10 h
//            spin_us: 0, scheduling: {policy: other, priority: 0, cpu: [], lock_memory: false}}
//                              # realtime: the paced threads' policy, CPU, memory lock
//
// Times are converted to integer nanoseconds with llround; a time that is not a whole number of
// nanoseconds (to 1e-9 relative) is an error, and T must equal steps * h exactly.
// Every error is an InputError "<file>: key '<key>': expected <what>, got <value>".
#include "fjr/runtime/scenario.hpp"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <system_error>
#include <utility>

#include "fjr/core/text.hpp"
#include "fjr/core/time_grid.hpp"
#include "fjr/runtime/output.hpp"  // hold_word

namespace fjr {

namespace {

constexpr const char* kHoldWords = "one of zoh, affine";
const std::vector<std::string> kTransports{"shm+udp", "udp", "shm"};
const std::vector<std::string> kAlgorithms{"LD_LBFGS", "LD_SLSQP",      "LD_MMA",   "LN_BOBYQA",
                                           "LN_SBPLX", "LN_NELDERMEAD", "LN_COBYLA"};
const std::vector<std::string> kGradients{"forward", "central"};
const std::vector<std::string> kFinish{"polish", "none"};
const std::vector<std::string> kPreconditions{"hessian", "none"};
const std::vector<std::string> kSpreads{"uniform", "normal"};
constexpr int kMaxDomain = 232;
constexpr std::size_t kMaxNameBytes = 128;
constexpr const char* kWaitBound = "a wait of at most 86400 s (one day)";
static_assert(kMaxWaitS == 86400);
constexpr const char* kRealtimeWallBound =
    "a real-time factor for which the episode lasts at most 1e7 s of wall-clock time (T / rtf)";
static_assert(kMaxRealtimeWallS == 1e7);
const std::string kNameExpected =
    "at most " + std::to_string(kMaxNameBytes) + " bytes of UTF-8 text without control characters";
constexpr int kMaxLanes = 64;

std::string join(const std::vector<std::string>& v, const char* sep = ", ") {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += sep;
    out += v[i];
  }
  return out;
}

std::string one_of(const std::vector<std::string>& v) {
  return "one of " + join(v);
}

// Shortest text that reads back as the same double (for messages).
std::string num(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// 17 significant digits (for the resolved file).
std::string num17(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Integer nanoseconds as an exact decimal number of seconds: 1000000 -> "0.001".
std::string ns_to_s(std::int64_t ns) {
  const bool neg = ns < 0;
  // |INT64_MIN| does not fit; times are bounded far below it by to_ns().
  const std::uint64_t a =
      neg ? static_cast<std::uint64_t>(-(ns + 1)) + 1u : static_cast<std::uint64_t>(ns);
  std::string s = std::to_string(a / 1'000'000'000u);
  std::uint64_t frac = a % 1'000'000'000u;
  if (frac) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%09llu", static_cast<unsigned long long>(frac));
    std::string f(buf);
    while (!f.empty() && f.back() == '0') f.pop_back();
    s += "." + f;
  }
  return neg ? "-" + s : s;
}

// The wall-clock time of a real-time episode, T / rtf, in seconds.
double realtime_wall_s(const EpisodeSpec& ep, double rtf) {
  return static_cast<double>(ep.steps) * static_cast<double>(ep.h_ns) * 1e-9 / rtf;
}

std::string rtf_text(double rtf, double wall_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, " (T / rtf = %.3g s)", wall_s);
  return num(rtf) + buf;
}

std::string vec_text(const Vec4& v, std::string (*f)(double)) {
  std::string out("[");  // appends, not operator+ chains (GCC 12 -Wrestrict false positive)
  for (std::size_t i = 0; i < 4; ++i) {
    if (i) out.append(", ");
    out.append(f(v[i]));
  }
  out.push_back(']');
  return out;
}

// Seconds -> integer ns; nullopt if not finite, out of range, or not a whole number of ns.
std::optional<std::int64_t> to_ns(double seconds) {
  if (!std::isfinite(seconds)) return std::nullopt;
  const double scaled = seconds * 1e9;
  if (!(std::fabs(scaled) < 9.0e18)) return std::nullopt;
  const long long ns = std::llround(scaled);
  if (std::fabs(scaled - static_cast<double>(ns)) > 1e-9 * std::max(1.0, std::fabs(scaled)))
    return std::nullopt;
  return static_cast<std::int64_t>(ns);
}

// ---------------------------------------------------------------------------------------------
// Reading YAML nodes with messages that name the file and the dotted key.

struct Ctx {
  std::string where;
  [[noreturn]] void fail(const std::string& key, const std::string& expected,
                         const std::string& got) const {
    throw InputError(where, key, expected, got);
  }
  // lo <= v <= hi, else "expected an integer from lo to hi".
  void check_range(const std::string& key, long long v, long long lo, long long hi) const {
    if (v < lo || v > hi) fail(key, range_text(lo, hi), std::to_string(v));
  }
  // v >= lo (0 or 1), else "expected a non-negative integer" / "a positive integer".
  void check_at_least(const std::string& key, long long v, long long lo) const {
    if (v < lo)
      fail(key, lo > 0 ? "a positive integer" : "a non-negative integer", std::to_string(v));
  }
  static std::string range_text(long long lo, long long hi) {
    return "an integer from " + std::to_string(lo) + " to " + std::to_string(hi);
  }
};

// A quoted scalar ("31", '31') or one tagged !!str is a string, never a number.
// Ignores every event: used only to count the documents of a text.
class NoEvents : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// True if the text holds more than one YAML document. Stops after the second: yaml-cpp 0.7's
// LoadAll never ends on a stray top-level ',' (each call yields another empty document) and
// grows memory without bound.
bool more_than_one_document(const std::string& text) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  NoEvents ignore;
  int docs = 0;
  while (docs < 2 && parser.HandleNextDocument(ignore)) ++docs;
  return docs > 1;
}

bool is_quoted(const YAML::Node& n) {
  return n.IsScalar() && (n.Tag() == "!" || n.Tag() == "tag:yaml.org,2002:str");
}

// What a node is, for the "got" part of a message.
std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsScalar()) return is_quoted(n) ? "the string \"" + n.Scalar() + "\"" : n.Scalar();
  if (n.IsSequence()) return "a list of " + std::to_string(n.size()) + " items";
  return "a mapping";
}

// A YAML mapping whose keys are checked against a list of allowed keys.
class MapReader {
 public:
  MapReader(const Ctx& ctx, const YAML::Node& node, std::string prefix,
            std::vector<std::string> allowed)
      : ctx_(ctx), prefix_(std::move(prefix)) {
    if (!node.IsDefined() || node.IsNull()) return;  // an empty mapping
    if (!node.IsMap())
      ctx_.fail(prefix_.empty() ? "(top level)" : prefix_,
                "a mapping of keys (" + join(allowed) + ")", describe(node));
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar())
        ctx_.fail(prefix_.empty() ? "(top level)" : prefix_, "scalar key names",
                  describe(it->first));
      const std::string k = it->first.Scalar();
      if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
        ctx_.fail(key(k), "one of the keys " + join(allowed), "an unknown key");
      for (const auto& e : entries_)
        if (e.first == k) ctx_.fail(key(k), "each key at most once", "it twice");
      entries_.emplace_back(k, it->second);
    }
  }
  bool has(const std::string& k) const { return find(k) != nullptr; }
  const YAML::Node& get(const std::string& k) const { return *find(k); }
  std::string key(const std::string& k) const { return prefix_.empty() ? k : prefix_ + "." + k; }
  const Ctx& ctx() const { return ctx_; }

 private:
  const YAML::Node* find(const std::string& k) const {
    for (const auto& e : entries_)
      if (e.first == k) return &e.second;
    return nullptr;
  }
  const Ctx& ctx_;
  std::string prefix_;
  std::vector<std::pair<std::string, YAML::Node>> entries_;
};

std::optional<double> scalar_to_double(const std::string& text) {
  std::string t = text;
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  if (t == ".inf" || t == ".Inf" || t == ".INF") return std::numeric_limits<double>::infinity();
  if (t == "-.inf" || t == "-.Inf" || t == "-.INF") return -std::numeric_limits<double>::infinity();
  if (t == ".nan" || t == ".NaN" || t == ".NAN") return std::numeric_limits<double>::quiet_NaN();
  if (t.empty()) return std::nullopt;
  double v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ec != std::errc() || r.ptr != t.data() + t.size()) return std::nullopt;
  return v;
}

// A path in the scenario file `where` (dds.profile, dds.security): a relative one is relative
// to that file's folder; the result is absolute, so that scenario.resolved.yaml reruns from
// any directory. "" stays "".
std::string path_of_scenario(const std::string& where, const std::string& p) {
  namespace fs = std::filesystem;
  if (p.empty()) return p;
  std::error_code ec;
  fs::path r(p);
  if (r.is_relative() && fs::is_regular_file(fs::path(where), ec))
    r = fs::path(where).parent_path() / r;
  return fs::absolute(r, ec).lexically_normal().string();
}

double read_number(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "a number", describe(n));
  auto v = scalar_to_double(n.Scalar());
  if (!v) c.fail(key, "a number", describe(n));
  if (!std::isfinite(*v)) c.fail(key, "a finite number", describe(n));
  return *v;
}

long long read_integer(const Ctx& c, const YAML::Node& n, const std::string& key,
                       long long lo = std::numeric_limits<int>::min(),
                       long long hi = std::numeric_limits<int>::max()) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "an integer", describe(n));
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  long long v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    c.fail(key, "an integer", describe(n));
  if (v < lo || v > hi) c.fail(key, Ctx::range_text(lo, hi), describe(n));
  return v;
}

std::uint64_t read_seed(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar() || is_quoted(n)) c.fail(key, "a non-negative integer", describe(n));
  std::string t = n.Scalar();
  if (!t.empty() && t[0] == '+') t.erase(0, 1);
  std::uint64_t v = 0;
  auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || r.ec != std::errc() || r.ptr != t.data() + t.size())
    c.fail(key, "a non-negative integer", describe(n));
  return v;
}

bool read_bool(const Ctx& c, const YAML::Node& n, const std::string& key) {
  bool v = false;
  if (!n.IsScalar() || is_quoted(n) || !YAML::convert<bool>::decode(n, v))
    c.fail(key, "true or false", describe(n));
  return v;
}

std::string read_string(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (n.IsNull()) return "";
  if (!n.IsScalar()) c.fail(key, "a string", describe(n));
  return n.Scalar();
}

// A list of strings ([] or null: empty).
std::vector<std::string> read_string_list(const Ctx& c, const YAML::Node& n,
                                          const std::string& key) {
  std::vector<std::string> v;
  if (n.IsNull()) return v;
  if (!n.IsSequence()) c.fail(key, "a list of strings", describe(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) c.fail(key, "a list of strings", describe(n[i]));
    v.push_back(n[i].Scalar());
  }
  return v;
}

std::size_t read_choice(const Ctx& c, const YAML::Node& n, const std::string& key,
                        const std::vector<std::string>& words) {
  if (!n.IsScalar()) c.fail(key, one_of(words), describe(n));
  auto it = std::find(words.begin(), words.end(), n.Scalar());
  if (it == words.end()) c.fail(key, one_of(words), describe(n));
  return static_cast<std::size_t>(it - words.begin());
}

Vec4 read_vec4(const Ctx& c, const YAML::Node& n, const std::string& key) {
  if (!n.IsSequence() || n.size() != 4) c.fail(key, "a list of 4 numbers", describe(n));
  Vec4 v{};
  for (std::size_t i = 0; i < 4; ++i)
    v[i] = read_number(c, n[i], key + "[" + std::to_string(i) + "]");
  return v;
}

// A time in seconds, returned in integer nanoseconds.
std::int64_t read_time_ns(const Ctx& c, const YAML::Node& n, const std::string& key) {
  const double s = read_number(c, n, key);
  auto ns = to_ns(s);
  if (!ns && !(std::fabs(s) < 9.0e9))  // what to_ns can hold in int64 nanoseconds
    c.fail(key, "a time in seconds of at most 9e9 s (285 years)", describe(n));
  if (!ns) c.fail(key, "a time in seconds that is a whole number of nanoseconds", describe(n));
  return *ns;
}

PlantParams read_plant(const Ctx& c, const YAML::Node& n, const std::string& prefix,
                       PlantParams p) {
  MapReader m(c, n, prefix, {"k", "Mgl", "Jm", "I", "gravity_sign"});
  if (m.has("k")) p.k = read_number(c, m.get("k"), m.key("k"));
  if (m.has("Mgl")) p.Mgl = read_number(c, m.get("Mgl"), m.key("Mgl"));
  if (m.has("Jm")) p.Jm = read_number(c, m.get("Jm"), m.key("Jm"));
  if (m.has("I")) p.I = read_number(c, m.get("I"), m.key("I"));
  if (m.has("gravity_sign"))
    p.gravity_sign = read_number(c, m.get("gravity_sign"), m.key("gravity_sign"));
  return p;
}

NoiseSpec read_noise(const Ctx& c, const YAML::Node& n, const std::string& prefix) {
  NoiseSpec s;
  MapReader m(c, n, prefix, {"sigma", "hold"});
  if (m.has("sigma")) s.sigma = read_number(c, m.get("sigma"), m.key("sigma"));
  if (m.has("hold")) s.hold_ns = read_time_ns(c, m.get("hold"), m.key("hold"));
  return s;
}

ReferenceSpec read_reference(const Ctx& c, const YAML::Node& n) {
  ReferenceSpec r;
  const std::vector<std::string> types{"paper", "sines", "rest_to_rest"};
  std::size_t type = 0;
  if (n.IsMap() && n["type"]) type = read_choice(c, n["type"], "reference.type", types);
  r.kind = static_cast<ReferenceKind>(type);
  std::vector<std::string> allowed{"type"};
  if (r.kind == ReferenceKind::sines) allowed.insert(allowed.end(), {"offset", "terms"});
  if (r.kind == ReferenceKind::rest_to_rest)
    allowed.insert(allowed.end(), {"from", "to", "start", "duration"});
  MapReader m(c, n, "reference", allowed);
  if (r.kind == ReferenceKind::sines) {
    if (m.has("offset")) r.offset = read_number(c, m.get("offset"), m.key("offset"));
    if (m.has("terms")) {
      const YAML::Node& t = m.get("terms");
      if (!t.IsSequence()) c.fail("reference.terms", "a list of sine terms", describe(t));
      for (std::size_t i = 0; i < t.size(); ++i) {
        const std::string p = "reference.terms[" + std::to_string(i) + "]";
        MapReader tm(c, t[i], p, {"amplitude", "omega", "phase"});
        SineTerm s;
        if (tm.has("amplitude"))
          s.amplitude = read_number(c, tm.get("amplitude"), tm.key("amplitude"));
        if (tm.has("omega")) s.omega = read_number(c, tm.get("omega"), tm.key("omega"));
        if (tm.has("phase")) s.phase = read_number(c, tm.get("phase"), tm.key("phase"));
        r.terms.push_back(s);
      }
    }
  } else if (r.kind == ReferenceKind::rest_to_rest) {
    if (m.has("from")) r.from = read_number(c, m.get("from"), m.key("from"));
    if (m.has("to")) r.to = read_number(c, m.get("to"), m.key("to"));
    if (m.has("start")) r.start_ns = read_time_ns(c, m.get("start"), m.key("start"));
    if (m.has("duration")) r.duration_ns = read_time_ns(c, m.get("duration"), m.key("duration"));
  }
  return r;
}

MemberSpec read_member(const Ctx& c, const YAML::Node& n, std::size_t i, const Gains& gains,
                       std::uint64_t seed, const PlantParams& plant, const PlantParams& model) {
  const std::string p = "members[" + std::to_string(i) + "]";
  MapReader m(c, n, p, {"gains", "seed", "plant", "model"});
  MemberSpec s;
  s.gains = m.has("gains") ? read_vec4(c, m.get("gains"), m.key("gains")) : gains;
  s.seed = m.has("seed") ? read_seed(c, m.get("seed"), m.key("seed")) : seed + i;
  if (m.has("plant")) s.plant = read_plant(c, m.get("plant"), m.key("plant"), plant);
  if (m.has("model")) s.model = read_plant(c, m.get("model"), m.key("model"), model);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Validation of a Scenario (keys are the YAML keys).

void check_plant(const Ctx& c, const PlantParams& p, const std::string& prefix) {
  auto positive = [&](double v, const char* name) {
    if (!(std::isfinite(v) && v > 0)) c.fail(prefix + "." + name, "a positive number", num(v));
  };
  positive(p.k, "k");
  positive(p.Jm, "Jm");
  positive(p.I, "I");
  if (!(std::isfinite(p.Mgl) && p.Mgl >= 0))
    c.fail(prefix + ".Mgl", "a non-negative number", num(p.Mgl));
  if (!(p.gravity_sign == 1.0 || p.gravity_sign == -1.0))
    c.fail(prefix + ".gravity_sign", "1 or -1", num(p.gravity_sign));
}

void check_gains(const Ctx& c, const Gains& g, const std::string& key) {
  for (double v : g)
    if (!std::isfinite(v)) c.fail(key, "4 finite numbers", vec_text(g, num));
}

void check_noise(const Ctx& c, const NoiseSpec& n, std::int64_t h_ns, const std::string& prefix) {
  if (!(std::isfinite(n.sigma) && n.sigma >= 0))
    c.fail(prefix + ".sigma", "a non-negative number", num(n.sigma));
  if (n.sigma > 0 && (n.hold_ns <= 0 || n.hold_ns % h_ns != 0))
    c.fail(prefix + ".hold", "a positive whole number of steps h = " + ns_to_s(h_ns) + " s",
           ns_to_s(n.hold_ns));
}

template <class T>
void check_choice(const Ctx& c, const std::string& v, const std::vector<T>& words,
                  const std::string& key) {
  if (std::find(words.begin(), words.end(), v) == words.end())
    c.fail(key, one_of(words), "\"" + v + "\"");
}

// The largest step h' <= target that the episode can be re-gridded to (regrid_problem): the
// target itself, else the largest multiple m h of the episode's own h below it (m = 1 fits
// whenever the episode is valid); the episode's h when it is above the target.
std::int64_t fitting_step(const EpisodeSpec& ep, std::int64_t target_ns) {
  if (ep.h_ns <= 0 || regrid_problem(ep, target_ns).empty()) return target_ns;
  for (std::int64_t m = target_ns / ep.h_ns; m > 1; --m)
    if (regrid_problem(ep, m * ep.h_ns).empty()) return m * ep.h_ns;
  return ep.h_ns;
}

Ctx ctx_of(const Scenario& s) {
  return Ctx{s.path.empty() ? std::string("scenario") : s.path};
}

std::string yaml_quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string plant_text(const PlantParams& p) {
  return "{k: " + num17(p.k) + ", Mgl: " + num17(p.Mgl) + ", Jm: " + num17(p.Jm) +
         ", I: " + num17(p.I) + ", gravity_sign: " + num17(p.gravity_sign) + "}";
}

}  // namespace

// -------------------------------------------------------------------------------------------------

Scenario parse_scenario(const std::string& yaml_text, const std::string& where, Use use) {
  const Ctx c{where};
  YAML::Node root;
  try {
    // One document: YAML::Load would silently drop everything after a second `---` (and
    // reads a lone "," as an empty document).
    if (more_than_one_document(yaml_text))
      throw InputError(where, "(top level)", "one YAML document",
                       "a second document (after ---, or a stray ',' ']' or '}')");
    root = YAML::Load(yaml_text);
  } catch (const YAML::ParserException& e) {
    throw InputError(one_line(where + ":" + std::to_string(e.mark.line + 1) + ":" +
                              std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(one_line(where + ": cannot parse YAML: " + e.msg));
  }

  Scenario s;
  s.path = where;
  EpisodeSpec& ep = s.episode;
  try {
    MapReader m(c, root, "", {"name",       "T",
                              "h",          "hold",
                              "nodes",      "max_substep",
                              "x0",         "plant",
                              "model",      "reference",
                              "cost",       "metrics",
                              "gains",      "members",
                              "seed",       "disturbances",
                              "continuous", "dds",
                              "optimizer",  "trace_every",
                              "pacing",     "trace_max_bytes",
                              "uncertainty"});

    // Without `name:`, the file's name, made safe text (validate() checks a given name).
    s.name = m.has("name") ? read_string(c, m.get("name"), "name")
                           : safe_text(std::filesystem::path(where).stem().string(), kMaxNameBytes);

    // Time grid: T and h in seconds -> integer ns; T = steps * h exactly.
    if (m.has("h")) ep.h_ns = read_time_ns(c, m.get("h"), "h");
    if (ep.h_ns <= 0)
      c.fail("h", "a positive step in seconds", m.has("h") ? describe(m.get("h")) : "");
    std::int64_t T_ns = 7'000'000'000;
    if (m.has("T")) T_ns = read_time_ns(c, m.get("T"), "T");
    if (T_ns <= 0)
      c.fail("T", "a positive horizon in seconds", m.has("T") ? describe(m.get("T")) : "");
    if (T_ns % ep.h_ns != 0)
      c.fail("T", "a whole number of steps h = " + ns_to_s(ep.h_ns) + " s",
             m.has("T") ? describe(m.get("T")) : "the default T = " + ns_to_s(T_ns) + " s");
    ep.steps = T_ns / ep.h_ns;

    if (m.has("hold")) ep.hold = parse_hold(read_string(c, m.get("hold"), "hold"), where, "hold");
    if (m.has("nodes")) ep.nodes = static_cast<int>(read_integer(c, m.get("nodes"), "nodes"));
    if (m.has("max_substep"))
      ep.max_substep_s = read_number(c, m.get("max_substep"), "max_substep");
    if (m.has("x0")) ep.x0 = read_vec4(c, m.get("x0"), "x0");

    if (m.has("plant")) ep.plant = read_plant(c, m.get("plant"), "plant", ep.plant);
    ep.model = m.has("model") ? read_plant(c, m.get("model"), "model", ep.plant) : ep.plant;

    if (m.has("reference")) ep.reference = read_reference(c, m.get("reference"));

    if (m.has("cost")) {
      MapReader cm(c, m.get("cost"), "cost", {"Q", "R"});
      if (cm.has("Q")) ep.Q = read_vec4(c, cm.get("Q"), "cost.Q");
      if (cm.has("R")) ep.R = read_number(c, cm.get("R"), "cost.R");
    }
    if (m.has("metrics")) {
      MapReader mm(c, m.get("metrics"), "metrics", {"tube_radius", "settle_time"});
      if (mm.has("tube_radius"))
        ep.tube_radius = read_number(c, mm.get("tube_radius"), "metrics.tube_radius");
      if (mm.has("settle_time"))
        ep.settle_ns = read_time_ns(c, mm.get("settle_time"), "metrics.settle_time");
    }

    // Members: `gains` is one member, or the default gains of listed members.
    Gains gains = MemberSpec{}.gains;
    if (m.has("gains")) gains = read_vec4(c, m.get("gains"), "gains");
    std::uint64_t seed = 1;
    if (m.has("seed")) seed = read_seed(c, m.get("seed"), "seed");
    ep.members.clear();
    if (m.has("members")) {
      const YAML::Node& mn = m.get("members");
      if (!mn.IsSequence()) c.fail("members", "a list of members", describe(mn));
      for (std::size_t i = 0; i < mn.size(); ++i)
        ep.members.push_back(read_member(c, mn[i], i, gains, seed, ep.plant, ep.model));
    } else {
      MemberSpec one;
      one.gains = gains;
      one.seed = seed;
      ep.members.push_back(one);
    }

    if (m.has("disturbances")) {
      MapReader dm(c, m.get("disturbances"), "disturbances",
                   {"motor_noise", "link_noise", "sensor_noise", "step_torque"});
      Disturbances& d = ep.disturbances;
      if (dm.has("motor_noise"))
        d.motor = read_noise(c, dm.get("motor_noise"), "disturbances.motor_noise");
      if (dm.has("link_noise"))
        d.link = read_noise(c, dm.get("link_noise"), "disturbances.link_noise");
      if (dm.has("sensor_noise"))
        d.sensor_sigma = read_vec4(c, dm.get("sensor_noise"), "disturbances.sensor_noise");
      if (dm.has("step_torque")) {
        MapReader st(c, dm.get("step_torque"), "disturbances.step_torque",
                     {"enabled", "channel", "value", "time"});
        d.step.enabled =
            st.has("enabled") ? read_bool(c, st.get("enabled"), st.key("enabled")) : true;
        if (st.has("channel"))
          d.step.channel = static_cast<TorqueChannel>(
              read_choice(c, st.get("channel"), st.key("channel"), {"motor", "link"}));
        if (st.has("value")) d.step.value = read_number(c, st.get("value"), st.key("value"));
        if (st.has("time")) d.step.start_ns = read_time_ns(c, st.get("time"), st.key("time"));
      }
    }

    if (m.has("continuous")) {
      MapReader cm(c, m.get("continuous"), "continuous", {"rtol", "atol", "max_steps"});
      if (cm.has("rtol")) s.continuous.rtol = read_number(c, cm.get("rtol"), cm.key("rtol"));
      if (cm.has("atol")) s.continuous.atol = read_number(c, cm.get("atol"), cm.key("atol"));
      if (cm.has("max_steps"))
        s.continuous.max_steps = static_cast<long>(read_integer(
            c, cm.get("max_steps"), cm.key("max_steps"), 1, std::numeric_limits<long>::max()));
    }

    if (m.has("dds")) {
      MapReader dm(c, m.get("dds"), "dds",
                   {"domain", "profile", "transport", "data_sharing", "ready_timeout",
                    "step_timeout", "lanes", "security", "network", "external", "observers"});
      DdsConfig& d = s.dds;
      if (dm.has("domain"))
        d.domain_id = static_cast<int>(read_integer(c, dm.get("domain"), "dds.domain"));
      if (dm.has("profile"))
        d.profile = path_of_scenario(where, read_string(c, dm.get("profile"), "dds.profile"));
      if (dm.has("security"))
        d.security = path_of_scenario(where, read_string(c, dm.get("security"), "dds.security"));
      if (dm.has("network")) {
        MapReader nm(
            c, dm.get("network"), "dds.network",
            {"interfaces", "peers", "discovery_server", "multicast", "max_participants_per_host"});
        NetworkOptions& n = d.network;
        if (nm.has("interfaces"))
          n.interfaces = read_string_list(c, nm.get("interfaces"), nm.key("interfaces"));
        if (nm.has("peers")) n.peers = read_string_list(c, nm.get("peers"), nm.key("peers"));
        if (nm.has("discovery_server"))
          n.discovery_server =
              read_string(c, nm.get("discovery_server"), nm.key("discovery_server"));
        if (nm.has("multicast"))
          n.multicast = read_bool(c, nm.get("multicast"), nm.key("multicast"));
        if (nm.has("max_participants_per_host"))
          n.max_participants_per_host = static_cast<int>(read_integer(
              c, nm.get("max_participants_per_host"), nm.key("max_participants_per_host"), 0, 120));
      }
      if (dm.has("external")) d.external = read_string_list(c, dm.get("external"), "dds.external");
      if (dm.has("transport")) d.transport = read_string(c, dm.get("transport"), "dds.transport");
      if (dm.has("data_sharing"))
        d.data_sharing = read_bool(c, dm.get("data_sharing"), "dds.data_sharing");
      if (dm.has("ready_timeout"))
        d.ready_timeout_s = read_number(c, dm.get("ready_timeout"), "dds.ready_timeout");
      if (dm.has("step_timeout"))
        d.step_timeout_s = read_number(c, dm.get("step_timeout"), "dds.step_timeout");
      if (dm.has("lanes"))
        d.lanes = static_cast<int>(read_integer(c, dm.get("lanes"), "dds.lanes"));
      if (dm.has("observers"))
        d.observers =
            static_cast<int>(read_integer(c, dm.get("observers"), "dds.observers", 0, 16));
    }

    if (m.has("pacing")) {
      MapReader pm(c, m.get("pacing"), "pacing",
                   {"mode", "rtf", "deadline", "on_miss", "watchdog", "safe_torque", "scheduling",
                    "spin_us"});
      PacingSpec& p = ep.pacing;
      if (pm.has("mode")) {
        const std::string v = read_string(c, pm.get("mode"), "pacing.mode");
        check_choice(c, v, std::vector<std::string>{"lockstep", "realtime"}, "pacing.mode");
        p.mode = v == "realtime" ? PacingMode::realtime : PacingMode::lockstep;
      }
      if (pm.has("rtf")) p.rtf = read_number(c, pm.get("rtf"), "pacing.rtf");
      if (pm.has("deadline"))
        p.deadline_ns = read_time_ns(c, pm.get("deadline"), "pacing.deadline");
      if (pm.has("on_miss")) {
        const std::string v = read_string(c, pm.get("on_miss"), "pacing.on_miss");
        check_choice(c, v, std::vector<std::string>{"hold", "fail"}, "pacing.on_miss");
        p.on_miss = v == "fail" ? OnMiss::fail : OnMiss::hold;
      }
      if (pm.has("watchdog")) {
        p.watchdog_ns = read_time_ns(c, pm.get("watchdog"), "pacing.watchdog");
        if (p.watchdog_ns <= 0)
          c.fail("pacing.watchdog", "a positive time in seconds", describe(pm.get("watchdog")));
      }
      if (pm.has("safe_torque"))
        p.safe_torque = read_number(c, pm.get("safe_torque"), "pacing.safe_torque");
      // ---- begin issue 24: pacing.scheduling and pacing.spin_us (core/fjr/core/scheduling.hpp)
      if (pm.has("scheduling")) {
        MapReader sm(c, pm.get("scheduling"), "pacing.scheduling",
                     {"policy", "priority", "cpu", "lock_memory"});
        SchedulingSpec& sc = p.scheduling;
        if (sm.has("policy")) {
          const std::string v = read_string(c, sm.get("policy"), sm.key("policy"));
          check_choice(c, v, std::vector<std::string>{"other", "fifo", "rr"}, sm.key("policy"));
          sc.policy = v == "fifo" ? SchedPolicy::fifo
                      : v == "rr" ? SchedPolicy::rr
                                  : SchedPolicy::other;
        }
        if (sm.has("priority"))
          sc.priority = static_cast<int>(
              read_integer(c, sm.get("priority"), sm.key("priority"), 0, kMaxRtPriority));
        if (sm.has("cpu")) {
          const YAML::Node& n = sm.get("cpu");
          if (n.IsScalar()) {
            sc.cpus = {static_cast<int>(read_integer(c, n, sm.key("cpu"), 0, kMaxCpuIndex))};
          } else if (n.IsSequence() && n.size() <= kMaxSchedCpus) {
            sc.cpus.clear();
            for (std::size_t i = 0; i < n.size(); ++i)
              sc.cpus.push_back(
                  static_cast<int>(read_integer(c, n[i], sm.key("cpu"), 0, kMaxCpuIndex)));
          } else if (!n.IsNull()) {
            c.fail(sm.key("cpu"), "a list of at most 64 CPU indices", describe(n));
          }
        }
        if (sm.has("lock_memory"))
          sc.lock_memory = read_bool(c, sm.get("lock_memory"), sm.key("lock_memory"));
      }
      if (pm.has("spin_us"))
        p.spin_ns = 1000 * read_integer(c, pm.get("spin_us"), "pacing.spin_us", 0, 100'000);
      // ---- end issue 24
    }

    bool optimizer_h_given = false, finish_h_given = false;
    if (m.has("optimizer")) {
      MapReader om(c, m.get("optimizer"), "optimizer",
                   {"algorithm", "gradient", "fd_step", "max_evals", "ftol_rel", "xtol_rel",
                    "restarts", "lower", "upper", "precondition", "finish", "finish_h",
                    "finish_nodes", "hold", "h", "nodes", "max_substep", "objective"});
      OptimizerConfig& o = s.optimizer;
      auto k = [&](const char* name) { return om.key(name); };
      if (om.has("algorithm")) o.algorithm = read_string(c, om.get("algorithm"), k("algorithm"));
      if (om.has("gradient")) o.gradient = read_string(c, om.get("gradient"), k("gradient"));
      if (om.has("fd_step")) o.fd_step = read_number(c, om.get("fd_step"), k("fd_step"));
      if (om.has("max_evals"))
        o.max_evals = static_cast<int>(read_integer(c, om.get("max_evals"), k("max_evals")));
      if (om.has("ftol_rel")) o.ftol_rel = read_number(c, om.get("ftol_rel"), k("ftol_rel"));
      if (om.has("xtol_rel")) o.xtol_rel = read_number(c, om.get("xtol_rel"), k("xtol_rel"));
      if (om.has("restarts"))
        o.restarts = static_cast<int>(read_integer(c, om.get("restarts"), k("restarts")));
      if (om.has("lower")) o.lower = read_vec4(c, om.get("lower"), k("lower"));
      if (om.has("upper")) o.upper = read_vec4(c, om.get("upper"), k("upper"));
      if (om.has("finish")) o.finish = read_string(c, om.get("finish"), k("finish"));
      if (om.has("precondition"))
        o.precondition = read_string(c, om.get("precondition"), k("precondition"));
      if (om.has("hold"))
        o.hold = parse_hold(read_string(c, om.get("hold"), k("hold")), where, k("hold"));
      if (om.has("h")) {
        const double h = read_number(c, om.get("h"), k("h"));
        if (!(std::isfinite(h) && h > 0 && h < 1e3))
          c.fail(k("h"), "a positive number of seconds", num(h));
        o.h_ns = std::llround(h * 1e9);
      }
      if (om.has("nodes")) o.nodes = static_cast<int>(read_integer(c, om.get("nodes"), k("nodes")));
      if (om.has("max_substep"))
        o.max_substep_s = read_number(c, om.get("max_substep"), k("max_substep"));
      if (om.has("finish_h")) {
        const double h = read_number(c, om.get("finish_h"), k("finish_h"));
        if (!(std::isfinite(h) && h > 0 && h < 1e3))
          c.fail(k("finish_h"), "a positive number of seconds", num(h));
        o.finish_h_ns = std::llround(h * 1e9);
      }
      if (om.has("finish_nodes"))
        o.finish_nodes =
            static_cast<int>(read_integer(c, om.get("finish_nodes"), k("finish_nodes")));
      if (om.has("objective")) o.objective = read_string(c, om.get("objective"), k("objective"));
      optimizer_h_given = om.has("h");
      finish_h_given = om.has("finish_h");
    }
    // The documented defaults of optimizer.h and optimizer.finish_h: the target step when the
    // episode can be re-gridded to it, else the largest multiple of h below it that can.
    if (!optimizer_h_given) s.optimizer.h_ns = fitting_step(s.episode, s.optimizer.h_ns);
    if (!finish_h_given) s.optimizer.finish_h_ns = fitting_step(s.episode, s.optimizer.finish_h_ns);

    if (m.has("uncertainty")) {
      UncertaintySpec& u = s.uncertainty;
      u.enabled = true;
      MapReader um(c, m.get("uncertainty"), "uncertainty",
                   {"k", "Mgl", "Jm", "I", "samples", "seed", "holdout_seed", "holdout_samples",
                    "noise_seeds"});
      const auto spread = [&](const char* name, ParamSpread& p) {
        if (!um.has(name)) return;
        MapReader pm(c, um.get(name), um.key(name), {"rel", "dist"});
        if (pm.has("rel")) p.rel = read_number(c, pm.get("rel"), pm.key("rel"));
        if (pm.has("dist"))
          p.dist =
              static_cast<SpreadKind>(read_choice(c, pm.get("dist"), pm.key("dist"), kSpreads));
      };
      spread("k", u.k);
      spread("Mgl", u.Mgl);
      spread("Jm", u.Jm);
      spread("I", u.I);
      if (um.has("samples"))
        u.samples = static_cast<int>(read_integer(c, um.get("samples"), um.key("samples")));
      if (um.has("seed")) u.seed = read_seed(c, um.get("seed"), um.key("seed"));
      u.holdout_seed = um.has("holdout_seed")
                           ? read_seed(c, um.get("holdout_seed"), um.key("holdout_seed"))
                           : u.seed + 1;
      if (um.has("holdout_samples"))
        u.holdout_samples =
            static_cast<int>(read_integer(c, um.get("holdout_samples"), um.key("holdout_samples")));
      if (um.has("noise_seeds"))
        u.noise_seeds = read_bool(c, um.get("noise_seeds"), um.key("noise_seeds"));
    }

    if (m.has("trace_every"))
      s.trace_every = static_cast<int>(read_integer(c, m.get("trace_every"), "trace_every"));
    if (m.has("trace_max_bytes"))
      s.trace_max_bytes = read_integer(c, m.get("trace_max_bytes"), "trace_max_bytes");
  } catch (const YAML::Exception& e) {
    // Should not happen (every node is type-checked first); keep the one-line contract.
    throw InputError(one_line(where + ": cannot read the scenario: " + e.msg));
  }

  validate(s, use);
  return s;
}

Scenario load_scenario(const std::string& path, Use use) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(one_line(path + ": cannot read the scenario file: no such file"));
  if (fs::is_directory(path, ec))
    throw InputError(one_line(path + ": cannot read the scenario file: it is a directory"));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(one_line(path + ": cannot read the scenario file: cannot open it"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(one_line(path + ": cannot read the scenario file: read error"));
  return parse_scenario(text.str(), path, use);
}

std::int64_t estimated_trace_bytes(const Scenario& s, std::size_t traced_members) {
  const std::int64_t every = std::max(s.trace_every, 1);
  const std::int64_t rows = s.episode.steps / every + 1;
  // steps <= 1e8 and members <= 64 (checked before): no overflow.
  return rows * kTraceRowBytes * static_cast<std::int64_t>(traced_members);
}

void check_trace_size(const Scenario& s, std::size_t traced_members, const std::string& where,
                      const std::string& key) {
  const std::int64_t bytes = estimated_trace_bytes(s, traced_members);
  if (bytes <= s.trace_max_bytes) return;
  // The smallest trace_every n that fits: steps / n + 1 <= max_rows, i.e. steps / n <= r with
  // r = max_rows - 1, i.e. n = steps / (r + 1) + 1.
  const std::int64_t max_rows =
      s.trace_max_bytes / (kTraceRowBytes * static_cast<std::int64_t>(traced_members));
  std::string how;
  if (max_rows >= 2) {
    const std::int64_t n = s.episode.steps / max_rows + 1;
    how = "; write every n-th step with trace_every: " + std::to_string(n) + " (or --trace-every " +
          std::to_string(n) + ") or more, or raise trace_max_bytes";
  } else {
    how = "; raise trace_max_bytes";
  }
  std::ostringstream got;
  got << "an estimated " << std::setprecision(3) << static_cast<double>(bytes) * 1e-9 << " GB ("
      << s.episode.steps / std::max(s.trace_every, 1) + 1 << " rows of ~" << kTraceRowBytes
      << " bytes";
  if (traced_members > 1) got << " in each of " << traced_members << " trace files";
  got << " with h = " << ns_to_s(s.episode.h_ns) << " s, trace_every = " << s.trace_every << ")";
  throw InputError(
      where, key,
      "a trace of at most trace_max_bytes = " + std::to_string(s.trace_max_bytes) + " bytes" + how,
      got.str());
}

void validate(const Scenario& s, Use use) {
  const Ctx c = ctx_of(s);
  const EpisodeSpec& ep = s.episode;

  // The name goes into summary.json, the printed table and the plot titles.
  if (s.name.size() > kMaxNameBytes)
    c.fail("name", kNameExpected, "a name of " + std::to_string(s.name.size()) + " bytes");
  if (const auto p = text_problem(s.name))
    c.fail("name", kNameExpected, "\"" + safe_text(s.name) + "\" (" + *p + ")");

  check_plant(c, ep.plant, "plant");
  check_plant(c, ep.model, "model");
  if (ep.h_ns <= 0) c.fail("h", "a positive step in seconds", ns_to_s(ep.h_ns));
  if (ep.steps < 1)
    c.fail("T", "a positive whole number of steps h", std::to_string(ep.steps) + " steps");
  // An episode of more than 1e8 steps would run for hours: almost certainly a typo.
  if (ep.steps > 100'000'000)
    c.fail("T", "at most 1e8 steps of h", std::to_string(ep.steps) + " steps");
  c.check_range("nodes", ep.nodes, 1, kMaxNodes);
  if (!(std::isfinite(ep.max_substep_s) && ep.max_substep_s > 0))
    c.fail("max_substep", "a positive number of seconds", num(ep.max_substep_s));
  for (double v : ep.x0)
    if (!std::isfinite(v)) c.fail("x0", "4 finite numbers", vec_text(ep.x0, num));

  for (double q : ep.Q)
    if (!(std::isfinite(q) && q >= 0))
      c.fail("cost.Q", "4 non-negative numbers", vec_text(ep.Q, num));
  if (!(std::isfinite(ep.R) && ep.R > 0)) c.fail("cost.R", "a positive number", num(ep.R));
  if (!(std::isfinite(ep.tube_radius) && ep.tube_radius > 0))
    c.fail("metrics.tube_radius", "a positive number", num(ep.tube_radius));
  if (ep.settle_ns < 0) c.fail("metrics.settle_time", "a non-negative time", ns_to_s(ep.settle_ns));

  const auto B = ep.members.size();
  if (B < 1 || B > static_cast<std::size_t>(kMaxMembers))
    c.fail("members", "1 to " + std::to_string(kMaxMembers) + " members",
           std::to_string(B) + " members");
  for (std::size_t m = 0; m < B; ++m) {
    const std::string p = "members[" + std::to_string(m) + "]";
    check_gains(c, ep.members[m].gains, B == 1 ? std::string("gains") : p + ".gains");
    if (ep.members[m].plant) check_plant(c, *ep.members[m].plant, p + ".plant");
    if (ep.members[m].model) check_plant(c, *ep.members[m].model, p + ".model");
  }

  const Disturbances& d = ep.disturbances;
  check_noise(c, d.motor, ep.h_ns, "disturbances.motor_noise");
  check_noise(c, d.link, ep.h_ns, "disturbances.link_noise");
  for (double v : d.sensor_sigma)
    if (!(std::isfinite(v) && v >= 0))
      c.fail("disturbances.sensor_noise", "4 non-negative numbers", vec_text(d.sensor_sigma, num));
  if (d.step.enabled) {
    if (d.step.channel != TorqueChannel::motor && d.step.channel != TorqueChannel::link)
      c.fail("disturbances.step_torque.channel", "one of motor, link",
             std::to_string(static_cast<int>(d.step.channel)));
    if (!std::isfinite(d.step.value))
      c.fail("disturbances.step_torque.value", "a finite number", num(d.step.value));
    if (d.step.start_ns < 0 || d.step.start_ns % ep.h_ns != 0)
      c.fail("disturbances.step_torque.time",
             "a non-negative whole number of steps h = " + ns_to_s(ep.h_ns) + " s",
             ns_to_s(d.step.start_ns));
  }

  const ReferenceSpec& r = ep.reference;
  if (r.kind == ReferenceKind::sines) {
    if (r.terms.empty()) c.fail("reference.terms", "at least 1 sine term", "none");
    if (!std::isfinite(r.offset)) c.fail("reference.offset", "a finite number", num(r.offset));
    for (std::size_t i = 0; i < r.terms.size(); ++i) {
      const SineTerm& t = r.terms[i];
      if (!(std::isfinite(t.amplitude) && std::isfinite(t.omega) && std::isfinite(t.phase)))
        c.fail("reference.terms[" + std::to_string(i) + "]", "finite amplitude, omega and phase",
               "{amplitude: " + num(t.amplitude) + ", omega: " + num(t.omega) +
                   ", phase: " + num(t.phase) + "}");
    }
  } else if (r.kind == ReferenceKind::rest_to_rest) {
    if (!std::isfinite(r.from)) c.fail("reference.from", "a finite number", num(r.from));
    if (!std::isfinite(r.to)) c.fail("reference.to", "a finite number", num(r.to));
    if (r.duration_ns <= 0)
      c.fail("reference.duration", "a positive time in seconds", ns_to_s(r.duration_ns));
  } else if (r.kind != ReferenceKind::paper) {
    c.fail("reference.type", "one of paper, sines, rest_to_rest",
           std::to_string(static_cast<int>(r.kind)));
  }

  if (!(std::isfinite(s.continuous.rtol) && s.continuous.rtol > 0))
    c.fail("continuous.rtol", "a positive number", num(s.continuous.rtol));
  if (!(std::isfinite(s.continuous.atol) && s.continuous.atol > 0))
    c.fail("continuous.atol", "a positive number", num(s.continuous.atol));
  c.check_at_least("continuous.max_steps", s.continuous.max_steps, 1);

  const DdsConfig& dds = s.dds;
  c.check_range("dds.domain", dds.domain_id, 0, kMaxDomain);
  c.check_range("dds.lanes", dds.lanes, 1, kMaxLanes);
  check_choice(c, dds.transport, kTransports, "dds.transport");
  if (!dds.profile.empty()) {
    std::error_code ec;
    // "FILE#NAME" names a participant profile inside FILE (as the node flag --profile does).
    const std::string file = dds.profile.substr(0, dds.profile.rfind('#'));
    if (!std::filesystem::is_regular_file(file, ec))
      c.fail("dds.profile", "an existing Fast DDS XML profile file (or \"\")",
             "\"" + dds.profile + "\", which does not exist");
  }
  if (!dds.security.empty() && !std::filesystem::is_directory(dds.security))
    c.fail("dds.security", "a directory made by `fjr security init DIR` (or \"\")",
           "\"" + dds.security + "\", which is not a directory");
  if (const auto p = network_problem(dds.network))
    c.fail("dds.network." + p->key, p->expected, p->got);
  if (!dds.profile.empty() && dds.transport != "shm+udp")
    c.fail("dds.transport", "no transport with dds.profile (the profile sets the transports)",
           "\"" + dds.transport + "\"");
  if (!dds.profile.empty() && dds.network.any())
    c.fail("dds.network", "no network settings with dds.profile (the profile sets them)", "both");
  for (std::size_t i = 0; i < dds.external.size(); ++i) {
    const std::string& r = dds.external[i];
    if (r != "plant" && r != "reference" && r != "controller")
      c.fail("dds.external", "a list of roles (plant, reference, controller)", "\"" + r + "\"");
    for (std::size_t j = 0; j < i; ++j)
      if (dds.external[j] == r)
        c.fail("dds.external", "each role at most once", "\"" + r + "\" twice");
  }
  if (!(std::isfinite(dds.ready_timeout_s) && dds.ready_timeout_s > 0))
    c.fail("dds.ready_timeout", "a positive number of seconds", num(dds.ready_timeout_s));
  if (dds.ready_timeout_s > kMaxWaitS)
    c.fail("dds.ready_timeout", kWaitBound, num(dds.ready_timeout_s));
  if (!(std::isfinite(dds.step_timeout_s) && dds.step_timeout_s > 0))
    c.fail("dds.step_timeout", "a positive number of seconds", num(dds.step_timeout_s));
  if (dds.step_timeout_s > kMaxWaitS)
    c.fail("dds.step_timeout", kWaitBound, num(dds.step_timeout_s));

  const PacingSpec& pc = s.episode.pacing;
  if (!(std::isfinite(pc.rtf) && pc.rtf > 0 && pc.rtf <= 1000))
    c.fail("pacing.rtf", "a real-time factor in (0, 1000]", num(pc.rtf));
  if (static_cast<double>(pc.watchdog_ns) * 1e-9 > kMaxWaitS)
    c.fail("pacing.watchdog", kWaitBound, ns_to_s(pc.watchdog_ns));
  if (pc.mode == PacingMode::realtime) {
    // The plant's clock: step k starts at t0 + k h / rtf, and waits up to the watchdog.
    const double wall_s = realtime_wall_s(s.episode, pc.rtf);
    if (!(wall_s <= kMaxRealtimeWallS))
      c.fail("pacing.rtf", kRealtimeWallBound, rtf_text(pc.rtf, wall_s));
    if (pc.watchdog_ns == 0 && 10.0 * static_cast<double>(ep.h_ns) * 1e-9 > kMaxWaitS)
      c.fail("pacing.watchdog", std::string(kWaitBound) + " (its default 10 h is longer: set it)",
             "the default 10 h = " + num(10.0 * static_cast<double>(ep.h_ns) * 1e-9) + " s");
  }
  // The deadline is a wall-clock budget per step, so it only binds a paced (real-time) run; in
  // lock-step it must merely be positive (a tiny h with the default deadline is fine).
  if (pc.deadline_ns <= 0 ||
      (pc.mode == PacingMode::realtime && pc.deadline_ns > pc.period_ns(s.episode.h_ns)))
    c.fail("pacing.deadline",
           "a positive time no longer than the wall-clock step h / rtf = " +
               ns_to_s(pc.period_ns(s.episode.h_ns)) + " s",
           ns_to_s(pc.deadline_ns));
  if (pc.watchdog_ns != 0 && pc.watchdog_ns < pc.deadline_ns)
    c.fail("pacing.watchdog", "at least pacing.deadline = " + ns_to_s(pc.deadline_ns) + " s",
           ns_to_s(pc.watchdog_ns));
  if (!std::isfinite(pc.safe_torque))
    c.fail("pacing.safe_torque", "a finite torque in N m", num(pc.safe_torque));
  // ---- begin issue 24: pacing.scheduling and pacing.spin_us
  {
    const SchedulingSpec& sc = pc.scheduling;
    if (sc.policy == SchedPolicy::other && sc.priority != 0)
      c.fail("pacing.scheduling.priority", "0 (or no priority) with policy other",
             std::to_string(sc.priority));
    if (sc.policy != SchedPolicy::other &&
        (sc.priority < kMinRtPriority || sc.priority > kMaxRtPriority))
      c.fail("pacing.scheduling.priority",
             std::string("an integer in [1, 99] with policy ") + to_string(sc.policy),
             sc.priority == 0 ? std::string("none") : std::to_string(sc.priority));
    if (pc.spin_ns > 0 && pc.spin_ns >= pc.period_ns(s.episode.h_ns))
      c.fail("pacing.spin_us",
             "a spin shorter than the wall-clock step h / rtf = " +
                 ns_to_s(pc.period_ns(s.episode.h_ns)) + " s",
             std::to_string(pc.spin_ns / 1000) + " us");
  }
  // ---- end issue 24

  const UncertaintySpec& u = s.uncertainty;
  if (u.enabled) {
    const auto spread = [&](const char* name, const ParamSpread& p) {
      // uniform: 1 + rel xi >= 1 - rel > 0; normal (|xi| <= 3): 1 - 3 rel > 0
      const double max_rel = p.dist == SpreadKind::uniform ? 1.0 : 1.0 / 3.0;
      if (!(std::isfinite(p.rel) && p.rel >= 0 && p.rel < max_rel))
        c.fail(std::string("uncertainty.") + name + ".rel",
               std::string("a relative spread >= 0 and below ") +
                   (p.dist == SpreadKind::uniform ? "1 (uniform)" : "1/3 (normal, |xi| <= 3)"),
               num(p.rel));
    };
    spread("k", u.k);
    spread("Mgl", u.Mgl);
    spread("Jm", u.Jm);
    spread("I", u.I);
    c.check_range("uncertainty.samples", u.samples, 1, kMaxMembers);
    c.check_range("uncertainty.holdout_samples", u.holdout_samples, 1, kMaxMembers);
    if (ep.members.size() != 1)
      c.fail("uncertainty", "a scenario with one member (its gains are run on every sampled plant)",
             std::to_string(ep.members.size()) + " members");
  }

  c.check_at_least("trace_every", s.trace_every, 1);
  if (s.trace_max_bytes < 1)
    c.fail("trace_max_bytes", "a positive number of bytes", std::to_string(s.trace_max_bytes));
  check_trace_size(s, 1, c.where, "trace_max_bytes");

  // The optimizer section: read by `fjr optimize` only.
  if (use != Use::run) {
    const OptimizerConfig& o = s.optimizer;
    check_choice(c, o.algorithm, kAlgorithms, "optimizer.algorithm");
    check_choice(c, o.gradient, kGradients, "optimizer.gradient");
    check_choice(c, o.finish, kFinish, "optimizer.finish");
    check_choice(c, o.precondition, kPreconditions, "optimizer.precondition");
    if (!(std::isfinite(o.fd_step) && o.fd_step > 0))
      c.fail("optimizer.fd_step", "a positive number", num(o.fd_step));
    c.check_at_least("optimizer.max_evals", o.max_evals, 1);
    c.check_at_least("optimizer.restarts", o.restarts, 0);
    if (!(std::isfinite(o.ftol_rel) && o.ftol_rel >= 0))
      c.fail("optimizer.ftol_rel", "a non-negative number", num(o.ftol_rel));
    if (!(std::isfinite(o.xtol_rel) && o.xtol_rel >= 0))
      c.fail("optimizer.xtol_rel", "a non-negative number", num(o.xtol_rel));
    c.check_range("optimizer.nodes", o.nodes, 1, kMaxNodes);
    if (!(std::isfinite(o.max_substep_s) && o.max_substep_s > 0))
      c.fail("optimizer.max_substep", "a positive number of seconds", num(o.max_substep_s));
    // The optimiser's episodes are the scenario's on its grid: the same disturbance (see
    // regrid_problem).
    if (const std::string p = regrid_problem(s.episode, o.h_ns); !p.empty())
      c.fail("optimizer.h", p, num(static_cast<double>(o.h_ns) * 1e-9));
    c.check_range("optimizer.finish_nodes", o.finish_nodes, 1, kMaxNodes);
    if (const std::string p = regrid_problem(s.episode, o.finish_h_ns);
        o.finish == "polish" && !p.empty())
      c.fail("optimizer.finish_h", p, num(static_cast<double>(o.finish_h_ns) * 1e-9));
    if (!objective_of(o.objective))
      c.fail("optimizer.objective", "one of nominal, mean, worst, cvar:ALPHA (0 < ALPHA <= 1)",
             "\"" + o.objective + "\"");
    if (o.objective != "nominal" && !s.uncertainty.enabled)
      c.fail("optimizer.objective",
             "nominal without an uncertainty: section (the plants to take the " + o.objective +
                 " over)",
             "\"" + o.objective + "\"");
    if (o.lower) check_gains(c, *o.lower, "optimizer.lower");
    if (o.upper) check_gains(c, *o.upper, "optimizer.upper");
    if (o.lower && o.upper)
      for (std::size_t i = 0; i < 4; ++i)
        if (!((*o.lower)[i] < (*o.upper)[i]))
          c.fail(
              "optimizer.lower",
              "bounds below optimizer.upper = " + vec_text(*o.upper, num) + " in every component",
              vec_text(*o.lower, num));
  }
}

Hold parse_hold(const std::string& text, const std::string& where, const std::string& key) {
  if (text == "zoh") return Hold::zoh;
  if (text == "affine") return Hold::affine;
  throw InputError(where, key, kHoldWords, "\"" + text + "\"");
}

Gains parse_gains(const std::string& text) {
  const char* where = "command line";
  const char* expected = "four finite numbers a,b,c,d";
  std::vector<std::string> parts;
  std::string cur;
  for (char ch : text) {
    if (ch == ',') {
      parts.push_back(cur);
      cur.clear();
    } else if (ch != ' ' && ch != '\t') {
      cur += ch;
    }
  }
  parts.push_back(cur);
  if (parts.size() != 4) throw InputError(where, "--gains", expected, "\"" + text + "\"");
  Gains g{};
  for (std::size_t i = 0; i < 4; ++i) {
    auto v = scalar_to_double(parts[i]);
    if (!v || !std::isfinite(*v)) throw InputError(where, "--gains", expected, "\"" + text + "\"");
    g[i] = *v;
  }
  return g;
}

void apply_overrides(Scenario& s, const Overrides& o, Use use) {
  const Ctx c{"command line"};
  Scenario t = s;  // all or nothing
  EpisodeSpec& ep = t.episode;
  if (o.gains) {
    for (double v : *o.gains)
      if (!std::isfinite(v)) c.fail("--gains", "four finite numbers", vec_text(*o.gains, num));
    for (auto& m : ep.members) m.gains = *o.gains;
  }
  if (o.R) {
    if (!(std::isfinite(*o.R) && *o.R > 0)) c.fail("--R", "a positive number", num(*o.R));
    ep.R = *o.R;
  }
  if (o.h) {
    auto h_ns = to_ns(*o.h);
    if (!h_ns || *h_ns <= 0)
      c.fail("--h", "a positive step in seconds that is a whole number of nanoseconds", num(*o.h));
    // T stays what it was; the noise holds and the step-torque time must stay whole steps.
    const std::string problem = regrid_problem(ep, *h_ns);
    if (!problem.empty()) c.fail("--h", problem, num(*o.h));
    ep = regridded(ep, *h_ns);
  }
  if (o.hold) ep.hold = *o.hold;
  if (o.seed)
    for (std::size_t m = 0; m < ep.members.size(); ++m) ep.members[m].seed = *o.seed + m;
  if (o.nodes) {
    c.check_range("--nodes", *o.nodes, 1, kMaxNodes);
    ep.nodes = *o.nodes;
  }
  if (o.domain_id) {
    c.check_range("--domain", *o.domain_id, 0, kMaxDomain);
    t.dds.domain_id = *o.domain_id;
  }
  if (o.realtime_rtf) {
    if (!(std::isfinite(*o.realtime_rtf) && *o.realtime_rtf > 0 && *o.realtime_rtf <= 1000))
      c.fail("--realtime", "a real-time factor in (0, 1000]", num(*o.realtime_rtf));
    ep.pacing.mode = PacingMode::realtime;
    ep.pacing.rtf = *o.realtime_rtf;
  }
  if (o.lanes) {
    c.check_range("--lanes", *o.lanes, 1, kMaxLanes);
    t.dds.lanes = *o.lanes;
  }
  if (o.trace_every) {
    c.check_at_least("--trace-every", *o.trace_every, 1);
    t.trace_every = *o.trace_every;
  }
  if (o.realtime_rtf && !(realtime_wall_s(t.episode, *o.realtime_rtf) <= kMaxRealtimeWallS))
    c.fail("--realtime", kRealtimeWallBound,
           rtf_text(*o.realtime_rtf, realtime_wall_s(t.episode, *o.realtime_rtf)));
  validate(t, use);
  s = std::move(t);
}

std::string resolved_yaml(const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  std::ostringstream y;
  y << "# The scenario with every default and override filled in (from " << yaml_quote(s.path)
    << ").\n";
  y << "name: " << yaml_quote(s.name) << "\n";
  y << "T: " << ns_to_s(ep.steps * ep.h_ns) << "\n";
  y << "h: " << ns_to_s(ep.h_ns) << "\n";
  y << "hold: " << (ep.hold == Hold::affine ? "affine" : "zoh") << "\n";
  y << "nodes: " << ep.nodes << "\n";
  y << "max_substep: " << num17(ep.max_substep_s) << "\n";
  y << "x0: " << vec_text(ep.x0, num17) << "\n";
  y << "plant: " << plant_text(ep.plant) << "\n";
  y << "model: " << plant_text(ep.model) << "\n";

  const ReferenceSpec& r = ep.reference;
  switch (r.kind) {
    case ReferenceKind::sines: {
      y << "reference:\n  type: sines\n  offset: " << num17(r.offset)
        << "\n  terms:" << (r.terms.empty() ? " []\n" : "\n");
      for (const SineTerm& t : r.terms)
        y << "    - {amplitude: " << num17(t.amplitude) << ", omega: " << num17(t.omega)
          << ", phase: " << num17(t.phase) << "}\n";
      break;
    }
    case ReferenceKind::rest_to_rest:
      y << "reference: {type: rest_to_rest, from: " << num17(r.from) << ", to: " << num17(r.to)
        << ", start: " << ns_to_s(r.start_ns) << ", duration: " << ns_to_s(r.duration_ns) << "}\n";
      break;
    default:
      y << "reference: {type: paper}\n";
      break;
  }
  y << "cost: {Q: " << vec_text(ep.Q, num17) << ", R: " << num17(ep.R) << "}\n";
  y << "metrics: {tube_radius: " << num17(ep.tube_radius)
    << ", settle_time: " << ns_to_s(ep.settle_ns) << "}\n";

  y << "members:" << (ep.members.empty() ? " []\n" : "\n");
  for (const MemberSpec& m : ep.members) {
    y << "  - gains: " << vec_text(m.gains, num17) << "\n";
    y << "    seed: " << m.seed << "\n";
    if (m.plant) y << "    plant: " << plant_text(*m.plant) << "\n";
    if (m.model) y << "    model: " << plant_text(*m.model) << "\n";
  }

  const Disturbances& d = ep.disturbances;
  y << "disturbances:\n";
  y << "  motor_noise: {sigma: " << num17(d.motor.sigma) << ", hold: " << ns_to_s(d.motor.hold_ns)
    << "}\n";
  y << "  link_noise: {sigma: " << num17(d.link.sigma) << ", hold: " << ns_to_s(d.link.hold_ns)
    << "}\n";
  y << "  sensor_noise: " << vec_text(d.sensor_sigma, num17) << "\n";
  y << "  step_torque: {enabled: " << (d.step.enabled ? "true" : "false")
    << ", channel: " << (d.step.channel == TorqueChannel::link ? "link" : "motor")
    << ", value: " << num17(d.step.value) << ", time: " << ns_to_s(d.step.start_ns) << "}\n";

  y << "continuous: {rtol: " << num17(s.continuous.rtol) << ", atol: " << num17(s.continuous.atol)
    << ", max_steps: " << s.continuous.max_steps << "}\n";
  const DdsConfig& dds = s.dds;
  y << "dds:\n  domain: " << dds.domain_id << "\n  profile: " << yaml_quote(dds.profile)
    << "\n  transport: " << yaml_quote(dds.transport)
    << "\n  data_sharing: " << (dds.data_sharing ? "true" : "false")
    << "\n  ready_timeout: " << num17(dds.ready_timeout_s)
    << "\n  step_timeout: " << num17(dds.step_timeout_s) << "\n  lanes: " << dds.lanes
    << "\n  observers: " << dds.observers << "\n";
  if (!dds.security.empty()) y << "  security: " << yaml_quote(dds.security) << "\n";
  auto list = [](const std::vector<std::string>& v) {
    std::string t = "[";
    for (std::size_t i = 0; i < v.size(); ++i) t += (i ? ", " : "") + yaml_quote(v[i]);
    return t + "]";
  };
  const NetworkOptions& n = dds.network;
  y << "  network:\n    interfaces: " << list(n.interfaces) << "\n    peers: " << list(n.peers)
    << "\n    discovery_server: " << yaml_quote(n.discovery_server)
    << "\n    multicast: " << (n.multicast ? "true" : "false")
    << "\n    max_participants_per_host: " << n.max_participants_per_host << "\n";
  y << "  external: " << list(dds.external) << "\n";
  const OptimizerConfig& o = s.optimizer;
  y << "optimizer:\n  algorithm: " << yaml_quote(o.algorithm)
    << "\n  gradient: " << yaml_quote(o.gradient) << "\n  fd_step: " << num17(o.fd_step)
    << "\n  max_evals: " << o.max_evals << "\n  ftol_rel: " << num17(o.ftol_rel)
    << "\n  xtol_rel: " << num17(o.xtol_rel) << "\n  restarts: " << o.restarts << "\n";
  if (o.lower) y << "  lower: " << vec_text(*o.lower, num17) << "\n";
  if (o.upper) y << "  upper: " << vec_text(*o.upper, num17) << "\n";
  y << "  hold: " << hold_word(o.hold) << "\n  h: " << num17(static_cast<double>(o.h_ns) * 1e-9)
    << "\n  nodes: " << o.nodes << "\n  max_substep: " << num17(o.max_substep_s) << "\n";
  y << "  precondition: " << yaml_quote(o.precondition) << "\n";
  y << "  finish: " << yaml_quote(o.finish)
    << "\n  finish_h: " << num17(static_cast<double>(o.finish_h_ns) * 1e-9)
    << "\n  finish_nodes: " << o.finish_nodes << "\n";
  y << "  objective: " << yaml_quote(o.objective) << "\n";
  if (const UncertaintySpec& u = s.uncertainty; u.enabled) {
    const auto spread = [&](const char* name, const ParamSpread& p) {
      y << "  " << name << ": {rel: " << num17(p.rel)
        << ", dist: " << (p.dist == SpreadKind::normal ? "normal" : "uniform") << "}\n";
    };
    y << "uncertainty:\n";
    spread("k", u.k);
    spread("Mgl", u.Mgl);
    spread("Jm", u.Jm);
    spread("I", u.I);
    y << "  samples: " << u.samples << "\n  seed: " << u.seed
      << "\n  holdout_seed: " << u.holdout_seed << "\n  holdout_samples: " << u.holdout_samples
      << "\n  noise_seeds: " << (u.noise_seeds ? "true" : "false") << "\n";
  }
  y << "trace_every: " << s.trace_every << "\n";
  y << "trace_max_bytes: " << s.trace_max_bytes << "\n";
  const PacingSpec& pc = ep.pacing;
  y << "pacing: {mode: " << (pc.mode == PacingMode::realtime ? "realtime" : "lockstep")
    << ", rtf: " << num17(pc.rtf) << ", deadline: " << ns_to_s(pc.deadline_ns)
    << ", on_miss: " << to_string(pc.on_miss);
  if (pc.watchdog_ns > 0) y << ", watchdog: " << ns_to_s(pc.watchdog_ns);
  y << ", safe_torque: " << num17(pc.safe_torque);
  // ---- begin issue 24
  if (pc.spin_ns > 0) y << ", spin_us: " << pc.spin_ns / 1000;
  if (pc.scheduling.requested()) {
    y << ", scheduling: {policy: " << to_string(pc.scheduling.policy)
      << ", priority: " << pc.scheduling.priority << ", cpu: [";
    for (std::size_t i = 0; i < pc.scheduling.cpus.size(); ++i)
      y << (i ? ", " : "") << pc.scheduling.cpus[i];
    y << "], lock_memory: " << (pc.scheduling.lock_memory ? "true" : "false") << "}";
  }
  // ---- end issue 24
  y << "}\n";
  return y.str();
}

std::optional<ObjectiveKind> objective_of(const std::string& text) {
  if (text == "nominal") return ObjectiveKind{ObjectiveKind::nominal, 1.0};
  if (text == "mean") return ObjectiveKind{ObjectiveKind::mean, 1.0};
  if (text == "worst") return ObjectiveKind{ObjectiveKind::worst, 0.0};
  if (text.rfind("cvar:", 0) == 0) {
    const auto a = scalar_to_double(text.substr(5));
    if (a && std::isfinite(*a) && *a > 0 && *a <= 1) return ObjectiveKind{ObjectiveKind::cvar, *a};
  }
  return std::nullopt;
}

double aggregate_J(const ObjectiveKind& k, const std::vector<double>& J) {
  if (J.empty()) return std::numeric_limits<double>::quiet_NaN();
  for (double v : J)
    if (!std::isfinite(v)) return std::numeric_limits<double>::quiet_NaN();
  if (k.kind == ObjectiveKind::nominal || k.kind == ObjectiveKind::mean) {
    double sum = 0.0;  // (1/N) sum_j J_j, in sample order
    for (double v : J) sum += v;
    return sum / static_cast<double>(J.size());
  }
  std::vector<double> sorted = J;
  std::sort(sorted.begin(), sorted.end());
  if (k.kind == ObjectiveKind::worst) return sorted.back();  // max_j J_j
  // CVaR: the mean of the m = ceil(alpha N) largest, summed in ascending order.
  const auto n = sorted.size();
  const auto m = std::min<std::size_t>(
      n, std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(k.alpha * n - 1e-12))));
  double sum = 0.0;
  for (std::size_t i = n - m; i < n; ++i) sum += sorted[i];
  return sum / static_cast<double>(m);
}

EpisodeSpec sampled_episode(const Scenario& s, std::uint64_t seed, int n) {
  EpisodeSpec e = s.episode;
  const MemberSpec proto = e.members.at(0);
  const PlantParams nominal = e.plant_of(0);
  e.members.clear();
  for (int j = 0; j < n; ++j) {
    MemberSpec m = proto;
    m.plant = sample_plant(s.uncertainty, nominal, seed, static_cast<std::uint32_t>(j));
    m.model = proto.model.value_or(e.model);  // the controller keeps the nominal model
    if (s.uncertainty.noise_seeds) m.seed = sample_noise_seed(seed, static_cast<std::uint32_t>(j));
    e.members.push_back(m);
  }
  return e;
}

namespace {

// A scalar as the user would write it: a number in its shortest round-trip form, else the text.
std::string scalar_text(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (!n.IsScalar()) {
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
  }
  const std::string s = n.Scalar();
  double v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec == std::errc() && end == s.data() + s.size() && std::isfinite(v)) {
    char b[32];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
  }
  return s;
}

std::optional<YamlDifference> yaml_diff(const YAML::Node& a, const YAML::Node& b,
                                        const std::string& key) {
  const auto differ = [&] { return YamlDifference{key, scalar_text(a), scalar_text(b)}; };
  if (!a.IsDefined() || !b.IsDefined())
    return a.IsDefined() == b.IsDefined() ? std::nullopt : std::optional(differ());
  if (a.Type() != b.Type()) return differ();
  if (a.IsMap()) {
    for (const auto& kv : a) {
      const std::string k = kv.first.as<std::string>();
      const std::string sub = key.empty() ? k : key + "." + k;
      if (auto d = yaml_diff(kv.second, b[k], sub)) return d;
    }
    for (const auto& kv : b) {
      const std::string k = kv.first.as<std::string>();
      if (!a[k])
        return YamlDifference{key.empty() ? k : key + "." + k, "nothing", scalar_text(kv.second)};
    }
    return std::nullopt;
  }
  if (a.IsSequence()) {
    const std::size_t n = std::max(a.size(), b.size());
    for (std::size_t i = 0; i < n; ++i)
      if (auto d = yaml_diff(a[i], b[i], key + "[" + std::to_string(i) + "]")) return d;
    return std::nullopt;
  }
  if (a.IsScalar() && scalar_text(a) != scalar_text(b)) return differ();
  return std::nullopt;
}

}  // namespace

std::optional<YamlDifference> first_yaml_difference(const std::string& a, const std::string& b,
                                                    const std::string& where_a) {
  YAML::Node na, nb;
  try {
    na = YAML::Load(a);
  } catch (const YAML::Exception& e) {
    throw InputError(where_a + ": not YAML (" + e.what() + ")");
  }
  nb = YAML::Load(b);
  return yaml_diff(na, nb, "");
}

}  // namespace fjr
