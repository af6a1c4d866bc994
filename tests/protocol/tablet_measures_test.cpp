// Measurements of a tablet against closed forms: the Eq. 12 stress of a compressed cubic lattice,
// the caliper measures, the internal kinetic energy.
#include "agglofit/engine/protocol/tablet_measures.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

// A periodic simple cubic lattice of equal spheres, each pair of neighbours overlapping by delta.
State CubicLattice(int cells, double r, double delta) {
  State s;
  const double a = 2.0 * r - delta;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        s.particles.Add(Vec3((i + 0.5) * a, (j + 0.5) * a, (k + 0.5) * a), r, 1540.0 * 1e6, (i * cells + j) * cells + k);
  s.domain.lo = Vec3::Zero();
  s.domain.hi = Vec3::Constant(cells * a);
  s.domain.periodic = {true, true, true};
  return s;
}

TEST(AverageStress, CubicLatticeUnderFirstLoadingGivesForceOverSpacingSquared) {
  // Uniform stiffness: every contact is on first loading, f = k1 delta (Eq. 2). Each sphere owns one
  // contact per axis, with branch length a: sigma_xx = (1/V) sum l_x f_x = N f a / (N a^3) = f / a^2.
  const double r = 20e-6, delta = 0.2e-6, k1 = 3e4;
  const Model model = ModelFrom({{"contact", {{"stiffness_scaling", "uniform"}, {"friction", 0.0}}}});
  Simulation sim(model, CubicLattice(6, r, delta));
  sim.EvaluateForces();
  const double a = 2.0 * r - delta;
  const Box all{sim.state().domain.lo, sim.state().domain.hi};
  const Eigen::Matrix3d sigma = AverageStress(model, sim.state(), all);
  const double expected = k1 * delta / (a * a);
  for (int d = 0; d < 3; ++d) ExpectRelNear(expected, sigma(d, d), 1e-9, "diagonal stress");
  EXPECT_LT(std::abs(sigma(0, 1)), 1e-9 * expected);
  // A box holding half of the lattice's contact points sees the same stress (homogeneous state).
  const Box half{all.lo, Vec3(all.hi.x(), all.hi.y(), 0.5 * all.hi.z())};
  ExpectRelNear(expected, AverageStress(model, sim.state(), half)(0, 0), 1e-9, "half box");

  const ContactStatistics c = MeasureContacts(model, sim.state());
  EXPECT_EQ(c.contacts, 3u * 216u);
  EXPECT_DOUBLE_EQ(c.coordination, 6.0);
  ExpectRelNear(k1 * delta, c.mean_abs_fn, 1e-9, "mean |f_n|");
}

TEST(TabletMeasures, CaliperMeasuresOfTwoTouchingSpheresAndNoDetachedOnes) {
  State s = TwoSpheres(10e-6, 20e-6, 29e-6, Vec3::Zero(), Vec3::Zero());
  s.particles.Add(Vec3(1e-3, 0, 0), 5e-6, 1540.0 * 1e6, 3);  // far off: not part of the tablet
  Simulation sim(ModelFrom({}), std::move(s));
  sim.EvaluateForces();
  const TabletGeometry g = MeasureTablet(sim.state());
  EXPECT_EQ(g.detached, 1u);
  ExpectRelNear(14.5e-6, g.centre.x(), 1e-12, "centre");
  ExpectRelNear(14.5e-6 + 20e-6, g.radius, 1e-12, "radius from the axis through the centre");
  ExpectRelNear(40e-6, g.thickness, 1e-12, "thickness: the larger sphere's diameter");
}

TEST(TabletMeasures, InternalKineticEnergyIgnoresTheMotionOfTheWhole) {
  // Two touching spheres moving together: no internal motion; then opposite velocities.
  const double r = 20e-6, m = SphereMass(r);
  State s = TwoSpheres(r, r, 39e-6, Vec3(1e-3, 0, 0), Vec3(1e-3, 0, 0));
  Simulation sim(ModelFrom({}), std::move(s));
  sim.EvaluateForces();
  EXPECT_NEAR(MeasureInternalMotion(sim.state()).kinetic_energy, 0.0, 1e-12 * m * 1e-6);
  sim.mutable_state().particles.v(1) = Vec3(-1e-3, 0, 0);
  const InternalMotion motion = MeasureInternalMotion(sim.state());
  ExpectRelNear(m * 1e-6, motion.kinetic_energy, 1e-12, "two halves at +-v: m v^2");
  ExpectRelNear(1e-3, motion.RmsSpeed(), 1e-12, "rms speed");
}

}  // namespace
}  // namespace agglofit::testing
