#pragma once
// Shared helpers of the test suites.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "agglofit/engine/model_config.h"
#include "agglofit/engine/simulation.h"

namespace agglofit::testing {

using namespace agglofit::engine;

#ifdef AGGLOFIT_BINARY
// The agglofit command line built with the tests.
inline const std::string kBinary = AGGLOFIT_BINARY;
#endif

// |actual - expected| <= tol |expected|, with the quantity named in the failure message.
inline void ExpectRelNear(double expected, double actual, double tol, const std::string& what) {
  EXPECT_LE(std::abs(actual - expected), tol * std::abs(expected))
      << what << ": expected " << expected << ", got " << actual << " (relative tolerance " << tol << ")";
}

// A model from the engine configuration with the given overrides (defaults elsewhere).
inline Model ModelFrom(const nlohmann::json& overrides) { return ParseEngineConfig(overrides).model; }

// Solid-sphere mass at the default scaled density (1540 kg/m^3 x 1e6).
inline double SphereMass(double r) { return 1540.0 * 1e6 * 4.0 / 3.0 * kPi * r * r * r; }

// Two spheres on the x axis, centres `distance` apart, moving with the given velocities.
inline State TwoSpheres(double r1, double r2, double distance, const Vec3& v1, const Vec3& v2) {
  State s;
  s.particles.Add(Vec3(0, 0, 0), r1, 1540.0 * 1e6, 1);
  s.particles.Add(Vec3(distance, 0, 0), r2, 1540.0 * 1e6, 2);
  s.particles.v(0) = v1;
  s.particles.v(1) = v2;
  return s;
}

// Geometry of a contact between bodies at rest (kinematics set by the caller).
inline ContactGeometry RestingGeometry(double delta, double r_i, double r_j, double m_i, double m_j, double dt) {
  ContactGeometry g;
  g.n = Vec3::UnitX();
  g.delta = delta;
  g.v_rel = Vec3::Zero();
  g.w_rel = Vec3::Zero();
  g.r_i = r_i;
  g.r_j = r_j;
  g.r_eff = r_i * r_j / (r_i + r_j);
  g.m_eff = m_i * m_j / (m_i + m_j);
  g.inv_I_i = 1.0 / (0.4 * m_i * r_i * r_i);
  g.inv_I_j = 1.0 / (0.4 * m_j * r_j * r_j);
  g.dt = dt;
  return g;
}

// This test process's folder in the temporary folder (ctest runs test processes side by side, so two
// never share it), made on first use. It goes with everything in it when the process ends, unless
// a test failed: then it stays for a look.
inline const std::string& ScratchRoot() {
  struct Root {
    std::string path = ::testing::TempDir() + "agglofit_" + std::to_string(getpid());
    Root() { std::filesystem::create_directories(path); }
    ~Root() {
      if (!::testing::UnitTest::GetInstance()->Passed()) return;
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Root root;
  return root.path;
}

// A path of this test process in its scratch folder.
inline std::string ScratchPath(const std::string& name) { return ScratchRoot() + "/" + name; }

// A file of this test process in the temporary folder (ScratchPath) holding `text`; returns its path.
inline std::string WriteScratchFile(const std::string& name, const std::string& text) {
  const std::string path = ScratchPath(name);
  std::ofstream(path) << text;
  return path;
}

// The whole text of a file ("" if it cannot be read).
inline std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace agglofit::testing
