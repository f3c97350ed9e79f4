// plant: {fmu: ...} (fmi/fjr/fmi/fmu_plant.hpp): the plant FMU exported from a scenario, as the
// plant of `fjr run --in-process`, gives the bits and J of the built-in plant (FMI 2 and 3, one
// member and an ensemble: one instance per member); what it lacks or cannot do is refused with
// a message naming it.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <map>
#include <vector>

#include "fjr/config/parse.hpp"
#include "fjr/core/input_error.hpp"
#include "fjr/fmi/fmu_plant.hpp"
#include "fjr/runtime/runners.hpp"
#include "plant_fmu_export.hpp"

using namespace fjr;

namespace {

using Rows = std::map<std::uint32_t, std::vector<TraceRow>>;

Scenario paper() {
  return load_scenario(std::string(FJR_SOURCE_ROOT) + "/scenarios/paper_r10.yaml", Use::run);
}

EpisodeOutcome run(const EpisodeSpec& e, Rows& rows, const PlantFactory& f) {
  std::vector<std::uint32_t> all;
  for (std::uint32_t m = 0; m < e.members.size(); ++m) all.push_back(m);
  return run_in_process(
      e, [&](std::uint32_t m, const TraceRow& r) { rows[m].push_back(r); }, all, 1, {}, f);
}

bool same(const void* a, const void* b, std::size_t n) {
  return std::memcmp(a, b, n) == 0;
}

// J0: member 0's J (built-in).
void expect_fmu_plant_gives_built_in_bits(const EpisodeSpec& e, int version, double& J0) {
  const auto fmu = fjr::testing::export_plant(paper(), version, "fmu-plant");
  PlantFmuSpec spec;
  spec.path = fmu->fmu;
  Rows built_in, from_fmu;
  const EpisodeOutcome a = run(e, built_in, {});
  const EpisodeOutcome b = run(e, from_fmu, fmi::fmu_plant_factory(spec));
  ASSERT_EQ(b.members.size(), e.members.size());
  for (std::uint32_t m = 0; m < e.members.size(); ++m) {
    ASSERT_EQ(b.members[m].status, Status::ok) << b.members[m].reason;
    EXPECT_TRUE(same(&a.members[m].J, &b.members[m].J, sizeof(double)))
        << a.members[m].J << " vs " << b.members[m].J;
    EXPECT_TRUE(same(&a.members[m].J_e, &b.members[m].J_e, sizeof(double)));
    ASSERT_EQ(built_in[m].size(), from_fmu[m].size());
    ASSERT_EQ(from_fmu[m].size(), static_cast<std::size_t>(e.steps + 1));
    for (std::size_t k = 0; k < built_in[m].size(); ++k) {
      const TraceRow &x = built_in[m][k], &y = from_fmu[m][k];
      ASSERT_TRUE(same(x.x.data(), y.x.data(), sizeof x.x)) << "member " << m << " step " << k;
      ASSERT_TRUE(same(&x.u, &y.u, sizeof x.u)) << "member " << m << " step " << k;
    }
  }
  J0 = a.members[0].J;
}

// J > 5.6: the paper's zoh case at 1 ms, not an empty run.
TEST(FmuPlant, Fmi2PlantFmuInProcessGivesTheBuiltInBitsAndJ) {
  double J = 0.0;
  expect_fmu_plant_gives_built_in_bits(paper().episode, 2, J);
  EXPECT_GT(J, 5.6);
}
TEST(FmuPlant, Fmi3PlantFmuInProcessGivesTheBuiltInBitsAndJ) {
  double J = 0.0;
  expect_fmu_plant_gives_built_in_bits(paper().episode, 3, J);
  EXPECT_GT(J, 5.6);
}

TEST(FmuPlant, EnsembleMembersAreInstancesOfOneFmuWithTheBuiltInBits) {
  EpisodeSpec e = paper().episode;
  e.steps = 2000;
  const Gains g = e.members[0].gains;
  e.members.resize(3, e.members[0]);
  for (std::size_t m = 1; m < 3; ++m)
    for (std::size_t i = 0; i < 4; ++i)
      e.members[m].gains[i] = g[i] * (1.0 - 0.1 * static_cast<double>(m));
  double J = 0.0;
  expect_fmu_plant_gives_built_in_bits(e, 2, J);
  EXPECT_GT(J, 0.0);
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(FmuPlant, AnFmuWithoutTheMappedVariableIsRefusedNamingItAndTheKey) {
  const auto fmu = fjr::testing::export_plant(paper(), 2, "fmu-plant-vars");
  PlantFmuSpec spec;
  spec.path = fmu->fmu;
  spec.x[2] = "theta_dot";
  const std::string m = message_of([&] { fmi::fmu_plant_factory(spec); });
  EXPECT_NE(m.find("no Float64 output named 'theta_dot' (plant.outputs.x3)"), std::string::npos)
      << m;
  spec = PlantFmuSpec{};
  spec.path = fmu->fmu;
  spec.u = "x1";  // an output, not an input
  EXPECT_NE(message_of([&] { fmi::fmu_plant_factory(spec); }).find("input named 'x1'"),
            std::string::npos);
  spec.path = fmu->dir.string() + "/not_there.fmu";
  EXPECT_NE(message_of([&] { fmi::fmu_plant_factory(spec); }).find("plant.fmu: "),
            std::string::npos);
}

TEST(FmuPlant, OtherNodesThanTheFmuReportsAreRefused) {
  const auto fmu = fjr::testing::export_plant(paper(), 2, "fmu-plant-nodes");
  PlantFmuSpec spec;
  spec.path = fmu->fmu;
  EpisodeSpec e = paper().episode;
  e.nodes += 1;
  const PlantFactory f = fmi::fmu_plant_factory(spec);
  EXPECT_NE(message_of([&] { f(e); }).find("Gauss-Legendre node"), std::string::npos);
  e.nodes -= 2;
  EXPECT_NE(message_of([&] { f(e); }).find("more than the episode's nodes"), std::string::npos);
}

// The scenario key: parsed with the mapping, the file checked with FILE:LINE:COL, and what an FMU
// plant cannot do refused (fjr optimize off the scenario's grid, nodes and hold included).
TEST(FmuPlant, ScenarioKeyIsParsedCheckedAndLimited) {
  const auto fmu = fjr::testing::export_plant(paper(), 2, "fmu-plant-key");
  const std::string where = (fmu->dir / "s.yaml").string();
  const std::string head = "T: 1\nh: 0.001\nplant: {fmu: ";
  const Scenario s =
      parse_scenario(head + fmu->fmu + ", inputs: {u: tau}, outputs: {x4: w}}\n", where, Use::run);
  EXPECT_EQ(s.plant_fmu.path, fmu->fmu);
  EXPECT_EQ(s.plant_fmu.u, "tau");
  EXPECT_EQ(s.plant_fmu.x[3], "w");
  EXPECT_EQ(s.plant_fmu.x[0], "x1");
  auto refused = [&](const std::string& text, Use use) {
    return message_of([&] { parse_scenario(text, where, use); });
  };
  EXPECT_NE(refused(head + "missing.fmu}\n", Use::run).find(where + ":3:14: key 'plant.fmu'"),
            std::string::npos)
      << refused(head + "missing.fmu}\n", Use::run);
  const std::string ok = head + fmu->fmu + "}\n";
  EXPECT_NE(refused(ok + "hold: affine\n", Use::run).find("'hold'"), std::string::npos);
  EXPECT_NE(
      refused(ok + "disturbances: {motor_noise: {sigma: 0.1}}\n", Use::run).find("'disturbances'"),
      std::string::npos);
  // fjr optimize tunes against it only on the scenario's grid, nodes and hold (docs/fmi.md).
  EXPECT_NE(refused(ok, Use::optimize).find("'optimizer.hold'"), std::string::npos);
  EXPECT_NE(refused(ok + "optimizer: {hold: zoh}\n", Use::optimize).find("'optimizer.h'"),
            std::string::npos);
  EXPECT_NE(refused(ok + "optimizer: {hold: zoh, h: 0.001, nodes: 6}\n", Use::optimize)
                .find("'optimizer.nodes'"),
            std::string::npos);
  EXPECT_NE(refused(ok + "optimizer: {hold: zoh, h: 0.001, nodes: 2}\n", Use::optimize)
                .find("'optimizer.finish'"),
            std::string::npos);
  EXPECT_NO_THROW(parse_scenario(ok + "optimizer: {hold: zoh, h: 0.001, nodes: 2, finish: none}\n",
                                 where, Use::optimize));
  EXPECT_NE(refused(ok + "members: [{gains: [1, 2, 3, 4], plant: {k: 40}}]\n", Use::run)
                .find("members[0].plant"),
            std::string::npos);
}

}  // namespace
