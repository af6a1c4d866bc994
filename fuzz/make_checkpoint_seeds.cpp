// Writes the checkpoint fuzz target's seeds: the payloads of the four checkpoints (filling to
// relaxation) of a real protocol run on a 30-particle tablet, each behind the version byte that
// checkpoint_reader_fuzz.cpp reads first.
//   make_checkpoint_seeds OUT_DIR
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/protocol/protocol.h"

int main(int argc, char** argv) {
  using namespace agglofit;
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_checkpoint_seeds OUT_DIR\n");
    return 2;
  }
  const std::string out = argv[1], dir = out + "/run";
  const nlohmann::json scenario = {
      {"sample", {{"particles", 30}, {"seed", 7}}},
      {"compaction", {{"sigma_z_Pa", 38e6}, {"piston_speed_m_s", 4e-3}}},
      {"relaxation", {{"kinetic_energy_ratio", 0.05}, {"min_steps", 200}}}};
  protocol::ProtocolOptions opt;
  opt.checkpoint_dir = dir;
  opt.last_stage = protocol::Stage::kRelaxation;
  protocol::RunProtocol(protocol::ParseScenario(scenario), opt);
  constexpr std::size_t kHeader = 16 + 4 + 8;
  for (int k = 0; k <= static_cast<int>(protocol::Stage::kRelaxation); ++k) {
    const auto stage = static_cast<protocol::Stage>(k);
    std::ifstream in(protocol::CheckpointPath(dir, stage), std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), {});
    const char version = static_cast<char>(engine::kCheckpointVersion - engine::kOldestReadableCheckpointVersion);
    std::ofstream(out + "/" + protocol::StageName(stage) + "_30", std::ios::binary)
        << version << file.substr(kHeader, file.size() - kHeader - 8);
  }
  std::filesystem::remove_all(dir);
  return 0;
}
