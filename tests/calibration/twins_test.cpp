// Synthetic twins that a lab would keep (calibration/twins.h, `agglofit synth --discard-unseated`): a
// packing whose curve fails the seating check is replaced by the next seed. On the shared 1,000-
// particle "lab" tablets (none of which slides at the default 10 %), the check's tolerance is set
// between the tablets' own seating figures, measured first without the option, so that some fail.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include "agglofit/calibration/twins.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

calibration::TwinJob LabJob(std::size_t replicates) {
  calibration::TwinJob job;
  job.scenario = shared::TwinScenario();
  job.E_b_MPa = shared::kTwinEb;
  job.sigma_c_MPa = shared::kTwinSigmaC;
  job.first_seed = shared::kTwinLab.first_seed;
  job.replicates = replicates;
  job.cache = shared::kTwinLab.Cache();
  return job;
}

double Worst(const protocol::SeatingCheck& c) { return std::max(c.force_imbalance, c.pre_peak_drop); }

TEST(Synth, ReplacesATabletThatFailsTheSeatingCheckByTheNextSeatedOne) {
  // Six tablets as they come, each with its seating figure.
  std::vector<std::uint64_t> seeds;
  std::vector<double> worst;
  std::vector<bool> kept_load;  // the check's other half, which no tolerance moves
  calibration::SynthesiseTwins(LabJob(6), [&](const calibration::Twin& t) {
    seeds.push_back(t.packing_seed);
    worst.push_back(Worst(t.result.diametral.seating_check));
    kept_load.push_back(t.result.diametral.seating_check.load_lost <= 0.5);
  });
  ASSERT_EQ(seeds.size(), 6u);
  std::vector<double> sorted = worst;
  std::sort(sorted.begin(), sorted.end());
  ASSERT_LT(sorted[1], sorted[2]) << "two tablets with the same seating figure";
  const double tolerance = 0.5 * (sorted[1] + sorted[2]);  // two pass, four fail
  std::vector<std::uint64_t> expected, expected_replaced;
  for (std::size_t i = 0; i < seeds.size() && expected.size() < 2; ++i)
    (worst[i] <= tolerance && kept_load[i] ? expected : expected_replaced).push_back(seeds[i]);

  calibration::TwinJob job = LabJob(2);
  job.discard_unseated = true;
  job.seating_tolerance = tolerance;
  job.max_seeds = 6;
  std::vector<std::uint64_t> made, replaced;
  job.preparation.seed_replaced = [&](std::uint64_t s, const std::string&) { replaced.push_back(s); };
  calibration::SynthesiseTwins(job, [&](const calibration::Twin& t) {
    EXPECT_EQ(t.replicate, made.size());
    EXPECT_TRUE(t.result.diametral.seating_check.Passed(tolerance)) << "seed " << t.packing_seed;
    made.push_back(t.packing_seed);
  });
  EXPECT_EQ(made, expected) << "the first two seated tablets, in seed order";
  EXPECT_EQ(replaced, expected_replaced) << "every tablet before them that failed, and no other";

  // Fewer seeds than it takes: the error says how many seated tablets they gave.
  job.max_seeds = 2;
  const int in_first_two = (worst[0] <= tolerance && kept_load[0]) + (worst[1] <= tolerance && kept_load[1]);
  std::string error;
  try {
    calibration::SynthesiseTwins(job, [](const calibration::Twin&) {});
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  if (in_first_two == 2) {
    EXPECT_EQ(error, "");
  } else {
    EXPECT_NE(error.find("only " + std::to_string(in_first_two) + " of 2 packings were seated"), std::string::npos) << error;
  }
  job.max_seeds = 1;
  EXPECT_THROW(calibration::SynthesiseTwins(job, [](const calibration::Twin&) {}), std::invalid_argument);
}

}  // namespace
}  // namespace agglofit::testing
