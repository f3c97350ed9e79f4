// plant: {fmu: ...} over DDS: fjr-plant hosting the plant FMU exported from the scenario gives,
// in a distributed `fjr run`, the bits, J and metrics of the built-in plant in-process (every
// trace row). Domain ids 105 to 107 (CONTRIBUTING.md).
#include <gtest/gtest.h>

#include "dds_runs.hpp"
#include "plant_fmu_export.hpp"

using namespace fjr;
using namespace fjr::testing;

namespace {

void expect_distributed_fmu_plant_is_built_in(Scenario s, int version) {
  const auto fmu = export_plant(s, version, "dds-fmu-plant");
  const RunResult built_in = in_process(s);
  s.plant_fmu.path = fmu->fmu;
  const RunResult remote = distributed(s);
  ASSERT_EQ(remote.out.members.size(), s.episode.members.size());
  for (std::uint32_t m = 0; m < s.episode.members.size(); ++m) {
    ASSERT_EQ(remote.out.members[m].status, Status::ok) << remote.out.members[m].reason;
    expect_member_identical(built_in, remote, m, m);
  }
  EXPECT_GT(built_in.out.members[0].J, 0.0);
}

TEST(FmuPlant, Fmi2PlantFmuInFjrPlantGivesTheBuiltInBits) {
  expect_distributed_fmu_plant_is_built_in(paper(105), 2);
}

TEST(FmuPlant, Fmi3PlantFmuEnsembleInFjrPlantGivesTheBuiltInBits) {
  Scenario s = paper(106);
  s.episode.steps = 2000;
  s.episode.members.resize(3, s.episode.members[0]);
  s.episode.members[1].gains[0] *= 0.9;
  s.episode.members[2].gains[3] *= 0.8;
  expect_distributed_fmu_plant_is_built_in(s, 3);
}

// The FMU really is the plant of the remote lane: exported from a stiffer robot (k = 40), it
// gives the bits of the built-in plant with k = 40, which are not the nominal ones.
TEST(FmuPlant, FjrPlantStepsTheFmuNotItsOwnPlant) {
  Scenario stiff = paper(107);
  stiff.episode.steps = 1000;
  stiff.episode.plant.k = 40.0;
  const auto fmu = export_plant(stiff, 2, "dds-fmu-stiff");
  const RunResult stiff_built_in = in_process(stiff);
  Scenario s = paper(107);
  s.episode.steps = 1000;
  const RunResult nominal = in_process(s);
  s.plant_fmu.path = fmu->fmu;
  const RunResult remote = distributed(s);
  ASSERT_EQ(remote.out.members.at(0).status, Status::ok) << remote.out.members[0].reason;
  expect_member_identical(stiff_built_in, remote, 0, 0);
  EXPECT_FALSE(same_bits(nominal.out.members[0].J, remote.out.members[0].J));
}

}  // namespace
