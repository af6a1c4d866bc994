// Measurements of a tablet against closed forms: the Eq. 12 stress of a compressed cubic lattice,
// the caliper measures, the internal kinetic energy.
#include "agglofit/protocol/tablet_measures.h"

#include "agglofit/engine/contact_forces.h"
#include "agglofit/engine/packing.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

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

// A lattice whose 8,232 candidates span three of the visits' chunks: every contact counted once and
// the closed forms above, on one thread and on two.
TEST(AverageStress, ChunksOfTheListGiveTheClosedForm) {
  const double r = 20e-6, delta = 0.2e-6, k1 = 3e4;
  const Model model = ModelFrom({{"contact", {{"stiffness_scaling", "uniform"}, {"friction", 0.0}}}});
  Simulation sim(model, CubicLattice(14, r, delta));
  sim.EvaluateForces();
  ASSERT_GE(VisitChunks(sim.state().pairs.size()), 3u) << "the test needs several chunks";
  const double a = 2.0 * r - delta;
  const Box all{sim.state().domain.lo, sim.state().domain.hi};
  const Box half{all.lo, Vec3(all.hi.x(), all.hi.y(), 0.5 * all.hi.z())};
  std::vector<Eigen::Matrix3d> one, two;
  const ContactStatistics c1 = MeasureContacts(model, sim.state(), {all, half}, one, 1);
  const ContactStatistics c2 = MeasureContacts(model, sim.state(), {all, half}, two, 2);
  EXPECT_EQ(c1.contacts, 3u * 14u * 14u * 14u);
  ExpectRelNear(k1 * delta, c1.mean_abs_fn, 1e-9, "mean |f_n|");
  ExpectRelNear(k1 * delta / (a * a), one[0](0, 0), 1e-9, "stress in the whole box");
  ExpectRelNear(k1 * delta / (a * a), one[1](2, 2), 1e-9, "stress in half of it");
  EXPECT_EQ(c1.contacts, c2.contacts);
}

// On a random dense packing, where the forces differ and the order of a sum shows in its bits: one
// thread and two give the same mean |f_n| and stresses, and the chunked count is the plain visit's.
TEST(AverageStress, ChunkedMeasuresHaveTheSameBitsOnAnyTeam) {
  DensePackingSpec spec;
  spec.particles = 5000;
  spec.seed = 4;
  spec.shrink_steps = 3000;
  spec.relax_steps = 1000;
  const Model model = ModelFrom({{"gravity_m_s2", 0.0}});
  Simulation sim(model, BuildDensePacking(spec, Material{}));
  sim.EvaluateForces();
  ASSERT_GE(VisitChunks(sim.state().pairs.size()), 5u) << "the test needs several chunks";
  std::size_t plain = 0;
  VisitContactForces(model, sim.state(), [&](const PairForce&) { ++plain; });
  const Box all{sim.state().domain.lo, sim.state().domain.hi};
  const Box half{all.lo, Vec3(all.hi.x(), all.hi.y(), 0.5 * all.hi.z())};
  std::vector<Eigen::Matrix3d> one, two;
  const ContactStatistics c1 = MeasureContacts(model, sim.state(), {all, half}, one, 1);
  const ContactStatistics c2 = MeasureContacts(model, sim.state(), {all, half}, two, 2);
  EXPECT_EQ(c1.contacts, plain);
  EXPECT_GT(plain, sim.state().particles.size()) << "too few contacts to test";
  EXPECT_EQ(c1.mean_abs_fn, c2.mean_abs_fn) << "one thread and two differ";
  for (std::size_t b = 0; b < one.size(); ++b) EXPECT_TRUE(one[b] == two[b]) << "box " << b;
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


TEST(TabletMeasures, DeepContactsCountThePairsDeeperThanTheSmallerRadius) {
  // A 30 um sphere with two 6 um ones pressed into it, 1.2 and 0.5 of their radius deep, on opposite
  // sides (they do not touch each other).
  State s;
  s.particles.Add(Vec3::Zero(), 30e-6, 1.54e9, 1);
  s.particles.Add(Vec3(36e-6 - 1.2 * 6e-6, 0, 0), 6e-6, 1.54e9, 2);
  s.particles.Add(Vec3(-(36e-6 - 0.5 * 6e-6), 0, 0), 6e-6, 1.54e9, 3);
  Simulation sim(ModelFrom({}), std::move(s));
  sim.EvaluateForces();
  const DeepContacts d = MeasureDeepContacts(sim.state());
  EXPECT_EQ(d.contacts, 2u);
  EXPECT_EQ(d.deeper_than_radius, 1u);
  ExpectRelNear(1.2, d.max_overlap_over_radius, 1e-9, "deepest overlap over the smaller radius");
}

TEST(TabletMeasures, OccupiedFractionCountsTheOverlapOnce) {
  // Two spheres of radius r, centres d = r apart: union 2 (4/3 pi r^3) - pi (4r + d)(2r - d)^2 / 12
  // (the lens), in a cylinder of radius 3r and height 4r. The sum of the sphere volumes would be
  // 16 % larger. Tolerance: the lattice (h = r/20) resolves a sphere's volume to ~0.1 %.
  const double r = 10e-6, d = r;
  Particles p;
  p.Add(Vec3(-0.5 * d, 0, 0), r, 1.54e9, 1);
  p.Add(Vec3(0.5 * d, 0, 0), r, 1.54e9, 2);
  const double lens = kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12.0;
  const double sphere = 4.0 / 3.0 * kPi * r * r * r;
  const double cylinder = kPi * 9 * r * r * 4 * r;
  const double whole = OccupiedFraction(p, Vec3::Zero(), 3 * r, -2 * r, 2 * r, r / 20);
  ExpectRelNear((2 * sphere - lens) / cylinder, whole, 5e-3, "occupied fraction");
  // Swept in slabs of 3 lattice layers (120 x 120 points each) instead of all 80 at once: the same count.
  EXPECT_EQ(whole, OccupiedFraction(p, Vec3::Zero(), 3 * r, -2 * r, 2 * r, r / 20, 3 * 120 * 120));
}

TEST(TabletMeasures, InteriorBondCoordinationOfASimpleCubicCylinderIsSix) {
  // Spheres on a simple cubic lattice (spacing a, neighbours overlapping) inside a cylinder around z:
  // every sphere two spacings inside the surface keeps its six neighbours, so its bond count is 6;
  // the whole tablet's BCN is lower because of the surface.
  const double r = 10e-6, a = 19e-6, R = 7.2 * a;
  State s;
  std::int64_t id = 0;
  for (int i = -8; i <= 8; ++i)
    for (int j = -8; j <= 8; ++j)
      for (int k = 0; k < 12; ++k)
        if (std::hypot(i * a, j * a) <= R) s.particles.Add(Vec3(i * a, j * a, k * a), r, 1.54e9, id++);
  Simulation sim(ModelFrom({}), std::move(s));
  const BondFormation f = sim.FormBonds();
  const double whole = 2.0 * static_cast<double>(f.bonds) / static_cast<double>(sim.state().particles.size());
  const InteriorCoordination in = MeasureInteriorBondCoordination(sim.state(), MeasureTablet(sim.state()), 2.0 * a);
  EXPECT_GT(in.particles, 100u);
  EXPECT_DOUBLE_EQ(6.0, in.bond_coordination);
  EXPECT_LT(whole, 5.5) << "the surface lowers the whole tablet's BCN";
}

TEST(TabletMeasures, ShearToTensionRatioDividesByTheMeanTensionOfTheBondsInTension) {
  // Intact bonds: F_n = -2, -4 N (tension) and +6 N (compression), |F_t| = 1, 2, 3 N; a broken one is
  // ignored. Mean |F_t| = 2 N over a mean tension of 3 N (Sec. 4.1.2), not over the mean |F_n| = 4 N.
  Bonds b;
  const double fn[] = {-2.0, -4.0, 6.0, -100.0};
  const double ft[] = {1.0, 2.0, 3.0, 100.0};
  for (int k = 0; k < 4; ++k) {
    b.first.push_back(0);
    b.second.push_back(static_cast<std::uint32_t>(k + 1));
    ParallelBondState st;
    st.fn = fn[k];
    st.ft = Vec3(0, ft[k], 0);
    b.state.push_back(st);
    b.intact.push_back(k < 3);
  }
  ExpectRelNear(2.0 / 3.0, BondShearToTensionRatio(b), 1e-15, "mean |F_t| / mean tension");
  // The split by sign: the two in tension carry |F_t| 1.5 N on average, the one in compression 3 N.
  const BondForceStatistics f = MeasureBondForces(b);
  EXPECT_EQ(3u, f.intact);
  EXPECT_EQ(2u, f.in_tension);
  EXPECT_EQ(1u, f.in_compression);
  ExpectRelNear(1.5, f.mean_shear_in_tension, 1e-15, "mean |F_t| in tension");
  ExpectRelNear(3.0, f.mean_shear_in_compression, 1e-15, "mean |F_t| in compression");
  ExpectRelNear(6.0, f.mean_compression, 1e-15, "mean compression");
  ExpectRelNear(0.5, f.ShearToTensionOfTensionBonds(), 1e-15, "the bonds in tension alone");
}

TEST(TabletMeasures, RigidRotationIsNoInternalMotionAndIsRemovedWhole) {
  // A cluster of touching spheres moving as a rigid body, v = V + w x (x - c) and spin w, has no
  // internal kinetic energy; the measure returns V and w, and removing them leaves no linear or
  // angular momentum (about the centre of mass) of the particles in contact.
  State s;
  std::int64_t id = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) s.particles.Add(Vec3(i * 19e-6, j * 17e-6, k * 18e-6), (8 + i + j) * 1e-6 + 2e-6, 1.54e9, id++);
  Simulation sim(ModelFrom({}), std::move(s));
  sim.EvaluateForces();
  Particles& p = sim.mutable_state().particles;
  const Vec3 V(1e-4, -2e-4, 3e-5), w(3.0, -1.0, 2.0);
  Vec3 c = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) c += p.m(i) * p.x(i);
  c /= p.TotalMass();
  double ke = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v(i) = V + w.cross(p.x(i) - c);
    p.w(i) = w;
    ke += 0.5 * p.m(i) * p.v(i).squaredNorm() + 0.5 * w.squaredNorm() / p.inv_I(i);
  }
  const InternalMotion rigid = MeasureInternalMotion(sim.state());
  EXPECT_LE(rigid.kinetic_energy, 1e-10 * ke);
  ExpectRelNear(w.norm(), rigid.spin.norm(), 1e-10, "spin");
  EXPECT_LE((rigid.spin - w).norm(), 1e-10 * w.norm());
  EXPECT_LE((rigid.drift - V).norm(), 1e-10 * V.norm());
  p.v(5) += Vec3(2e-4, 0, 0);  // some internal motion too
  RemoveRigidMotion(p, MeasureInternalMotion(sim.state()));
  Vec3 P = Vec3::Zero(), L = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    P += p.m(i) * p.v(i);
    L += p.m(i) * (p.x(i) - c).cross(p.v(i)) + p.w(i) / p.inv_I(i);
  }
  const double scale = p.TotalMass() * 3e-4;
  EXPECT_LE(P.norm(), 1e-12 * scale);
  EXPECT_LE(L.norm(), 1e-12 * scale * 50e-6);
}

TEST(TabletMeasures, RigidMotionOfAllParticlesCountsTheOnesTouchingNothing) {
  // Two touching spheres at rest and a free one moving at u: the drift of all three is
  // m3 u / (m1 + m2 + m3), which the contact-based measure does not see; removing it leaves no
  // momentum.
  State s;
  s.particles.Add(Vec3(0, 0, 0), 10e-6, 1.54e9, 0);
  s.particles.Add(Vec3(19e-6, 0, 0), 10e-6, 1.54e9, 1);
  s.particles.Add(Vec3(0, 200e-6, 0), 12e-6, 1.54e9, 2);
  const Vec3 u(2e-3, -1e-3, 5e-4);
  s.particles.v(2) = u;
  Simulation sim(ModelFrom({}), std::move(s));
  sim.EvaluateForces();
  Particles& p = sim.mutable_state().particles;
  const double m = p.m(0) + p.m(1) + p.m(2);
  EXPECT_LE((MeasureInternalMotion(sim.state()).drift).norm(), 1e-15) << "the touching pair is at rest";
  const InternalMotion all = MeasureRigidMotion(p);
  EXPECT_LE((all.drift - p.m(2) / m * u).norm(), 1e-12 * u.norm());
  RemoveRigidMotion(p, all);
  Vec3 P = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) P += p.m(i) * p.v(i);
  EXPECT_LE(P.norm(), 1e-12 * p.m(2) * u.norm());
}

}  // namespace
}  // namespace agglofit::testing
