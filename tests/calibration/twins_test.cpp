// Synthetic twins that a lab would keep (calibration/twins.h, `agglofit synth --discard-unseated`): a
// packing that slid or rolled between the platens is replaced by the next seed. Which of the shared
// "lab" tablets slid is read from their own curves (the fixture twin_lab ran them at the twin
// parameters), with the seating check applied here to the rows.
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "agglofit/calibration/twins.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

namespace fs = std::filesystem;

bool CurvePassesSeating(const std::vector<protocol::CurveRow>& rows) {
  const auto peak = std::max_element(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.sigma1 < b.sigma1; });
  return protocol::CheckSeating(rows, static_cast<std::size_t>(peak - rows.begin())).Passed();
}

TEST(Synth, ReplacesATabletThatSlidBetweenThePlatensByTheNextSeatedOne) {
  const shared::TwinGroup& g = shared::kTwinLab;
  std::vector<std::uint64_t> seeds;
  std::vector<bool> seated;
  for (std::uint64_t s = g.first_seed; s < g.first_seed + 2 * g.count; ++s)
    if (fs::exists(shared::TwinCurvePath(g, s))) {
      seeds.push_back(s);
      seated.push_back(CurvePassesSeating(shared::ReadRows(shared::TwinCurvePath(g, s))));
    }
  const auto slid = std::find(seated.begin(), seated.end(), false);
  ASSERT_NE(slid, seated.end()) << "none of the " << seeds.size() << " shared lab tablets slid: nothing to replace";
  const std::size_t k = static_cast<std::size_t>(slid - seated.begin());
  std::vector<std::uint64_t> expected;  // the next two seated tablets from the slid one on
  for (std::size_t i = k; i < seeds.size() && expected.size() < 2; ++i)
    if (seated[i]) expected.push_back(seeds[i]);
  ASSERT_EQ(expected.size(), 2u) << "fewer than two seated shared tablets after seed " << seeds[k];

  calibration::TwinJob job;
  job.scenario = shared::TwinScenario();
  job.E_b_MPa = shared::kTwinEb;
  job.sigma_c_MPa = shared::kTwinSigmaC;
  job.first_seed = seeds[k];
  job.replicates = 2;
  job.discard_unseated = true;
  job.cache = g.Cache();
  std::vector<std::uint64_t> replaced, made;
  job.preparation.seed_replaced = [&](std::uint64_t s, const std::string&) { replaced.push_back(s); };
  calibration::SynthesiseTwins(job, [&](const calibration::Twin& t) {
    EXPECT_EQ(t.replicate, made.size());
    EXPECT_TRUE(t.result.diametral.seating_check.Passed()) << "seed " << t.packing_seed;
    made.push_back(t.packing_seed);
  });
  EXPECT_EQ(made, expected);
  ASSERT_FALSE(replaced.empty());
  EXPECT_EQ(replaced.front(), seeds[k]);
  for (std::uint64_t s : replaced) EXPECT_EQ(std::count(made.begin(), made.end(), s), 0) << "seed " << s;

  // Without the option the slid tablet is kept, as the curves were made.
  job.discard_unseated = false;
  job.replicates = 1;
  made.clear();
  calibration::SynthesiseTwins(job, [&](const calibration::Twin& t) { made.push_back(t.packing_seed); });
  EXPECT_EQ(made, std::vector<std::uint64_t>{seeds[k]});

  // Two seeds from the slid one cannot give two seated tablets: the error says how many they gave.
  ASSERT_LT(k + 1, seeds.size());
  ASSERT_EQ(seeds[k + 1], seeds[k] + 1) << "the shared tablets skip a seed";
  const std::string found = "only " + std::to_string(seated[k + 1] ? 1 : 0) + " of 2 packings were seated";
  job.discard_unseated = true;
  job.replicates = 2;
  job.max_seeds = 2;
  std::string error;
  try {
    calibration::SynthesiseTwins(job, [](const calibration::Twin&) {});
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find(found), std::string::npos) << error;
}

}  // namespace
}  // namespace agglofit::testing
