// Checkpoints: continuing is bit-exact; damaged files are refused with a clear message.
#include "agglofit/engine/checkpoint.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "agglofit/engine/observables.h"
#include "scenarios.h"

namespace agglofit::testing {
namespace {

TEST(Checkpoint, ContinuingFromACheckpointIsBitExact) {
  DieScenario d = SmallDie(500, 8);
  const Model model = d.model;
  Simulation straight(model, d.state);
  Simulation first_half(model, d.state);
  { const StepStatus st_ = straight.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  { const StepStatus st_ = first_half.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  straight.FormBonds();
  first_half.FormBonds();
  { const StepStatus st_ = straight.Run(150); ASSERT_TRUE(st_.ok()) << st_.message; }
  { const StepStatus st_ = first_half.Run(150); ASSERT_TRUE(st_.ok()) << st_.message; }
  const std::string path = ScratchPath("continue.ckpt");
  SaveCheckpoint(path, first_half.state(), "{\"stage\": \"test\"}");
  { const StepStatus st_ = straight.Run(250); ASSERT_TRUE(st_.ok()) << st_.message; }

  LoadedCheckpoint loaded = LoadCheckpoint(path);
  EXPECT_EQ("{\"stage\": \"test\"}", loaded.metadata);
  Simulation resumed(model, std::move(loaded.state));  // FormBonds leaves the model as it was
  { const StepStatus st_ = resumed.Run(250); ASSERT_TRUE(st_.ok()) << st_.message; }
  EXPECT_EQ(TrajectoryHash(straight.state().particles), TrajectoryHash(resumed.state().particles));
  EXPECT_EQ(straight.state().bonds.CountIntact(), resumed.state().bonds.CountIntact());
  EXPECT_EQ(straight.state().step, resumed.state().step);
  std::filesystem::remove(path);
}

// A format-3 file (bonds without damage) still reads: the same bonds, undamaged. The file is the
// format-4 one with each bond record cut to its first 13 doubles, the version, length and checksum
// rewritten.
TEST(Checkpoint, AFormat3FileReadsWithItsBondsUndamaged) {
  Model m = ModelFrom({{"bond", {{"radius_rule", "fixed"}, {"radius_m", 5e-6}}}});
  m.gravity = Vec3::Zero();
  Simulation sim(m, TwoSpheres(20e-6, 20e-6, 39.9e-6, Vec3(-1e-3, 0, 0), Vec3(1e-3, 0, 0)));
  sim.FormBonds();
  { const StepStatus st_ = sim.Run(50); ASSERT_TRUE(st_.ok()) << st_.message; }
  sim.mutable_state().bonds.state[0].damage = 0.25;
  const ParallelBondState bond = sim.state().bonds.state[0];
  ASSERT_NE(0.0, bond.fn);
  const std::string path = ScratchPath("format3.ckpt");
  SaveCheckpoint(path, sim.state());
  std::string file;
  {
    std::ifstream in(path, std::ios::binary);
    file.assign(std::istreambuf_iterator<char>(in), {});
  }
  constexpr std::size_t kHeader = 16 + 4 + 8;
  std::string payload = file.substr(kHeader, file.size() - kHeader - 8);
  std::string record(8 + sizeof(ParallelBondState), '\0');
  const std::uint64_t count = 1;
  std::memcpy(record.data(), &count, 8);
  std::memcpy(record.data() + 8, &bond, sizeof(ParallelBondState));
  const std::size_t at = payload.find(record);
  ASSERT_NE(std::string::npos, at);
  ASSERT_EQ(std::string::npos, payload.find(record, at + 1));
  payload.erase(at + 8 + 13 * sizeof(double), sizeof(double));  // the damage, stored last
  const std::uint32_t version = 3;
  const std::uint64_t length = payload.size(), sum = Fnv1a(payload.data(), payload.size());
  std::string v3 = file.substr(0, 16);
  v3.append(reinterpret_cast<const char*>(&version), 4);
  v3.append(reinterpret_cast<const char*>(&length), 8);
  v3 += payload;
  v3.append(reinterpret_cast<const char*>(&sum), 8);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << v3;

  const LoadedCheckpoint loaded = LoadCheckpoint(path);
  std::filesystem::remove(path);
  ASSERT_EQ(1u, loaded.state.bonds.size());
  const ParallelBondState& read = loaded.state.bonds.state[0];
  EXPECT_EQ(0.0, read.damage);
  EXPECT_EQ(bond.rb, read.rb);
  EXPECT_EQ(bond.kn_b, read.kn_b);
  EXPECT_EQ(bond.kt_b, read.kt_b);
  EXPECT_EQ(bond.sigma_c, read.sigma_c);
  EXPECT_EQ(bond.tau_c, read.tau_c);
  EXPECT_EQ(bond.fn, read.fn);
  EXPECT_EQ(bond.ft, read.ft);
  EXPECT_EQ(bond.mn, read.mn);
  EXPECT_EQ(bond.mt, read.mt);
  EXPECT_EQ(TrajectoryHash(sim.state().particles), TrajectoryHash(loaded.state.particles));
}

class DamagedCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    DieScenario d = SmallDie(200, 3);
    Simulation sim(d.model, std::move(d.state));
    { const StepStatus st_ = sim.Run(20); ASSERT_TRUE(st_.ok()) << st_.message; }
    SaveCheckpoint(path_, sim.state());
    std::ifstream in(path_, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), {});
  }
  void TearDown() override { std::filesystem::remove(path_); }
  void Write(const std::string& b) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out << b;
  }
  std::string ErrorOf() {
    try {
      LoadCheckpoint(path_);
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "";
  }
  std::string path_ = ScratchPath("damaged.ckpt");
  std::string bytes_;
};

TEST_F(DamagedCheckpoint, FlippedByteFailsTheChecksum) {
  std::string b = bytes_;
  b[b.size() / 2] ^= 0x10;
  Write(b);
  EXPECT_NE(std::string::npos, ErrorOf().find("checksum mismatch"));
}

TEST_F(DamagedCheckpoint, TruncatedFileIsReported) {
  Write(bytes_.substr(0, bytes_.size() - 100));
  EXPECT_NE(std::string::npos, ErrorOf().find("truncated"));
}

TEST_F(DamagedCheckpoint, OtherFileIsNotACheckpoint) {
  Write("{\"not\": \"a checkpoint\"}");
  EXPECT_NE(std::string::npos, ErrorOf().find("not an agglofit checkpoint"));
}

TEST_F(DamagedCheckpoint, MissingFileIsReported) {
  std::filesystem::remove(path_);
  EXPECT_NE(std::string::npos, ErrorOf().find("cannot open"));
}

}  // namespace
}  // namespace agglofit::testing
