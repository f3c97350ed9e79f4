// The exported FMUs (fmi/) against `fjr run --in-process`: the controller and plant FMUs in the
// plain zero-order-hold master (fmi/fjr/fmi/master.hpp) give the same bits at every step and
// the same J; the FMUs refuse what they cannot do with a message.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "fjr/config/overrides.hpp"
#include "fjr/config/parse.hpp"
#include "fjr/fmi/export.hpp"
#include "fjr/fmi/master.hpp"
#include "fjr/fmi/zip.hpp"
#include "fjr/reference/reference.hpp"
#include "fjr/runtime/episode_observer.hpp"
#include "fjr/runtime/runners.hpp"

namespace fs = std::filesystem;
using namespace fjr;

namespace {

struct Exported {
  fs::path dir;
  std::string controller, plant;
  EpisodeSpec spec;
  ~Exported() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

// Both FMUs of scenarios/<file> in a fresh folder, FMI `version`; `h` (> 0) replaces its step.
std::unique_ptr<Exported> export_pair(const std::string& file, int version, double h = 0) {
  auto e = std::make_unique<Exported>();
  e->dir = fs::temp_directory_path() /
           ("fjr-test-fmi-" + std::to_string(::getpid()) + "-" + std::to_string(version));
  Scenario s = load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/" + file, Use::run);
  if (h > 0) {
    Overrides o;
    o.h = h;
    apply_overrides(s, o, Use::run);
  }
  e->spec = fmi::fmu_spec_of(s.episode);
  fmi::ExportRequest r{s.episode, s.name,          fmi::FmuRole::controller,
                       version,   e->dir.string(), FJR_FMU_LIBRARY};
  e->controller = fmi::export_fmu(r);
  r.role = fmi::FmuRole::plant;
  e->plant = fmi::export_fmu(r);
  return e;
}

void expect_master_equals_in_process(int version) {
  const auto e = export_pair("paper_r10.yaml", version);
  std::vector<TraceRow> rows;
  const EpisodeOutcome in_process = run_in_process(
      e->spec, [&](std::uint32_t, const TraceRow& r) { rows.push_back(r); }, {0}, 1);
  ASSERT_EQ(in_process.members[0].status, Status::ok);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(e->spec.steps + 1));

  // The master's samples through the same observer as the in-process loop's.
  EpisodeObserver observer(e->spec);
  const ReferenceRole reference(e->spec);
  fmi::Fmu controller(e->controller), plant(e->plant);
  ASSERT_EQ(controller.fmi_version(), version);
  std::int64_t compared = 0;
  fmi::run_pair(controller, plant, e->spec.h_ns, e->spec.steps, [&](const fmi::PairStep& s) {
    const TraceRow& r = rows[static_cast<std::size_t>(s.k)];
    ASSERT_EQ(std::memcmp(r.x.data(), s.x.data(), sizeof s.x), 0) << "x at step " << s.k;
    ASSERT_EQ(std::memcmp(&r.u, &s.u, sizeof s.u), 0) << "u at step " << s.k;
    ASSERT_EQ(std::memcmp(&r.uss, &s.u_ss, sizeof s.u_ss), 0) << "u_ss at step " << s.k;
    PlantStateData state;
    state.step = s.k;
    state.members.resize(1);
    state.members[0].x = state.members[0].y = s.x;
    state.members[0].nodes = s.nodes;
    CommandData cmd;
    cmd.step = s.k;
    cmd.members.resize(1);
    cmd.members[0].u = s.u;
    observer.on_step(state, reference.sample(s.k), cmd, {s.e});
    ++compared;
  });
  EXPECT_EQ(compared, e->spec.steps + 1);
  const MemberResult fmu = observer.results()[0], ip = in_process.members[0];
  EXPECT_EQ(std::memcmp(&fmu.J, &ip.J, sizeof ip.J), 0) << fmu.J << " vs " << ip.J;
  EXPECT_EQ(std::memcmp(&fmu.J_e, &ip.J_e, sizeof ip.J_e), 0);
  EXPECT_EQ(fmu.tube_s, ip.tube_s);
  EXPECT_GT(ip.J, 5.6);  // the paper's zoh case at 1 ms, not an empty run
}

TEST(Fmi, Fmi2PairInAZohMasterGivesTheInProcessBitsAndJ) {
  expect_master_equals_in_process(2);
}
TEST(Fmi, Fmi3PairInAZohMasterGivesTheInProcessBitsAndJ) {
  expect_master_equals_in_process(3);
}

// The general master (--connect) with the plant listed first and its four states and u wired
// is the pair master: the same bits of x, u and u_ss at every step; a wire to a variable that is
// not an output / input, or to an FMU not given, is refused naming it.
TEST(Fmi, ConnectedMasterWithThePlantFirstIsThePairMasterBitForBit) {
  const auto e = export_pair("paper_r10.yaml", 2);
  fmi::Fmu controller(e->controller), plant(e->plant);
  std::vector<fmi::PairStep> pair;
  fmi::run_pair(controller, plant, e->spec.h_ns, e->spec.steps,
                [&](const fmi::PairStep& s) { pair.push_back(s); });
  const std::vector<std::string> names{"plant", "controller"};
  std::vector<fmi::Connection> wires;
  for (const char* x : {"x1", "x2", "x3", "x4"})
    wires.push_back(fmi::parse_connection(std::string("plant.") + x + "=controller." + x, names));
  wires.push_back(fmi::parse_connection("controller.u=plant.u", names));
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  fmi::run_connected({&plant, &controller}, names, wires, e->spec.h_ns, e->spec.steps, columns,
                     [&](std::int64_t, const std::vector<double>& v) { rows.push_back(v); });
  ASSERT_EQ(rows.size(), pair.size());
  const auto col = [&](const std::string& name) {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return c;
    ADD_FAILURE() << "no column " << name;
    return std::size_t{0};
  };
  const std::size_t cu = col("controller.u"), cuss = col("controller.u_ss");
  std::size_t cx[4];
  for (int i = 0; i < 4; ++i) cx[i] = col("plant.x" + std::to_string(i + 1));
  for (std::size_t k = 0; k < rows.size(); ++k) {
    for (int i = 0; i < 4; ++i)
      ASSERT_EQ(std::memcmp(&rows[k][cx[i]], &pair[k].x[i], sizeof(double)), 0) << "x at " << k;
    ASSERT_EQ(std::memcmp(&rows[k][cu], &pair[k].u, sizeof(double)), 0) << "u at step " << k;
    ASSERT_EQ(std::memcmp(&rows[k][cuss], &pair[k].u_ss, sizeof(double)), 0) << "u_ss at " << k;
  }
  EXPECT_THROW(fmi::parse_connection("robot.x1=controller.x1", names), fmi::FmuError);
  EXPECT_THROW(fmi::parse_connection("plant.x1", names), fmi::FmuError);
  const auto refused = [&](const std::string& wire) {
    std::string m;
    try {
      fmi::run_connected({&plant, &controller}, names, {fmi::parse_connection(wire, names)},
                         e->spec.h_ns, 1, columns, [](std::int64_t, const std::vector<double>&) {});
    } catch (const fmi::FmuError& err) {
      m = err.what();
    }
    return m;
  };
  EXPECT_NE(refused("plant.u=controller.x1").find("not a Float64 output of plant"),
            std::string::npos);
  EXPECT_NE(refused("plant.x1=controller.u").find("not an input of controller"), std::string::npos);
}

// At h = 10 ms the paper's gains under a zero-order hold diverge: the FMU pair diverges with
// fjr's loop, the same bits up to the step where the plant gives up (step 8 here).
TEST(Fmi, PairAtTenMillisecondsDivergesAtTheStepTheInProcessLoopDoes) {
  const auto e = export_pair("paper_r10.yaml", 2, 0.01);
  ASSERT_EQ(e->spec.h_ns, 10'000'000);
  std::vector<TraceRow> rows;
  const EpisodeOutcome in_process = run_in_process(
      e->spec, [&](std::uint32_t, const TraceRow& r) { rows.push_back(r); }, {0}, 1);
  ASSERT_EQ(in_process.members[0].status, Status::diverged);
  const std::int64_t at = in_process.members[0].diverged_step;
  ASSERT_GT(at, 0);
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(at));
  fmi::Fmu controller(e->controller), plant(e->plant);
  std::int64_t compared = 0;
  std::string failure;
  try {
    fmi::run_pair(controller, plant, e->spec.h_ns, e->spec.steps, [&](const fmi::PairStep& s) {
      ASSERT_LT(s.k, at) << "the FMU pair went on past the divergence";
      const TraceRow& r = rows[static_cast<std::size_t>(s.k)];
      ASSERT_EQ(std::memcmp(r.x.data(), s.x.data(), sizeof s.x), 0) << "x at step " << s.k;
      ASSERT_EQ(std::memcmp(&r.u, &s.u, sizeof s.u), 0) << "u at step " << s.k;
      ++compared;
    });
  } catch (const fmi::FmuError& err) {
    failure = err.what();
  }
  EXPECT_EQ(compared, at);
  EXPECT_NE(failure.find("diverged at step " + std::to_string(at)), std::string::npos) << failure;
}

TEST(Fmi, AStepOtherThanTheParameterHIsAnErrorNamingIt) {
  const auto e = export_pair("paper_r10.yaml", 2);
  fmi::Fmu plant(e->plant);
  fmi::FmuInstance p(plant, "plant");
  p.begin_initialization(1.0);
  p.end_initialization();
  try {
    p.do_step(0.0, 0.002);
    FAIL() << "a 2 ms step on a 1 ms plant was taken";
  } catch (const fmi::FmuError& x) {
    EXPECT_NE(std::string(x.what()).find("is not the parameter h = 0.001 s"), std::string::npos)
        << x.what();
  }
}

TEST(Fmi, ParametersSetBeforeInitializationChangeThePlant) {
  const auto e = export_pair("paper_r10.yaml", 3);
  fmi::Fmu plant(e->plant);
  auto first_x2 = [&](double k_stiffness) {
    fmi::FmuInstance p(plant, "plant");
    p.begin_initialization(1.0);
    p.set(plant.vr("k"), k_stiffness);
    p.set(plant.vr("x0_1"), 0.1);
    p.end_initialization();
    p.do_step(0.0, 0.001);
    EXPECT_THROW(p.set(plant.vr("k"), 1.0), fmi::FmuError);  // fixed after initialization
    return p.get(plant.vr("x2"));
  };
  EXPECT_NE(first_x2(31.0), first_x2(62.0));
}

TEST(Fmi, ZipRoundTripKeepsNamesBytesAndModes) {
  const std::vector<fmi::ZipEntry> in{{"a.txt", "hello", false},
                                      {"b/c.so", std::string("\0\x01\xff", 3), true}};
  const auto out = fmi::unzip_bytes(fmi::zip_bytes(in));
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[1].name, "b/c.so");
  EXPECT_EQ(out[1].data, in[1].data);
  EXPECT_TRUE(out[1].executable);
  EXPECT_EQ(fmi::crc32("123456789"), 0xCBF43926u);  // the check value of CRC-32
  std::string bad = fmi::zip_bytes({{"../evil", "x", false}});
  EXPECT_THROW(fmi::unzip_bytes(bad), std::runtime_error);
}

}  // namespace
