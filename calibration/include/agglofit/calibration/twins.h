#pragma once
// Synthetic twins: the diametral curves of several packings at known bond parameters, the data of a
// twin experiment (a fit to them should recover the parameters). Simulations, never measurements.
#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>

#include "agglofit/calibration/fit_run.h"

namespace agglofit::calibration {

struct TwinJob {
  nlohmann::json scenario;                   // overrides applied
  double E_b_MPa = 220.0, sigma_c_MPa = 12.0;  // sigma_c = tau_c
  std::uint64_t first_seed = 1;
  std::size_t replicates = 3;
  // A lab discards a tablet that slid or rolled between the platens: with this, a packing whose curve
  // fails the seating check (SeatingCheck::Passed) is replaced by the next unused seed, trying at most
  // max_seeds seeds in all.
  bool discard_unseated = false;
  double seating_tolerance = 0.1;  // SeatingCheck::Passed's
  std::size_t max_seeds = 0;       // 0: 4 x replicates
  std::string cache = "out/tablets";
  PreparationProgress preparation;
};

struct Twin {
  std::size_t replicate = 0;     // 0-based
  std::uint64_t packing_seed = 0;
  protocol::ProtocolResult result;
};

// Prepares the packings, then runs each one's bonded stage at the job's bond parameters and hands
// the twin to `on_twin` as soon as it is done (a long run leaves its finished replicates behind).
// Throws std::runtime_error when discard_unseated has not found `replicates` seated packings among
// max_seeds seeds (std::invalid_argument when max_seeds < replicates).
void SynthesiseTwins(const TwinJob& job, const std::function<void(const Twin&)>& on_twin);

}  // namespace agglofit::calibration
