// Checkpoints: continuing is bit-exact; damaged files are refused with a clear message.
#include "agglofit/engine/checkpoint.h"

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
