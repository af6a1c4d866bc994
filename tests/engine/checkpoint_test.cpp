// Checkpoints: continuing is bit-exact; damaged files are refused with a clear message.
#include "agglofit/engine/checkpoint.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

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

TEST_F(DamagedCheckpoint, ADirectoryIsReportedAsNotAFile) {
  std::filesystem::remove(path_);
  std::filesystem::create_directory(path_);
  EXPECT_NE(std::string::npos, ErrorOf().find("not a regular file"));
}

// Files with a valid checksum whose contents disagree with themselves: a state altered after a
// real run (a compacted die, then two bonded spheres with a break logged) and written by the writer,
// which computes the checksum. Each must be refused at load time, naming the field, before the step
// loop indexes with it.
class InconsistentCheckpoint : public ::testing::Test {
 protected:
  void SetUp() override {
    DieScenario d = SmallDie(200, 3);
    Simulation sim(d.model, std::move(d.state));
    { const StepStatus st_ = sim.Run(20); ASSERT_TRUE(st_.ok()) << st_.message; }
    die_ = sim.state();
    ASSERT_GT(die_.pairs.size(), 0u);
    ASSERT_GE(die_.pairs.schedule.strip_start.size(), 2u);
    ASSERT_FALSE(die_.walls.empty());
    Model m = ModelFrom({{"bond", {{"radius_rule", "fixed"}, {"radius_m", 5e-6}}}});
    m.gravity = Vec3::Zero();
    Simulation pair(m, TwoSpheres(20e-6, 20e-6, 39.9e-6, Vec3(-1e-3, 0, 0), Vec3(1e-3, 0, 0)));
    pair.FormBonds();
    { const StepStatus st_ = pair.Run(5); ASSERT_TRUE(st_.ok()) << st_.message; }
    bonded_ = pair.state();
    bonded_.bonds.breaks.push_back({0, 1, Vec3::Zero(), 0.0, 1, BondBreak::kTension});
    ASSERT_EQ(1u, bonded_.bonds.size());
  }
  void TearDown() override { std::filesystem::remove(path_); }
  // The error of loading `s` written by the writer ("" when it loads).
  std::string ErrorOf(const State& s) {
    SaveCheckpoint(path_, s);
    return LoadError();
  }
  std::string LoadError() {
    try {
      LoadCheckpoint(path_);
    } catch (const CheckpointError& e) {
      return e.what();
    }
    return "";
  }
  // Expects the error to name the file and the field.
  void ExpectRefused(const State& s, const std::string& field) {
    const std::string error = ErrorOf(s);
    EXPECT_NE(std::string::npos, error.find(path_)) << error;
    EXPECT_NE(std::string::npos, error.find("'" + field + "'")) << "expected the field " << field << " in: " << error;
  }
  std::string path_ = ScratchPath("inconsistent.ckpt");
  State die_, bonded_;
};

TEST_F(InconsistentCheckpoint, TheUnalteredStatesLoad) {
  EXPECT_EQ("", ErrorOf(die_));
  EXPECT_EQ("", ErrorOf(bonded_));
}

TEST_F(InconsistentCheckpoint, AnEmptyMassArrayIsRefused) {
  State s = die_;
  s.particles.mass.clear();
  ExpectRefused(s, "particles.mass");
  EXPECT_NE(std::string::npos, ErrorOf(s).find("0 entries; expected 200")) << ErrorOf(s);
}

TEST_F(InconsistentCheckpoint, ArrayLengthsAgainstTheParticleCountAreChecked) {
  State s = die_;
  s.particles.motion.pop_back();
  ExpectRefused(s, "particles.motion");
  s = die_;
  s.x_at_build.resize(150);
  ExpectRefused(s, "x_at_build");
  s = die_;
  s.walls[0].history.resize(7);
  ExpectRefused(s, "walls[0].history");
  s = die_;
  s.pairs.history.pop_back();
  ExpectRefused(s, "pairs.history");
}

TEST_F(InconsistentCheckpoint, PairIndicesOutOfRangeAreRefused) {
  State s = die_;
  const std::size_t last = s.pairs.size() - 1;
  s.pairs.second[last] = 200;  // one past the last particle
  ExpectRefused(s, "pairs.second[" + std::to_string(last) + "]");
  s = die_;
  s.pairs.schedule.pairs[0] = static_cast<std::uint32_t>(s.pairs.size());
  ExpectRefused(s, "pairs.schedule.pairs[0]");
  s = die_;
  s.pairs.schedule.strip_start.back() += 5;  // past the last slab: SlabPass would read beyond start
  ExpectRefused(s, "pairs.schedule.strip_start[" + std::to_string(s.pairs.schedule.strip_start.size() - 1) + "]");
  s = die_;
  s.pairs.image[0] = 27;
  ExpectRefused(s, "pairs.image[0]");
}

TEST_F(InconsistentCheckpoint, BondIndicesAndLengthsAreChecked) {
  State s = bonded_;
  s.bonds.second[0] = 2;  // two particles: indices 0 and 1
  ExpectRefused(s, "bonds.second[0]");
  s = bonded_;
  s.bonds.first[0] = 1;  // i < j broken
  ExpectRefused(s, "bonds.first[0]");
  s = bonded_;
  s.bonds.state.clear();
  ExpectRefused(s, "bonds.state");
  s = bonded_;
  s.bonds.intact[0] = 7;
  ExpectRefused(s, "bonds.intact[0]");
}

TEST_F(InconsistentCheckpoint, EnumsOutOfRangeAreRefused) {
  State s = die_;
  s.walls[1].shape = static_cast<WallShape>(7);
  ExpectRefused(s, "walls[1].shape");
  s = bonded_;
  s.bonds.breaks[0].mode = static_cast<BondBreak>(9);
  ExpectRefused(s, "bonds.breaks[0].mode");
}

TEST_F(InconsistentCheckpoint, NonFiniteValuesAreRefused) {
  State s = die_;
  s.particles.place[3].x.y() = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused(s, "particles.place[3].x");
  s = die_;
  s.particles.place[4].r = 0.0;
  ExpectRefused(s, "particles.place[4].r");
  s = die_;
  s.time = std::numeric_limits<double>::infinity();
  ExpectRefused(s, "time");
  s = bonded_;
  s.bonds.state[0].fn = std::numeric_limits<double>::quiet_NaN();
  ExpectRefused(s, "bonds.state[0].fn");
}

// A count so large that count x record size wraps around 2^64 to a small number of bytes: refused
// as a damaged file, not allocated. Altered in the bytes, the length and checksum fixed up as the
// writer computes them.
TEST_F(InconsistentCheckpoint, AnArrayCountThatWrapsTheByteSizeIsRefused) {
  SaveCheckpoint(path_, die_);
  std::string file;
  {
    std::ifstream in(path_, std::ios::binary);
    file.assign(std::istreambuf_iterator<char>(in), {});
  }
  constexpr std::size_t kHeader = 16 + 4 + 8;
  std::string payload = file.substr(kHeader, file.size() - kHeader - 8);
  // The payload opens with the metadata (u64 length, empty here), the domain (2 Vec3 + 3 bytes), time,
  // step, list builds, steps since build (8 bytes each), the forces flag (1 byte), then the count of
  // particles.place.
  const std::size_t at = 8 + 2 * 24 + 3 + 4 * 8 + 1;
  std::uint64_t count;
  std::memcpy(&count, payload.data() + at, 8);
  ASSERT_EQ(200u, count);
  count = (std::uint64_t{1} << 59) + 1;  // x 32 bytes = 2^64 + 32: wraps to 32
  std::memcpy(payload.data() + at, &count, 8);
  const std::uint64_t length = payload.size(), sum = Fnv1a(payload.data(), payload.size());
  std::string altered = file.substr(0, 20);
  altered.append(reinterpret_cast<const char*>(&length), 8);
  altered += payload;
  altered.append(reinterpret_cast<const char*>(&sum), 8);
  std::ofstream(path_, std::ios::binary | std::ios::trunc) << altered;
  EXPECT_NE(std::string::npos, LoadError().find("payload ends inside")) << LoadError();
}

}  // namespace
}  // namespace agglofit::testing
