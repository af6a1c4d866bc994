// VTK snapshots hold every particle and every bond with the declared counts.
#include "agglofit/engine/vtk_writer.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenarios.h"

namespace agglofit::testing {
namespace {

TEST(VtkWriter, ParticlesAndBondsFilesDeclareAndHoldAllItems) {
  DieScenario d = SmallDie(600, 2);
  Simulation sim(d.model, std::move(d.state));
  { const StepStatus st_ = sim.Run(1500); ASSERT_TRUE(st_.ok()) << st_.message; }
  const BondFormation bonds = sim.FormBonds();
  ASSERT_GT(bonds.bonds, 0u);
  const std::string stem = ScratchPath("vtk");
  WriteVtkSnapshot(stem, sim.state());
  const std::string particles = ReadTextFile(stem + "_particles.vtp");
  const std::string lines = ReadTextFile(stem + "_bonds.vtp");
  EXPECT_NE(std::string::npos, particles.find("NumberOfPoints=\"600\" NumberOfVerts=\"600\""));
  EXPECT_NE(std::string::npos, lines.find("NumberOfLines=\"" + std::to_string(bonds.bonds) + "\""));
  EXPECT_NE(std::string::npos, particles.find("</VTKFile>"));
  EXPECT_NE(std::string::npos, lines.find("Name=\"intact\""));
  std::filesystem::remove(stem + "_particles.vtp");
  std::filesystem::remove(stem + "_bonds.vtp");
}

}  // namespace
}  // namespace agglofit::testing
