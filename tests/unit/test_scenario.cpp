// Scenario files: the paper's files load with their values, the resolved form round-trips,
// command-line overrides apply, and bad input gives one InputError naming the file and the key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "fjr/config/overrides.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/config/resolved.hpp"
#include "fjr/config/validate.hpp"
#include "fjr/core/names.hpp"
#include "fjr/core/time_grid.hpp"

namespace fs = std::filesystem;
using namespace fjr;

namespace {

const std::string kScenarios = std::string(FJR_SOURCE_ROOT) + "/scenarios/";
const Gains kR10{3.28, -703.66, 1416.4, 25.2};
const Gains kR01{4.16, -979.04, 1020.5, 146.99};

// A per-process scratch directory (tests may run in parallel processes).
const fs::path& scratch() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("fjr_test_scenario_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

std::string write_file(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p.string();
}

struct ScratchCleaner : ::testing::Environment {
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(scratch(), ec);
  }
};
const auto* const kCleaner = ::testing::AddGlobalTestEnvironment(new ScratchCleaner);

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not an InputError: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no InputError thrown";
  return "";
}

void expect_paper_common(const Scenario& s) {
  const EpisodeSpec& ep = s.episode;
  EXPECT_EQ(ep.plant, (PlantParams{31.0, 0.8, 0.004, 0.031, 1.0}));
  EXPECT_EQ(ep.model, ep.plant);
  EXPECT_EQ(ep.x0, (Vec4{0, 0, 0, 0}));
  EXPECT_EQ(ep.Q, (Vec4{1, 0.01, 0.01, 0.01}));
  EXPECT_EQ(ep.reference.kind, ReferenceKind::paper);
  EXPECT_EQ(ep.tube_radius, 0.01);
  EXPECT_EQ(ep.settle_ns, 3'000'000'000);
  EXPECT_EQ(ep.max_substep_s, EpisodeSpec{}.max_substep_s);  // the files use the default
  EXPECT_EQ(ep.steps * ep.h_ns, 7'000'000'000);
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// The scenario files of the repository.

TEST(Scenario, PaperR10Loads) {
  const Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  const EpisodeSpec& ep = s.episode;
  expect_paper_common(s);
  EXPECT_EQ(s.name, "paper_r10");
  EXPECT_EQ(ep.h_ns, 1'000'000);
  EXPECT_EQ(ep.steps, 7000);
  EXPECT_EQ(ep.hold, Hold::zoh);
  EXPECT_EQ(ep.nodes, 2);
  EXPECT_EQ(ep.R, 10.0);
  ASSERT_EQ(ep.members.size(), 1u);
  EXPECT_EQ(ep.members[0].gains, kR10);
  EXPECT_EQ(ep.members[0].seed, 1u);
  EXPECT_FALSE(ep.members[0].plant.has_value());
  EXPECT_EQ(ep.disturbances, Disturbances{});
}

TEST(Scenario, PaperR01Loads) {
  const Scenario s = load_scenario(kScenarios + "paper_r0.1.yaml");
  expect_paper_common(s);
  EXPECT_EQ(s.name, "paper_r0.1");
  EXPECT_EQ(s.episode.R, 0.1);
  EXPECT_EQ(s.episode.h_ns, 1'000'000);
  EXPECT_EQ(s.episode.hold, Hold::zoh);
  ASSERT_EQ(s.episode.members.size(), 1u);
  EXPECT_EQ(s.episode.members[0].gains, kR01);
}

TEST(Scenario, AffineTenMillisecondsLoads) {
  const Scenario s = load_scenario(kScenarios + "paper_r10_affine_10ms.yaml");
  expect_paper_common(s);
  EXPECT_EQ(s.episode.hold, Hold::affine);
  EXPECT_EQ(s.episode.h_ns, 10'000'000);
  EXPECT_EQ(s.episode.steps, 700);
  EXPECT_EQ(s.episode.nodes, 6);
  EXPECT_EQ(s.episode.members[0].gains, kR10);
}

TEST(Scenario, NoiseLoads) {
  const Scenario s = load_scenario(kScenarios + "paper_r10_noise.yaml");
  expect_paper_common(s);
  EXPECT_EQ(s.episode.disturbances.motor.sigma, 0.1);
  EXPECT_EQ(s.episode.disturbances.motor.hold_ns, 1'000'000);
  EXPECT_EQ(s.episode.disturbances.link.sigma, 0.0);
  EXPECT_EQ(s.episode.members[0].seed, 7u);
}

TEST(Scenario, EnsembleLoads) {
  const Scenario s = load_scenario(kScenarios + "ensemble9.yaml");
  expect_paper_common(s);
  ASSERT_EQ(s.episode.members.size(), 9u);
  EXPECT_EQ(s.episode.members[0].gains, kR10);
  for (std::size_t m = 0; m < 9; ++m) {
    EXPECT_EQ(s.episode.members[m].seed, 1u + m);
    int differing = 0;
    for (int i = 0; i < 4; ++i) differing += s.episode.members[m].gains[i] != kR10[i];
    EXPECT_EQ(differing, m == 0 ? 0 : 1) << "member " << m;
  }
}

TEST(Scenario, EveryRepositoryFileLoadsAndRoundTrips) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(kScenarios)) {
    if (e.path().extension() != ".yaml") continue;
    ++n;
    SCOPED_TRACE(e.path().string());
    const Scenario s = load_scenario(e.path().string());
    const Scenario back = parse_scenario(resolved_yaml(s), "resolved.yaml");
    EXPECT_EQ(back.episode, s.episode);
    EXPECT_EQ(back.name, s.name);
  }
  EXPECT_GE(n, 5);
}

// ------------------------------------------------------------------------------------------------
// Defaults, inheritance, time conversion.

TEST(Scenario, EmptyDocumentIsAllDefaults) {
  const Scenario s = parse_scenario("", "nothing.yaml");
  EXPECT_EQ(s.episode, EpisodeSpec{});
  EXPECT_EQ(s.name, "nothing");
  EXPECT_EQ(s.trace_every, 1);
  EXPECT_EQ(s.dds.domain_id, 42);
  EXPECT_EQ(s.optimizer.algorithm, "LD_LBFGS");
  EXPECT_EQ(s.continuous.rtol, 1e-10);
}

TEST(Scenario, ModelAndMemberParametersInherit) {
  const Scenario s = parse_scenario(R"(
plant: {k: 30, I: 0.03}
model: {Mgl: 0.7}
gains: [1, 2, 3, 4]
seed: 10
members:
  - {}
  - {gains: [5, 6, 7, 8], seed: 3, plant: {Jm: 0.005}, model: {k: 29}}
)",
                                    "inherit.yaml");
  const EpisodeSpec& ep = s.episode;
  EXPECT_EQ(ep.plant, (PlantParams{30, 0.8, 0.004, 0.03, 1}));
  EXPECT_EQ(ep.model, (PlantParams{30, 0.7, 0.004, 0.03, 1}));
  ASSERT_EQ(ep.members.size(), 2u);
  EXPECT_EQ(ep.members[0].gains, (Gains{1, 2, 3, 4}));
  EXPECT_EQ(ep.members[0].seed, 10u);
  EXPECT_FALSE(ep.members[0].plant);
  EXPECT_EQ(ep.members[1].gains, (Gains{5, 6, 7, 8}));
  EXPECT_EQ(ep.members[1].seed, 3u);
  EXPECT_EQ(*ep.members[1].plant, (PlantParams{30, 0.8, 0.005, 0.03, 1}));
  EXPECT_EQ(*ep.members[1].model, (PlantParams{29, 0.7, 0.004, 0.03, 1}));
  EXPECT_EQ(ep.plant_of(1).Jm, 0.005);
  EXPECT_EQ(ep.model_of(0).Mgl, 0.7);
}

TEST(Scenario, TimesAreWholeNanoseconds) {
  Scenario s = parse_scenario("T: 2.5\nh: 0.0005\n", "t.yaml");
  EXPECT_EQ(s.episode.h_ns, 500'000);
  EXPECT_EQ(s.episode.steps, 5000);
  s = parse_scenario("T: 0.3\nh: 0.1\n", "t.yaml");  // 0.3/0.1 is not 3 in doubles; in ns it is
  EXPECT_EQ(s.episode.steps, 3);
  s = parse_scenario("T: 7\nh: 1.0e-3\nmetrics: {settle_time: 2.25}\n", "t.yaml");
  EXPECT_EQ(s.episode.settle_ns, 2'250'000'000);
}

// ------------------------------------------------------------------------------------------------
// resolved_yaml

TEST(Scenario, ResolvedYamlRoundTripsEverything) {
  const std::string profile = write_file("profile_rt.xml", "<profiles/>\n");
  const std::string text =
      R"(
name: "every: thing \"quoted\""
T: 3.3
h: 0.0011
hold: affine
nodes: 5
max_substep: 2.5e-5
x0: [0.1, -0.2, 0.30000000000000004, 1e-17]
plant: {k: 30.1, Mgl: 0.0, Jm: 0.0041, I: 0.0309, gravity_sign: -1}
model: {k: 31.7}
reference: {type: sines, offset: 0.3333333333333333, terms: [{amplitude: 0.5, omega: 1.1, phase: 1.5707963267948966}, {amplitude: 0.25, omega: 3}]}
cost: {Q: [1, 0.1, 0.001, 0], R: 0.7}
metrics: {tube_radius: 0.02, settle_time: 1.1}
members:
  - {gains: [3.28, -703.66, 1416.4, 25.2], seed: 18446744073709551615}
  - {gains: [0.1, 0.2, 0.3, 0.4], plant: {k: 29}, model: {I: 0.04}}
  - {gains: [1e-300, -5e300, 2.2250738585072014e-308, 4.9406564584124654e-324]}
disturbances:
  motor_noise: {sigma: 0.1, hold: 0.0022}
  link_noise: {sigma: 0.05, hold: 0.0011}
  sensor_noise: [0.001, 0, 0.002, 0]
  step_torque: {channel: link, value: -0.5, time: 1.1}
continuous: {rtol: 1.0e-9, atol: 1.0e-11, max_steps: 5000}
dds: {domain: 7, profile: ")" +
      profile +
      R"(", transport: shm+udp, data_sharing: false, ready_timeout: 2.5, step_timeout: 0.75, lanes: 3}
optimizer: {algorithm: LN_BOBYQA, gradient: forward, fd_step: 1e-7, max_evals: 10, ftol_rel: 0, xtol_rel: 1e-8, restarts: 0, lower: [0, -2000, 0, 0], upper: [10, 0, 3000, 300], finish: none}
trace_every: 10
)";
  const Scenario a = parse_scenario(text, "every.yaml");
  EXPECT_EQ(a.episode.steps, 3000);
  EXPECT_EQ(a.episode.members[0].seed, 18446744073709551615u);
  EXPECT_EQ(a.episode.members[1].seed, 2u);  // default seed 1 + member index
  EXPECT_EQ(a.episode.disturbances.step.enabled, true);

  const std::string y = resolved_yaml(a);
  const Scenario b = parse_scenario(y, "resolved.yaml");
  EXPECT_EQ(b.episode, a.episode) << y;
  EXPECT_EQ(b.name, a.name);
  EXPECT_EQ(b.trace_every, a.trace_every);
  EXPECT_EQ(b.continuous.rtol, a.continuous.rtol);
  EXPECT_EQ(b.continuous.atol, a.continuous.atol);
  EXPECT_EQ(b.continuous.max_steps, a.continuous.max_steps);
  EXPECT_EQ(b.dds.domain_id, a.dds.domain_id);
  EXPECT_EQ(b.dds.profile, a.dds.profile);
  EXPECT_EQ(b.dds.transport, a.dds.transport);
  EXPECT_EQ(b.dds.data_sharing, a.dds.data_sharing);
  EXPECT_EQ(b.dds.ready_timeout_s, a.dds.ready_timeout_s);
  EXPECT_EQ(b.dds.step_timeout_s, a.dds.step_timeout_s);
  EXPECT_EQ(b.dds.lanes, a.dds.lanes);
  EXPECT_EQ(b.optimizer.algorithm, a.optimizer.algorithm);
  EXPECT_EQ(b.optimizer.gradient, a.optimizer.gradient);
  EXPECT_EQ(b.optimizer.fd_step, a.optimizer.fd_step);
  EXPECT_EQ(b.optimizer.max_evals, a.optimizer.max_evals);
  EXPECT_EQ(b.optimizer.ftol_rel, a.optimizer.ftol_rel);
  EXPECT_EQ(b.optimizer.xtol_rel, a.optimizer.xtol_rel);
  EXPECT_EQ(b.optimizer.restarts, a.optimizer.restarts);
  EXPECT_EQ(b.optimizer.lower, a.optimizer.lower);
  EXPECT_EQ(b.optimizer.upper, a.optimizer.upper);
  EXPECT_EQ(b.optimizer.finish, a.optimizer.finish);
  // A fixed point: resolving the resolved file changes nothing but the source comment.
  auto body = [](const std::string& s) { return s.substr(s.find('\n')); };
  EXPECT_EQ(body(resolved_yaml(b)), body(y));
}

TEST(Scenario, ResolvedYamlRoundTripsRestToRestAndOverrides) {
  Scenario a = parse_scenario(
      "reference: {type: rest_to_rest, from: -0.5, to: 1.25, start: 0.25, duration: 1.5}\n"
      "members: [{}, {}, {}]\n",
      "r2r.yaml");
  Overrides o;
  o.h = 0.0025;
  o.seed = 100;
  o.R = 0.1;
  apply_overrides(a, o);
  const Scenario b = parse_scenario(resolved_yaml(a), "resolved.yaml");
  EXPECT_EQ(b.episode, a.episode);
  EXPECT_EQ(b.episode.reference.start_ns, 250'000'000);
  EXPECT_EQ(b.episode.reference.duration_ns, 1'500'000'000);
}

// The significant digits of a decimal number: "-0.00120e+5" -> "12".
std::string significant_digits(const std::string& number) {
  std::string d;
  for (char ch : number.substr(0, number.find_first_of("eE")))
    if (std::isdigit(static_cast<unsigned char>(ch))) d += ch;
  d.erase(0, std::min(d.find_first_not_of('0'), d.size()));
  while (!d.empty() && d.back() == '0') d.pop_back();
  return d;
}

TEST(Scenario, ResolvedYamlPrintsShortestDoublesAndSeconds) {
  const Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  const std::string y = resolved_yaml(s);
  EXPECT_NE(y.find("T: 7\n"), std::string::npos) << y;
  EXPECT_NE(y.find("h: 0.001\n"), std::string::npos) << y;
  EXPECT_NE(y.find("gains: [3.28, -703.66, 1416.4, 25.2]\n"), std::string::npos) << y;
  EXPECT_EQ(y.find("3.2799999999999998"), std::string::npos) << y;  // 3.28 to 17 digits
  EXPECT_NE(y.find("ftol_rel: 1e-12\n"), std::string::npos) << y;
  EXPECT_NE(y.find("  h: 0.01\n"), std::string::npos) << y;  // optimizer.h, exact seconds
  // Every number in the file is in a shortest round-trip form: it has as few significant digits
  // as std::to_chars gives the double it reads as (times are exact decimal seconds, 0.0005 for
  // 5e-04, and integers integers: the same digits).
  std::size_t numbers = 0;
  for (std::size_t i = 0; i < y.size();) {
    const bool starts = (std::isdigit(static_cast<unsigned char>(y[i])) || y[i] == '-') &&
                        (i == 0 || std::string(" [").find(y[i - 1]) != std::string::npos);
    if (!starts) {
      ++i;
      continue;
    }
    const std::size_t end = y.find_first_of(",]}\n", i);
    const std::string token = y.substr(i, end - i);
    i = end;
    double v = 0;
    const auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (r.ec != std::errc() || r.ptr != token.data() + token.size()) continue;  // not a number
    char buf[64];
    const auto w = std::to_chars(buf, buf + sizeof buf, v);
    EXPECT_EQ(significant_digits(token), significant_digits(std::string(buf, w.ptr)))
        << token << " is " << std::string(buf, w.ptr) << "\n"
        << y;
    ++numbers;
  }
  EXPECT_GT(numbers, 20u) << y;
}

// The shortest form is still exact: random doubles (every bit pattern of a finite double is as
// likely, so subnormals, huge and tiny magnitudes all occur) and the edge cases read back with
// the same bits, through the resolved file and the parser.
TEST(Scenario, ResolvedYamlDoublesRoundTripBitForBit) {
  auto bits = [](double v) {
    std::uint64_t b = 0;
    std::memcpy(&b, &v, sizeof b);
    return b;
  };
  std::vector<double> values{0.0,
                             -0.0,
                             0.1,
                             1.0 / 3,
                             3.28,
                             -703.66,
                             2.0 / 3 * 1e-300,
                             9007199254740993.0,
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest(),
                             std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::denorm_min(),
                             -std::numeric_limits<double>::denorm_min(),
                             std::nextafter(1.0, 2.0),
                             std::nextafter(1.0, 0.0),
                             1e22,
                             1e23,
                             5e-324,
                             123456789012345680.0};
  std::mt19937_64 rng(20261220);
  while (values.size() < 64 * 4 * 16) {
    const std::uint64_t b = rng();
    double v = 0;
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) values.push_back(v);
  }
  Scenario s = parse_scenario("T: 0.01\n", "rt.yaml");
  std::size_t checked = 0;
  for (std::size_t at = 0; at < values.size();) {
    s.episode.members.assign(64, MemberSpec{});
    for (std::size_t m = 0; m < 64; ++m) {
      s.episode.members[m].seed = m;
      for (std::size_t i = 0; i < 4; ++i, ++at)
        s.episode.members[m].gains[i] = values[at % values.size()];
    }
    const std::string y = resolved_yaml(s);
    const Scenario back = parse_scenario(y, "rt.resolved.yaml");
    ASSERT_EQ(back.episode.members.size(), 64u);
    for (std::size_t m = 0; m < 64; ++m)
      for (std::size_t i = 0; i < 4; ++i, ++checked) {
        const double a = s.episode.members[m].gains[i], b = back.episode.members[m].gains[i];
        ASSERT_EQ(bits(a), bits(b)) << a << " read back as " << b << "\n" << y;
      }
  }
  EXPECT_EQ(checked, values.size());
}

// A discovery server with multicast: false (or interfaces, max_participants_per_host) is fine:
// a client never multicasts, so the key adds nothing; only peers conflict with a server.
TEST(Scenario, DiscoveryServerWithoutMulticastIsAccepted) {
  const Scenario s = parse_scenario(
      "dds: {network: {interfaces: [10.77.0.2], discovery_server: \"10.77.0.1:11811\", "
      "multicast: false, max_participants_per_host: 8}}\n",
      "ds.yaml");
  EXPECT_EQ(s.dds.network.discovery_server, "10.77.0.1:11811");
  EXPECT_FALSE(s.dds.network.multicast);
  EXPECT_TRUE(s.dds.network.peers.empty());
}

// One cap on dds.observers (config/fjr/config/scenario.hpp), the one lane/node.cpp applies too.
TEST(Scenario, ObserversCapIsTheSharedConstant) {
  EXPECT_EQ(parse_scenario("dds: {observers: " + std::to_string(kMaxObservers) + "}\n", "o.yaml")
                .dds.observers,
            kMaxObservers);
  EXPECT_EQ(message_of([] {
              parse_scenario("dds: {observers: " + std::to_string(kMaxObservers + 1) + "}\n",
                             "o.yaml");
            }),
            "o.yaml: key 'dds.observers': expected an integer from 0 to " +
                std::to_string(kMaxObservers) + ", got " + std::to_string(kMaxObservers + 1));
}

// The defaults of dds.transport and optimizer.algorithm are the tables' (core/fjr/core/names.hpp).
TEST(Scenario, DefaultTransportAndAlgorithmComeFromTheNameTables) {
  EXPECT_EQ(DdsConfig{}.transport, names::kDefaultTransport);
  EXPECT_EQ(OptimizerConfig{}.algorithm, names::kDefaultAlgorithm);
  EXPECT_TRUE(names::contains(names::kTransports, DdsConfig{}.transport));
  EXPECT_TRUE(names::contains(names::kAlgorithmNames, OptimizerConfig{}.algorithm));
}

TEST(Scenario, RelativeProfileIsRelativeToTheScenarioFile) {
  write_file("prof_rel.xml", "<profiles/>\n");
  const std::string path = write_file("with_profile.yaml", "dds: {profile: prof_rel.xml}\n");
  const Scenario s = load_scenario(path);
  EXPECT_EQ(fs::path(s.dds.profile), (scratch() / "prof_rel.xml").lexically_normal());
}

// ------------------------------------------------------------------------------------------------
// Overrides

TEST(Scenario, OverridesApply) {
  Scenario s = load_scenario(kScenarios + "ensemble9.yaml");
  Overrides o;
  o.gains = Gains{1, 2, 3, 4};
  o.R = 0.5;
  o.h = 0.002;
  o.hold = Hold::affine;
  o.seed = 40;
  o.nodes = 4;
  o.domain_id = 3;
  o.lanes = 8;
  apply_overrides(s, o);
  const EpisodeSpec& ep = s.episode;
  for (std::size_t m = 0; m < ep.members.size(); ++m) {
    EXPECT_EQ(ep.members[m].gains, (Gains{1, 2, 3, 4}));
    EXPECT_EQ(ep.members[m].seed, 40u + m);
  }
  EXPECT_EQ(ep.R, 0.5);
  EXPECT_EQ(ep.h_ns, 2'000'000);
  EXPECT_EQ(ep.steps, 3500);  // T stays 7 s
  EXPECT_EQ(ep.hold, Hold::affine);
  EXPECT_EQ(ep.nodes, 4);
  EXPECT_EQ(s.dds.domain_id, 3);
  EXPECT_EQ(s.dds.lanes, 8);
}

TEST(Scenario, NoOverridesChangeNothing) {
  Scenario s = load_scenario(kScenarios + "paper_r10_noise.yaml");
  const EpisodeSpec before = s.episode;
  apply_overrides(s, Overrides{});
  EXPECT_EQ(s.episode, before);
}

TEST(Scenario, FailedOverrideLeavesTheScenarioUnchanged) {
  Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  const EpisodeSpec before = s.episode;
  Overrides o;
  o.R = 1.0;
  o.nodes = 12;
  EXPECT_THROW(apply_overrides(s, o), InputError);
  EXPECT_EQ(s.episode, before);
}

TEST(Scenario, ParseGainsAndHold) {
  EXPECT_EQ(parse_gains("3.28,-703.66, 1416.4 ,25.2"), kR10);
  EXPECT_EQ(parse_hold("zoh", "command line", "--hold"), Hold::zoh);
  EXPECT_EQ(parse_hold("affine", "command line", "--hold"), Hold::affine);
  const std::string m = message_of([] { parse_hold("foh", "command line", "--hold"); });
  EXPECT_EQ(m, "command line: key '--hold': expected one of zoh, affine, got \"foh\"");
}

TEST(Scenario, MessageFormat) {
  const std::string path = write_file("format.yaml", "plant: {I: -1}\n");
  EXPECT_EQ(message_of([&] { load_scenario(path); }),
            path + ": key 'plant.I': expected a positive number, got -1");
  EXPECT_EQ(std::string(InputError("f", "k", "e").what()), "f: key 'k': expected e");
}

TEST(Scenario, UnknownKeyListsTheAllowedOnes) {
  const std::string path = write_file("unknown_list.yaml", "plant: {kk: 3}\n");
  const std::string m = message_of([&] { load_scenario(path); });
  EXPECT_NE(m.find("key 'plant.kk'"), std::string::npos) << m;
  EXPECT_NE(m.find("k, Mgl, Jm, I, gravity_sign"), std::string::npos) << m;
}

// An unknown key gives its line and column (FILE:LINE:COLUMN, as a YAML syntax error does) and,
// when an allowed key is a typo away, that key: "did you mean".
TEST(Scenario, UnknownKeyNamesItsLineAndTheNearestKey) {
  const std::string path = write_file("unknown_line.yaml", "name: x\nT: 7\nplant: {kk: 3}\n");
  EXPECT_EQ(message_of([&] { load_scenario(path); }),
            path +
                ":3:9: key 'plant.kk': expected one of the keys k, Mgl, Jm, I, gravity_sign, got "
                "an unknown key (did you mean 'plant.k'?)");
  // Nothing near: no guess.
  const std::string far = write_file("unknown_far.yaml", "T: 7\nTmax: 7\n");
  const std::string m = message_of([&] { load_scenario(far); });
  EXPECT_EQ(m.rfind(far + ":2:1: key 'Tmax': expected one of the keys name, T, h,", 0), 0u) << m;
  EXPECT_EQ(m.size() - m.rfind(", got an unknown key"), std::string(", got an unknown key").size())
      << m;
  // Block style, nested, a swap of two letters, a list item, a case slip, a missing letter.
  struct Typo {
    std::string yaml, where, guess;
  };
  for (const Typo& t : std::vector<Typo>{
           {"dds:\n  lanes: 2\n  tarnsport: udp\n", ":3:3: key 'dds.tarnsport'", "dds.transport"},
           {"members:\n  - {seed: 1}\n  - {gain: [1, 2, 3, 4]}\n", ":3:6: key 'members[1].gain'",
            "members[1].gains"},
           {"plant: {mgl: 0.8}\n", ":1:9: key 'plant.mgl'", "plant.Mgl"},
           {"max_substeps: 1.0e-4\n", ":1:1: key 'max_substeps'", "max_substep"},
           {"optimizer: {algoritm: LD_MMA}\n", ":1:13: key 'optimizer.algoritm'",
            "optimizer.algorithm"},
       }) {
    const std::string p = write_file("typo.yaml", t.yaml);
    const std::string msg = message_of([&] { parse_scenario(t.yaml, p); });
    EXPECT_EQ(msg.rfind(p + t.where + ": expected one of the keys ", 0), 0u) << msg;
    EXPECT_NE(msg.find(", got an unknown key (did you mean '" + t.guess + "'?)"), std::string::npos)
        << msg;
  }
  // Too far for a guess: one letter (x for T, h or I), two edits in four letters, a stranger.
  for (const std::string yaml : {"x: 1\n", "gian: [1, 2, 3, 4]\n", "dds: {network: {foo: 1}}\n",
                                 "reference: {type: paper, offset: 1}\n"}) {
    const std::string msg = message_of([&] { parse_scenario(yaml, "f.yaml"); });
    EXPECT_EQ(msg.find("did you mean"), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind("f.yaml:1:", 0), 0u) << msg;
  }
}

TEST(Scenario, SyntaxErrorNamesLineAndColumn) {
  const std::string path = write_file("syntax_line.yaml", "name: x\nT: 7\nx0: [0, 0\nh: 1\n");
  const std::string m = message_of([&] { load_scenario(path); });
  EXPECT_EQ(m.rfind(path + ":", 0), 0u) << m;
  EXPECT_NE(m.find("syntax error"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;  // one line
}

// ------------------------------------------------------------------------------------------------
// Bad scenario files: each throws an InputError naming the file and the key.

struct BadFile {
  const char* name;
  std::string yaml;       // file contents; the file is <name>.yaml in the scratch directory
  std::string key;        // expected "key '<key>'" in the message ("" = no key, see also)
  std::string also = {};  // another expected substring
};

std::ostream& operator<<(std::ostream& os, const BadFile& b) {
  return os << b.name;
}

std::string members(int n) {
  std::string s = "members:\n";
  for (int i = 0; i < n; ++i) s += "  - {seed: " + std::to_string(i) + "}\n";
  return s;
}

class BadScenarioFile : public ::testing::TestWithParam<BadFile> {};

TEST_P(BadScenarioFile, ThrowsInputErrorNamingFileAndKey) {
  const BadFile& b = GetParam();
  const std::string path = std::string(b.name) == "missing_file"
                               ? (scratch() / "does_not_exist.yaml").string()
                               : write_file(std::string(b.name) + ".yaml", b.yaml);
  const std::string m = message_of([&] { load_scenario(path); });
  EXPECT_NE(m.find(path), std::string::npos) << m;
  if (!b.key.empty()) {
    EXPECT_NE(m.find("key '" + b.key + "'"), std::string::npos) << m;
  }
  if (!b.also.empty()) {
    EXPECT_NE(m.find(b.also), std::string::npos) << m;
  }
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, BadScenarioFile,
    ::testing::Values(
        BadFile{"missing_file", "", "", "no such file"},
        BadFile{"syntax_unclosed_list", "T: 7\nx0: [0, 0, 0\n", "", "syntax error"},
        BadFile{"syntax_bad_indent", "plant:\n  k: 1\n Mgl: 2\n", "", "syntax error"},
        BadFile{"top_level_list", "- 1\n- 2\n", "(top level)", "a mapping"},
        BadFile{"unknown_top_key", "gainz: [1, 2, 3, 4]\n", "gainz", "trace_every"},
        BadFile{"unknown_plant_key", "plant: {kk: 3}\n", "plant.kk"},
        BadFile{"unknown_member_key", "members: [{gain: [1, 2, 3, 4]}]\n", "members[0].gain"},
        BadFile{"unknown_key_for_reference_type", "reference: {type: paper, offset: 1}\n",
                "reference.offset"},
        BadFile{"unknown_noise_key", "disturbances: {motor_noise: {sigma: 0.1, hld: 0.001}}\n",
                "disturbances.motor_noise.hld"},
        BadFile{"duplicate_key", "h: 0.001\nh: 0.002\n", "h", "twice"},
        BadFile{"string_for_number", "h: fast\n", "h", "a number"},
        BadFile{"quoted_number", "plant: {k: \"31\"}\n", "plant.k", "a number"},
        BadFile{"scalar_for_list", "x0: 5\n", "x0", "a list of 4 numbers"},
        BadFile{"list_for_number", "cost: {R: [1]}\n", "cost.R"},
        BadFile{"scalar_for_mapping", "plant: 5\n", "plant", "a mapping"},
        BadFile{"string_in_gains", "gains: [1, two, 3, 4]\n", "gains[1]"},
        BadFile{"negative_I", "plant: {I: -1}\n", "plant.I", "got -1"},
        BadFile{"zero_k", "plant: {k: 0}\n", "plant.k", "a positive number"},
        BadFile{"zero_Jm_in_model", "model: {Jm: 0}\n", "model.Jm"},
        BadFile{"negative_Mgl", "plant: {Mgl: -0.8}\n", "plant.Mgl"},
        BadFile{"gravity_sign_half", "plant: {gravity_sign: 0.5}\n", "plant.gravity_sign"},
        BadFile{"member_plant_negative_I", "members: [{}, {plant: {I: -0.03}}]\n",
                "members[1].plant.I"},
        BadFile{"h_zero", "h: 0\n", "h", "positive"}, BadFile{"h_negative", "h: -0.001\n", "h"},
        BadFile{"h_below_a_nanosecond", "h: 1.5e-10\n", "h", "nanoseconds"},
        BadFile{"T_not_a_multiple_of_h", "T: 7.0005\nh: 0.001\n", "T", "whole number of steps"},
        BadFile{"T_zero", "T: 0\n", "T"},
        BadFile{"h_not_dividing_default_T", "h: 0.003\n", "T", "the default T = 7 s"},
        BadFile{"nan_gain", "gains: [.nan, -703.66, 1416.4, 25.2]\n", "gains[0]", "finite"},
        BadFile{"inf_gain", "gains: [3.28, .inf, 1416.4, 25.2]\n", "gains[1]", "finite"},
        BadFile{"three_gains", "gains: [1, 2, 3]\n", "gains", "a list of 4 numbers"},
        BadFile{"five_gains", "members: [{gains: [1, 2, 3, 4, 5]}]\n", "members[0].gains"},
        BadFile{"member_minus_inf_gain", "members: [{}, {gains: [1, -.inf, 1, 1]}]\n",
                "members[1].gains[1]"},
        BadFile{"sixty_five_members", members(65), "members", "1 to 64"},
        BadFile{"zero_members", "members: []\n", "members", "1 to 64"},
        BadFile{"members_not_a_list", "members: {gains: [1, 2, 3, 4]}\n", "members"},
        BadFile{"unknown_hold", "hold: foh\n", "hold", "zoh, affine"},
        BadFile{"nodes_zero", "nodes: 0\n", "nodes", "1 to 8"},
        BadFile{"nodes_nine", "nodes: 9\n", "nodes", "1 to 8"},
        BadFile{"nodes_fractional", "nodes: 2.5\n", "nodes", "an integer"},
        BadFile{"max_substep_zero", "max_substep: 0\n", "max_substep"},
        BadFile{"R_zero", "cost: {R: 0}\n", "cost.R", "a positive number"},
        BadFile{"R_negative", "cost: {R: -10}\n", "cost.R"},
        BadFile{"Q_negative", "cost: {Q: [1, -0.01, 0.01, 0.01]}\n", "cost.Q"},
        BadFile{"tube_radius_zero", "metrics: {tube_radius: 0}\n", "metrics.tube_radius"},
        BadFile{"noise_hold_not_whole_steps",
                "disturbances: {motor_noise: {sigma: 0.1, hold: 0.0015}}\n",
                "disturbances.motor_noise.hold", "whole number of steps"},
        BadFile{"noise_sigma_negative", "disturbances: {link_noise: {sigma: -0.1}}\n",
                "disturbances.link_noise.sigma"},
        BadFile{"sensor_noise_negative", "disturbances: {sensor_noise: [0, 0, -1, 0]}\n",
                "disturbances.sensor_noise"},
        BadFile{"step_torque_unknown_channel",
                "disturbances: {step_torque: {channel: joint, value: 1, time: 1}}\n",
                "disturbances.step_torque.channel", "motor, link"},
        BadFile{"step_torque_time_not_whole_steps",
                "disturbances: {step_torque: {value: 1, time: 0.0005}}\n",
                "disturbances.step_torque.time"},
        BadFile{"step_torque_negative_time", "disturbances: {step_torque: {value: 1, time: -1}}\n",
                "disturbances.step_torque.time"},
        BadFile{"unknown_reference_type", "reference: {type: square}\n", "reference.type"},
        BadFile{"rest_to_rest_zero_duration", "reference: {type: rest_to_rest, duration: 0}\n",
                "reference.duration"},
        BadFile{"sines_without_terms", "reference: {type: sines, offset: 1}\n", "reference.terms",
                "at least 1"},
        BadFile{"rtol_zero", "continuous: {rtol: 0}\n", "continuous.rtol"},
        BadFile{"atol_negative", "continuous: {atol: -1e-12}\n", "continuous.atol"},
        BadFile{"domain_too_large", "dds: {domain: 233}\n", "dds.domain", "0 to 232"},
        BadFile{"lanes_zero", "dds: {lanes: 0}\n", "dds.lanes", "1 to 64"},
        BadFile{"lanes_65", "dds: {lanes: 65}\n", "dds.lanes"},
        BadFile{"unknown_transport", "dds: {transport: tcp}\n", "dds.transport", "shm+udp"},
        // Peers beside a discovery server: Fast DDS would drop the peers (dds/network.cpp).
        BadFile{"network_peers_and_server",
                "dds: {network: {interfaces: [10.77.0.2], peers: [10.77.0.1], discovery_server: "
                "\"10.77.0.1:11811\", multicast: false}}\n",
                "dds.network.peers",
                "expected no peers beside a discovery server (dds.network.discovery_server, "
                "--discovery-server): a client discovers through the server only, got "
                "[\"10.77.0.1\"] and the discovery server \"10.77.0.1:11811\""},
        BadFile{"missing_dds_profile", "dds: {profile: /nonexistent/fjr_profile.xml}\n",
                "dds.profile", "does not exist"},
        BadFile{"data_sharing_not_bool", "dds: {data_sharing: maybe}\n", "dds.data_sharing"},
        BadFile{"step_timeout_zero", "dds: {step_timeout: 0}\n", "dds.step_timeout"},
        // Waits become int64 nanoseconds in the nodes: 1e10 s overflowed the plant's.
        BadFile{"step_timeout_1e10", "dds: {step_timeout: 1e10}\n", "dds.step_timeout",
                "at most 86400 s"},
        BadFile{"step_timeout_over_a_day", "dds: {step_timeout: 86400.5}\n", "dds.step_timeout"},
        BadFile{"ready_timeout_1e10", "dds: {ready_timeout: 1e10}\n", "dds.ready_timeout",
                "at most 86400 s"},
        BadFile{"watchdog_1e6", "pacing: {watchdog: 1e6}\n", "pacing.watchdog", "at most 86400 s"},
        BadFile{"watchdog_1e10", "pacing: {watchdog: 1e10}\n", "pacing.watchdog",
                "a time in seconds of at most 9e9 s"},
        BadFile{"realtime_rtf_tiny", "pacing: {mode: realtime, rtf: 1e-300}\n", "pacing.rtf",
                "T / rtf"},
        // issue 24: pacing.scheduling and pacing.spin_us
        BadFile{"sched_unknown_policy", "pacing: {scheduling: {policy: deadline}}\n",
                "pacing.scheduling.policy", "other, fifo, rr"},
        BadFile{"sched_fifo_without_priority", "pacing: {scheduling: {policy: fifo}}\n",
                "pacing.scheduling.priority", "an integer in [1, 99] with policy fifo"},
        BadFile{"sched_priority_100", "pacing: {scheduling: {policy: rr, priority: 100}}\n",
                "pacing.scheduling.priority", "0 to 99"},
        BadFile{"sched_priority_with_other", "pacing: {scheduling: {priority: 5}}\n",
                "pacing.scheduling.priority", "with policy other"},
        BadFile{"sched_cpu_negative", "pacing: {scheduling: {cpu: [0, -1]}}\n",
                "pacing.scheduling.cpu", "0 to 1023"},
        BadFile{"sched_cpu_not_a_list", "pacing: {scheduling: {cpu: {a: 1}}}\n",
                "pacing.scheduling.cpu", "a list of at most 64 CPU indices"},
        BadFile{"sched_unknown_key", "pacing: {scheduling: {nice: 5}}\n", "pacing.scheduling.nice",
                "one of the keys"},
        BadFile{"sched_lock_memory_not_bool", "pacing: {scheduling: {lock_memory: yes please}}\n",
                "pacing.scheduling.lock_memory", "true or false"},
        BadFile{"spin_us_a_whole_step", "h: 0.001\npacing: {spin_us: 1000}\n", "pacing.spin_us",
                "shorter than the wall-clock step"},
        BadFile{"realtime_default_watchdog_over_a_day",
                "h: 9000\nT: 9000\npacing: {mode: realtime}\n", "pacing.watchdog",
                "the default 10 h = 90000 s"},
        // The name goes into summary.json and the plot titles.
        BadFile{"name_not_utf8", "name: \"\xff\xfe\"\n", "name",
                "byte 0xff at byte 0 is not UTF-8"},
        BadFile{"name_raw_bytes", "name: a\xff\xfe\n", "name", "byte 0xff at byte 1"},
        BadFile{"name_escape_sequence", "name: \"\\e[31mred\"\n", "name",
                "control character U+001B at byte 0"},
        BadFile{"name_newline", "name: \"a\\nb\"\n", "name", "control character U+000A"},
        BadFile{"name_right_to_left_override",
                "name: \"a\xE2\x80\xAE"
                "b\"\n",
                "name", "U+202E"},
        BadFile{"unknown_algorithm", "optimizer: {algorithm: LD_FOO}\n", "optimizer.algorithm",
                "LN_COBYLA"},
        BadFile{"unknown_gradient", "optimizer: {gradient: backward}\n", "optimizer.gradient"},
        BadFile{"bounds_not_ordered",
                "optimizer: {lower: [0, -1000, 0, 0], upper: [10, 0, 0, 100]}\n",
                "optimizer.lower"},
        BadFile{"max_evals_zero", "optimizer: {max_evals: 0}\n", "optimizer.max_evals"},
        BadFile{"unknown_finish", "optimizer: {finish: never}\n", "optimizer.finish"},
        BadFile{"seed_negative", "seed: -1\n", "seed", "non-negative integer"},
        BadFile{"trace_every_zero", "trace_every: 0\n", "trace_every"}),
    [](const ::testing::TestParamInfo<BadFile>& i) { return std::string(i.param.name); });

TEST(ScenarioPacing, SchedulingParsesAndRoundTrips) {
  const Scenario s = parse_scenario(
      "pacing: {mode: realtime, spin_us: 50, scheduling: {policy: fifo, priority: 80, cpu: [1, "
      "3], lock_memory: true}}\n",
      "t.yaml");
  const PacingSpec& p = s.episode.pacing;
  EXPECT_EQ(p.scheduling.policy, SchedPolicy::fifo);
  EXPECT_EQ(p.scheduling.priority, 80);
  EXPECT_EQ(p.scheduling.cpus, (std::vector<int>{1, 3}));
  EXPECT_TRUE(p.scheduling.lock_memory);
  EXPECT_EQ(p.spin_ns, 50'000);
  EXPECT_EQ(parse_scenario(resolved_yaml(s), "t.yaml").episode.pacing, p);
  // One CPU as a scalar; the default asks for nothing.
  EXPECT_EQ(
      parse_scenario("pacing: {scheduling: {cpu: 0}}\n", "t.yaml").episode.pacing.scheduling.cpus,
      (std::vector<int>{0}));
  EXPECT_FALSE(parse_scenario("", "t.yaml").episode.pacing.scheduling.requested());
}

TEST(ScenarioName, IsAtMost128BytesOfUtf8WithoutControlCharacters) {
  const std::string ok = std::string(126, 'n') + "\xC3\xA9";  // 128 bytes
  EXPECT_EQ(parse_scenario("name: " + ok + "\n", "t.yaml").name, ok);
  const std::string m = message_of([&] { parse_scenario("name: " + ok + "x\n", "t.yaml"); });
  EXPECT_EQ(m,
            "t.yaml: key 'name': expected at most 128 bytes of UTF-8 text without control "
            "characters, got a name of 129 bytes");
  // Printable text of any script, quotes, colons and TeX stay as they are.
  for (const std::string n :
       {"every: thing \"quoted\"", "$\\frac{$", "r\xC3\xA9sum\xC3\xA9 \xE2\x89\xA5 1", ""}) {
    const Scenario s = parse_scenario("name: '" + n + "'\n", "t.yaml");
    EXPECT_EQ(s.name, n);
    EXPECT_EQ(parse_scenario(resolved_yaml(s), "t.yaml").name, n);
  }
  // The message shows the name as safe text and the bad byte escaped: one line of UTF-8.
  const std::string b = message_of([] { parse_scenario("name: \"\xff\xfe\"\n", "t.yaml"); });
  EXPECT_EQ(b,
            "t.yaml: key 'name': expected at most 128 bytes of UTF-8 text without control "
            "characters, got \"\xEF\xBF\xBD\xEF\xBF\xBD\" (byte 0xff at byte 0 is not UTF-8)");
}

TEST(ScenarioMessages, EscapeBytesThatAreNotUtf8) {
  // Any key: the value is echoed with the byte escaped, valid characters as they are.
  const std::string m =
      message_of([] { parse_scenario("dds: {transport: \"\xC3\xA9\xff\"}\n", "t.yaml"); });
  EXPECT_NE(m.find("got \"\xC3\xA9\\xff\""), std::string::npos) << m;
}

TEST(ScenarioName, DefaultsToTheFileNameAsSafeText) {
  // Without `name:`, a file name that is not UTF-8 is no input error: it is made safe text.
  const std::string path = write_file("bad\xff\xfe.yaml", "T: 7\n");
  const Scenario s = load_scenario(path);
  EXPECT_EQ(s.name, "bad\xEF\xBF\xBD\xEF\xBF\xBD");
  EXPECT_EQ(parse_scenario(resolved_yaml(s), "t.yaml").name, s.name);
}

TEST(ScenarioWaits, AreBoundedByADayAndTheRealTimeEpisodeByItsWallClock) {
  EXPECT_EQ(parse_scenario("dds: {step_timeout: 86400, ready_timeout: 86400}\n", "t.yaml")
                .dds.step_timeout_s,
            86400.0);
  EXPECT_EQ(parse_scenario("pacing: {watchdog: 86400}\n", "t.yaml").episode.pacing.watchdog_ns,
            86'400'000'000'000);
  // Real time: T / rtf up to 1e7 s of wall-clock time.
  EXPECT_NO_THROW(parse_scenario("T: 7\npacing: {mode: realtime, rtf: 1e-6}\n", "t.yaml"));
  const std::string m =
      message_of([] { parse_scenario("T: 7\npacing: {mode: realtime, rtf: 6e-7}\n", "t.yaml"); });
  EXPECT_NE(m.find("key 'pacing.rtf'"), std::string::npos) << m;
  // The same rtf in lock step paces nothing.
  EXPECT_NO_THROW(parse_scenario("T: 7\npacing: {rtf: 6e-7}\n", "t.yaml"));
  Overrides slow;
  slow.realtime_rtf = 1e-9;
  Scenario paced = parse_scenario("T: 7\n", "t.yaml");
  EXPECT_EQ(message_of([&] { apply_overrides(paced, slow); }),
            "command line: key '--rtf': expected a real-time factor for which the episode "
            "lasts at most 1e7 s of wall-clock time (T / rtf), got 1e-09 (T / rtf = 7e+09 s)");
  // --realtime on a scenario whose step timeout is too long: refused before anything runs.
  Scenario s = parse_scenario("T: 7\n", "t.yaml");
  s.dds.step_timeout_s = 1e10;
  Overrides o;
  o.realtime_rtf = 1.0;
  const std::string r = message_of([&] { apply_overrides(s, o); });
  EXPECT_NE(
      r.find("key 'dds.step_timeout': expected a wait of at most 86400 s (one day), got 1e+10"),
      std::string::npos)
      << r;
}

// ------------------------------------------------------------------------------------------------
// Bad overrides: each throws an InputError naming "command line" and the flag.

struct BadOverride {
  const char* name;
  const char* scenario;  // file in scenarios/
  std::function<void(Overrides&)> set;
  std::string key;
};

std::ostream& operator<<(std::ostream& os, const BadOverride& b) {
  return os << b.name;
}

class BadOverrides : public ::testing::TestWithParam<BadOverride> {};

TEST_P(BadOverrides, ThrowsInputErrorNamingTheFlag) {
  const BadOverride& b = GetParam();
  Scenario s = load_scenario(kScenarios + b.scenario);
  Overrides o;
  b.set(o);
  const std::string m = message_of([&] { apply_overrides(s, o); });
  EXPECT_EQ(m.rfind("command line: key '" + b.key + "'", 0), 0u) << m;
}

const double kNan = std::nan("");

INSTANTIATE_TEST_SUITE_P(
    Scenario, BadOverrides,
    ::testing::Values(
        BadOverride{"gains_nan", "paper_r10.yaml",
                    [](Overrides& o) {
                      o.gains = Gains{1, kNan, 1, 1};
                    },
                    "--gains"},
        BadOverride{"R_zero", "paper_r10.yaml", [](Overrides& o) { o.R = 0.0; }, "--R"},
        BadOverride{"R_negative", "paper_r10.yaml", [](Overrides& o) { o.R = -1.0; }, "--R"},
        BadOverride{"h_zero", "paper_r10.yaml", [](Overrides& o) { o.h = 0.0; }, "--h"},
        BadOverride{"h_negative", "paper_r10.yaml", [](Overrides& o) { o.h = -0.001; }, "--h"},
        BadOverride{"h_not_dividing_T", "paper_r10.yaml", [](Overrides& o) { o.h = 0.003; }, "--h"},
        BadOverride{"h_sub_nanosecond", "paper_r10.yaml", [](Overrides& o) { o.h = 1.5e-10; },
                    "--h"},
        BadOverride{"h_not_dividing_noise_hold", "paper_r10_noise.yaml",
                    [](Overrides& o) { o.h = 0.002; }, "--h"},
        BadOverride{"nodes_zero", "paper_r10.yaml", [](Overrides& o) { o.nodes = 0; }, "--nodes"},
        BadOverride{"nodes_nine", "paper_r10.yaml", [](Overrides& o) { o.nodes = 9; }, "--nodes"},
        BadOverride{"domain_negative", "paper_r10.yaml", [](Overrides& o) { o.domain_id = -1; },
                    "--domain"},
        BadOverride{"domain_233", "paper_r10.yaml", [](Overrides& o) { o.domain_id = 233; },
                    "--domain"},
        BadOverride{"lanes_zero", "paper_r10.yaml", [](Overrides& o) { o.lanes = 0; }, "--lanes"},
        BadOverride{"lanes_65", "ensemble9.yaml", [](Overrides& o) { o.lanes = 65; }, "--lanes"}),
    [](const ::testing::TestParamInfo<BadOverride>& i) { return std::string(i.param.name); });

struct BadGainsText {
  const char* name;
  const char* text;
};
std::ostream& operator<<(std::ostream& os, const BadGainsText& b) {
  return os << b.name;
}
class BadGainsFlag : public ::testing::TestWithParam<BadGainsText> {};

TEST_P(BadGainsFlag, ThrowsInputErrorNamingTheFlag) {
  const std::string m = message_of([&] { parse_gains(GetParam().text); });
  EXPECT_EQ(m.rfind("command line: key '--gains'", 0), 0u) << m;
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, BadGainsFlag,
    ::testing::Values(BadGainsText{"three", "1,2,3"}, BadGainsText{"five", "1,2,3,4,5"},
                      BadGainsText{"word", "1,2,x,4"}, BadGainsText{"empty_item", "1,,3,4"},
                      BadGainsText{"nan", "1,nan,3,4"}, BadGainsText{"empty", ""}),
    [](const ::testing::TestParamInfo<BadGainsText>& i) { return std::string(i.param.name); });

// ------------------------------------------------------------------------------------------------
// Output bounds and per-command validation (issue 8).

TEST(ScenarioTraceBound, EstimateIsRowsTimesRowBytesPerTracedMember) {
  const Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  EXPECT_EQ(estimated_trace_bytes(s, 1), 7001 * kTraceRowBytes);
  EXPECT_EQ(estimated_trace_bytes(s, 3), 3 * 7001 * kTraceRowBytes);
  Scenario t = s;
  t.trace_every = 10;
  EXPECT_EQ(estimated_trace_bytes(t, 1), 701 * kTraceRowBytes);
}

TEST(ScenarioTraceBound, TinyStepIsRefusedWithTheEstimateAndTheSmallestTraceEveryThatFits) {
  // --h 1e-7 on the paper scenario: 7e7 steps, about 19.6 GB of trace at the 1 GB default.
  Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  Overrides o;
  o.h = 1e-7;
  const std::string m = message_of([&] { apply_overrides(s, o); });
  EXPECT_NE(m.find("key 'trace_max_bytes'"), std::string::npos) << m;
  EXPECT_NE(m.find("19.6 GB"), std::string::npos) << m;
  EXPECT_NE(m.find("trace_every: 20"), std::string::npos) << m;
  EXPECT_NE(m.find("--trace-every 20"), std::string::npos) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_EQ(s.episode.h_ns, 1'000'000);  // unchanged
  // The advice is exact: 20 fits, 19 does not.
  o.trace_every = 19;
  EXPECT_THROW(apply_overrides(s, o), InputError);
  o.trace_every = 20;
  apply_overrides(s, o);
  EXPECT_EQ(s.episode.steps, 70'000'000);
  EXPECT_LE(estimated_trace_bytes(s, 1), s.trace_max_bytes);
}

TEST(ScenarioTraceBound, LimitIsAScenarioKeyAndRoundTrips) {
  // 7001 rows of the paper scenario are ~1.96 MB: over a 1 MB limit, under it with every 2nd.
  const std::string over = write_file("trace_limit_over.yaml", "trace_max_bytes: 1000000\n");
  const std::string m = message_of([&] { load_scenario(over); });
  EXPECT_EQ(m.rfind(over + ": key 'trace_max_bytes'", 0), 0u) << m;
  const std::string fits =
      write_file("trace_limit_fits.yaml", "trace_max_bytes: 1000000\ntrace_every: 2\n");
  const Scenario s = load_scenario(fits);
  EXPECT_EQ(s.trace_max_bytes, 1'000'000);
  const Scenario back = parse_scenario(resolved_yaml(s), "resolved");
  EXPECT_EQ(back.trace_max_bytes, s.trace_max_bytes);
  EXPECT_EQ(back.trace_every, 2);
  const std::string zero = write_file("trace_limit_zero.yaml", "trace_max_bytes: 0\n");
  EXPECT_NE(message_of([&] { load_scenario(zero); }).find("key 'trace_max_bytes'"),
            std::string::npos);
}

TEST(ScenarioTraceBound, TraceAllCountsEveryMember) {
  // ensemble9: 9 members; a limit that one trace file fits but nine do not.
  Scenario s = load_scenario(kScenarios + "ensemble9.yaml");
  s.trace_max_bytes = 2 * estimated_trace_bytes(s, 1);
  check_trace_size(s, 1, "command line", "--trace-all");
  const std::string m = message_of([&] { check_trace_size(s, 9, "command line", "--trace-all"); });
  EXPECT_EQ(m.rfind("command line: key '--trace-all'", 0), 0u) << m;
  EXPECT_NE(m.find("in each of 9 trace files"), std::string::npos) << m;
}

TEST(ScenarioUse, RunDoesNotCheckTheOptimizerSection) {
  // T = 5 ms is not a multiple of an explicit 10 ms optimiser step: only `optimize` cares.
  // (Without optimizer.h the default step would be the largest that fits: 5 ms.)
  const std::string f = write_file("short_T.yaml", "T: 0.005\noptimizer: {h: 0.01}\n");
  const Scenario s = load_scenario(f, Use::run);
  EXPECT_EQ(s.episode.steps, 5);
  EXPECT_NE(message_of([&] { load_scenario(f, Use::optimize); }).find("key 'optimizer.h'"),
            std::string::npos);
  EXPECT_NE(message_of([&] { load_scenario(f); }).find("key 'optimizer.h'"), std::string::npos);
  // A value `fjr run` never reads does not stop it; a wrong type still does (the file is bad).
  const std::string alg = write_file("bad_alg.yaml", "optimizer: {algorithm: GN_DIRECT}\n");
  EXPECT_NO_THROW(load_scenario(alg, Use::run));
  EXPECT_NE(message_of([&] { load_scenario(alg, Use::optimize); }).find("optimizer.algorithm"),
            std::string::npos);
  const std::string typ = write_file("bad_type.yaml", "optimizer: {max_evals: many}\n");
  EXPECT_NE(message_of([&] { load_scenario(typ, Use::run); }).find("optimizer.max_evals"),
            std::string::npos);
  // Overrides re-validate for the same command.
  Scenario r = load_scenario(f, Use::run);
  Overrides o;
  o.R = 1.0;
  apply_overrides(r, o, Use::run);
  EXPECT_EQ(r.episode.R, 1.0);
  EXPECT_THROW(apply_overrides(r, o, Use::optimize), InputError);
}

// ---- One re-grid function (core/fjr/core/time_grid.hpp) for --h, the optimiser and the tests ----

TEST(Regrid, KeepsTheHorizonAndTheDisturbanceTimes) {
  const Scenario s = load_scenario(kScenarios + "paper_r10.yaml");
  const EpisodeSpec e = regridded(s.episode, 10'000'000);
  EXPECT_EQ(e.h_ns, 10'000'000);
  EXPECT_EQ(e.steps * e.h_ns, s.episode.steps * s.episode.h_ns);  // T = 7 s stays
  EXPECT_EQ(e.steps, 700);
  EXPECT_EQ(e.disturbances, s.episode.disturbances);
  EXPECT_EQ(e.members, s.episode.members);
  EXPECT_EQ(regrid_problem(s.episode, 3'000'000), "a step that divides T = 7 s into whole steps");
}

TEST(Regrid, RefusesAStepThatSplitsANoiseHoldOrTheStepTorqueTime) {
  const Scenario n = load_scenario(kScenarios + "paper_r10_noise.yaml");
  EXPECT_EQ(regrid_problem(n.episode, 10'000'000),
            "a step that divides disturbances.motor_noise.hold = 0.001 s");
  EXPECT_THROW(regridded(n.episode, 10'000'000), std::invalid_argument);
  EpisodeSpec e = load_scenario(kScenarios + "paper_r10.yaml").episode;
  e.disturbances.step = StepTorqueSpec{true, TorqueChannel::link, 0.5, 2'005'000'000};
  EXPECT_EQ(regrid_problem(e, 10'000'000),
            "a step that divides disturbances.step_torque.time = 2.005 s");
  EXPECT_EQ(regrid_problem(e, 5'000'000), "");
  // --h uses the same function and names itself.
  Scenario s = n;
  Overrides o;
  o.h = 0.01;
  EXPECT_EQ(message_of([&] { apply_overrides(s, o); }),
            "command line: key '--h': expected a step that divides "
            "disturbances.motor_noise.hold = 0.001 s, got 0.01");
}

// The optimiser's grid: 10 ms by default, but never a grid that changes the disturbance. The
// noise scenario (noise held 1 ms) gets the largest step that keeps it: 1 ms (documented).
TEST(Regrid, OptimiserGridDefaultsToTheCoarsestStepThatKeepsTheNoise) {
  EXPECT_EQ(load_scenario(kScenarios + "paper_r10.yaml").optimizer.h_ns, 10'000'000);
  EXPECT_EQ(load_scenario(kScenarios + "paper_r10.yaml").optimizer.finish_h_ns, 2'000'000);
  const Scenario n = load_scenario(kScenarios + "paper_r10_noise.yaml");
  EXPECT_EQ(n.optimizer.h_ns, 1'000'000);
  EXPECT_EQ(n.optimizer.finish_h_ns, 1'000'000);
  // A noise hold of 4 ms: the largest multiple of h = 1 ms up to 10 ms that divides T = 8 s and
  // the hold is 4 ms.
  const std::string p = write_file("noise4.yaml",
                                   "T: 8.0\nh: 0.001\ndisturbances:\n"
                                   "  motor_noise: {sigma: 0.1, hold: 0.004}\n");
  EXPECT_EQ(load_scenario(p).optimizer.h_ns, 4'000'000);
}

TEST(Regrid, ExplicitOptimiserGridThatSplitsTheNoiseIsAnInputError) {
  const std::string p = write_file("noise_opt10.yaml",
                                   "T: 7.0\nh: 0.001\ndisturbances:\n"
                                   "  motor_noise: {sigma: 0.1, hold: 0.001}\n"
                                   "optimizer: {h: 0.01}\n");
  EXPECT_EQ(message_of([&] { load_scenario(p); }),
            p + ": key 'optimizer.h': expected a step that divides "
                "disturbances.motor_noise.hold = 0.001 s, got 0.01");
  const std::string q = write_file("noise_fin10.yaml",
                                   "T: 7.0\nh: 0.001\ndisturbances:\n"
                                   "  motor_noise: {sigma: 0.1, hold: 0.001}\n"
                                   "optimizer: {finish_h: 0.002}\n");
  EXPECT_NE(message_of([&] { load_scenario(q); }).find("key 'optimizer.finish_h'"),
            std::string::npos);
}
