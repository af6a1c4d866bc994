// Reading the peers' LAMMPS data files.
#include "agglofit/engine/lammps_data.h"

#include <filesystem>
#include <fstream>

#include "test_util.h"

namespace agglofit::testing {
namespace {

const char* kData =
    "LAMMPS data file via write_data\n\n2 atoms\n1 atom types\n\n"
    "0 0.001 xlo xhi\n0 0.002 ylo yhi\n-0.001 0.001 zlo zhi\n\n"
    "Atoms # sphere\n\n"
    "7 1 4e-05 1540000000 1e-4 2e-4 3e-4 0 0 0\n"
    "3 1 2e-05 1540000000 5e-4 6e-4 -7e-4 0 0 0\n\n"
    "Velocities\n\n7 0.1 0 0 0 0 5\n3 0 0 0 0 0 0\n";

TEST(LammpsData, ReadsAtomsBoxAndVelocities) {
  const State s = ReadLammpsData(WriteScratchFile("agglofit_ok.data", kData));
  ASSERT_EQ(2u, s.particles.size());
  EXPECT_EQ(7, s.particles.id[0]);
  EXPECT_DOUBLE_EQ(2e-5, s.particles.r(0)) << "radius is half the diameter";
  ExpectRelNear(1.54e9 * 4.0 / 3.0 * kPi * 8e-15, s.particles.m(0), 1e-12, "mass from density");
  EXPECT_EQ(Vec3(0.1, 0, 0), s.particles.v(0));
  EXPECT_EQ(Vec3(0, 0, 5), s.particles.w(0));
  EXPECT_EQ(Vec3(0.001, 0.002, 0.001), s.domain.hi);
  EXPECT_TRUE(s.domain.periodic[0] && s.domain.periodic[1] && s.domain.periodic[2]);
}

TEST(LammpsData, BadAtomLineNamesFileAndLine) {
  std::string bad = kData;
  bad.replace(bad.find("3 1 2e-05"), 9, "3 1 abc");
  const std::string path = WriteScratchFile("agglofit_bad.data", bad);
  try {
    ReadLammpsData(path);
    FAIL() << "accepted a bad line";
  } catch (const DataFileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(std::string::npos, msg.find(path + ":13:")) << msg;
    EXPECT_NE(std::string::npos, msg.find("id type diameter density x y z")) << msg;
  }
}

TEST(LammpsData, AtomCountMismatchIsReported) {
  std::string bad = kData;
  bad.replace(bad.find("2 atoms"), 7, "3 atoms");
  EXPECT_THROW(ReadLammpsData(WriteScratchFile("agglofit_count.data", bad)), DataFileError);
}

}  // namespace
}  // namespace agglofit::testing
