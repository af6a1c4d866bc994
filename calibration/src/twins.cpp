#include "agglofit/calibration/twins.h"

#include "agglofit/protocol/bonded_stage.h"

namespace agglofit::calibration {

void SynthesiseTwins(const TwinJob& job, const std::function<void(const Twin&)>& on_twin) {
  std::vector<Tablet> tablets = PreparePackings(job.scenario, job.first_seed, job.replicates, job.cache, job.preparation);
  for (std::size_t r = 0; r < job.replicates; ++r) {
    Twin twin;
    twin.replicate = r;
    twin.packing_seed = tablets[r].state.scenario.at("sample").at("seed").get<std::uint64_t>();
    nlohmann::json j = job.scenario;
    protocol::ApplyOverride(j, "engine.bond.E_b_Pa=" + nlohmann::json(job.E_b_MPa * 1e6).dump());
    protocol::ApplyOverride(j, "engine.bond.sigma_c_Pa=" + nlohmann::json(job.sigma_c_MPa * 1e6).dump());
    protocol::ApplyOverride(j, "engine.bond.tau_c_Pa=" + nlohmann::json(job.sigma_c_MPa * 1e6).dump());
    protocol::ProtocolOptions options;
    options.stop = job.preparation.interrupted;  // a twin's run reports nothing: it is asked instead
    twin.result = protocol::RunBondedStage(std::move(tablets[r].state), j, options);
    on_twin(twin);
  }
}

}  // namespace agglofit::calibration
