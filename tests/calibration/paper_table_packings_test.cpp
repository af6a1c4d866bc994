// The table on several packings, on the shared loose tablets: each point's sigma_f is the mean of the
// single-packing tables' and its sd their sample sd; where the packings agree on the mode, so does
// the combined call.
#include <cmath>
#include <cstdint>
#include <vector>

#include "agglofit/calibration/paper_table.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

PaperTable TableOn(const std::vector<std::uint64_t>& seeds) {
  PaperTableJob job;
  job.scenario = shared::LooseScenario();
  job.cache = shared::LooseCache();
  job.variants = ReadPaperVariants(ReadJsonFile(std::string(AGGLOFIT_SOURCE_DIR) + "/data/paper_facts.json"));
  job.grid_E_b = {100};
  job.grid_sigma_c = {5};
  job.tablet_seeds = seeds;
  return RunPaperTable(job);
}

TEST(PaperTablePackings, EachPointIsTheMeanOfItsPackingsWithTheirSampleSd) {
  const std::uint64_t a = shared::kLooseSeeds[0], b = shared::kLooseSeeds[1];
  const PaperTable both = TableOn({a, b}), only_a = TableOn({a}), only_b = TableOn({b});
  ASSERT_EQ(both.rows.size(), 6u);
  EXPECT_EQ(both.runs, 2 * 7u);  // six forward points and one grid cell, on each packing
  EXPECT_EQ(only_a.runs, 7u);
  std::vector<std::pair<TablePoint, std::pair<TablePoint, TablePoint>>> points;
  for (std::size_t k = 0; k < 6; ++k)
    points.push_back({both.rows[k].forward, {only_a.rows[k].forward, only_b.rows[k].forward}});
  points.push_back({both.grid[0], {only_a.grid[0], only_b.grid[0]}});
  bool some_differ = false;
  for (const auto& [two, one] : points) {
    const double x = one.first.sigma_f, y = one.second.sigma_f;
    EXPECT_NEAR(two.sigma_f, 0.5 * (x + y), 1e-12 * x);
    EXPECT_NEAR(two.sigma_f_sd, std::abs(x - y) / std::sqrt(2.0), 1e-12 * x);  // sample sd of two values
    EXPECT_EQ(one.first.sigma_f_sd, 0.0);
    some_differ = some_differ || x != y;
    // Each packing's probabilities favour the mode: so does their mean.
    if (one.first.mode == one.second.mode) EXPECT_EQ(two.mode, one.first.mode) << two.E_b << " / " << two.sigma_c;
  }
  EXPECT_TRUE(some_differ) << "two packings gave the same sigma_f everywhere";
}

}  // namespace
}  // namespace agglofit::testing
