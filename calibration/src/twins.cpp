#include "agglofit/calibration/twins.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "agglofit/protocol/bonded_stage.h"

namespace agglofit::calibration {

void SynthesiseTwins(const TwinJob& job, const std::function<void(const Twin&)>& on_twin) {
  nlohmann::json j = job.scenario;
  protocol::ApplyOverride(j, "engine.bond.E_b_Pa=" + nlohmann::json(job.E_b_MPa * 1e6).dump());
  protocol::ApplyOverride(j, "engine.bond.sigma_c_Pa=" + nlohmann::json(job.sigma_c_MPa * 1e6).dump());
  protocol::ApplyOverride(j, "engine.bond.tau_c_Pa=" + nlohmann::json(job.sigma_c_MPa * 1e6).dump());
  protocol::ProtocolOptions options;
  options.stop = job.preparation.interrupted;  // a twin's run reports nothing: it is asked instead
  const std::size_t max_seeds = job.max_seeds > 0 ? job.max_seeds : 4 * job.replicates;
  if (job.discard_unseated && max_seeds < job.replicates)
    throw std::invalid_argument("synth: " + std::to_string(max_seeds) + " seeds cannot give " +
                                std::to_string(job.replicates) + " replicates");
  std::size_t made = 0;
  std::uint64_t next = job.first_seed;  // PrepareTablets may pass over seeds whose preparation failed
  // In batches of the replicates still missing, so that the packings are prepared one per thread.
  while (made < job.replicates) {
    const std::size_t batch = job.replicates - made;
    if (job.discard_unseated && next - job.first_seed + batch > max_seeds)
      throw std::runtime_error("synth: only " + std::to_string(made) + " of " + std::to_string(job.replicates) +
                               " packings were seated between the platens among the " +
                               std::to_string(next - job.first_seed) + " seeds tried from " + std::to_string(job.first_seed) + " on (at most " +
                               std::to_string(max_seeds) + ")");
    std::vector<Tablet> tablets = PreparePackings(job.scenario, next, batch, job.cache, job.preparation);
    for (Tablet& t : tablets) {
      Twin twin;
      twin.packing_seed = t.state.scenario.at("sample").at("seed").get<std::uint64_t>();
      next = std::max(next, twin.packing_seed + 1);
      twin.result = protocol::RunBondedStage(std::move(t.state), j, options);
      if (job.discard_unseated && !twin.result.diametral.seating_check.Passed(job.seating_tolerance)) {
        if (job.preparation.seed_replaced)
          job.preparation.seed_replaced(twin.packing_seed, "the tablet slid or rolled between the platens (seating check)");
        continue;
      }
      twin.replicate = made++;
      on_twin(twin);
    }
  }
}

}  // namespace agglofit::calibration
