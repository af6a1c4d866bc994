// contact_adhesion (protocol/src/effects/contact_adhesion.cpp): two spheres pressed together and
// pulled apart reach the pull-off force of the law's closed form; factor 0 is the paper's law; on the
// shared tablet the bonded stage's contacts sit on the adhesive line of k_c x factor.
#include <algorithm>
#include <cmath>
#include <variant>
#include <vector>

#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/effects/effect.h"
#include "fixtures/shared_tablets.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::protocol;

// The bonded stage's particle law with the effect at `factor`, from the paper's (the compaction law
// without adhesion), as the diametral stage builds it.
ContactLaw BondedLaw(const ContactLaw& compaction, double factor) {
  const EffectSpec* spec = FindEffect("contact_adhesion");
  if (!spec) throw std::logic_error("contact_adhesion is not registered");
  ContactLaw bonded = WithoutAdhesion(compaction);
  spec->make({{{"kc_factor", factor}}})->BondedContactLaw(compaction, bonded);
  return bonded;
}

// Two 20 um spheres (r* = 10 um) pressed quasi-statically to 1 um of overlap and pulled apart, the
// force evaluated by the engine at each set overlap (no motion of their own: the path is the law's).
// Eq. 4 and 8 with Table 1's values at the mean radius (k1 = 3e4, k_c = 300 N/m at r* = 20 um) scaled
// with r*: k1 = 1.5e4, k2 = k1 / e^2 = 6e4 (e = 0.5), k_c = 150 x factor N/m. Loading is plastic,
// f = k1 delta, leaving delta_0 = delta_max (1 - k1/k2); unloading follows
// f = max(k2 (delta - delta_0), -k_c delta), whose least value is the pull-off force
// -k_c k2 delta_0 / (k2 + k_c), where the elastic line meets the adhesive one (sampled every nanometre
// and at that meeting point).
TEST(ContactAdhesion, TwoSpheresPulledApartReachThePullOffForceOfTheLaw) {
  const double r = 20e-6, k1 = 1.5e4, k2 = 6e4, delta_max = 1e-6;
  for (double factor : {0.0, 1.0, 4.0}) {
    Model m = ModelFrom({{"gravity_m_s2", 0.0}});
    m.particle_contact = BondedLaw(m.particle_contact, factor);
    Simulation sim(m, TwoSpheres(r, r, 2.0 * r, Vec3::Zero(), Vec3::Zero()));
    auto force_at = [&](double delta) {
      sim.mutable_state().particles.x(1) = Vec3(2.0 * r - delta, 0, 0);
      EXPECT_TRUE(sim.EvaluateForces().ok());
      return sim.state().particles.f(1).x();  // on j along i -> j: positive = repulsion
    };
    for (int k = 1; k <= 100; ++k) {
      const double delta = k * 0.01 * delta_max;
      ASSERT_NEAR(k1 * delta, force_at(delta), 1e-9 * k1 * delta) << "loading at " << delta << " m";
    }
    const double kc = 150.0 * factor, delta_0 = delta_max * (1.0 - k1 / k2);
    const double pull_off = kc * k2 * delta_0 / (k2 + kc), meet = k2 * delta_0 / (k2 + kc);
    // Unloading in steps of 1 nm, with the meeting point of the two lines among the overlaps.
    std::vector<double> path;
    for (int k = 999; k >= 1; --k) {
      const double delta = k * 1e-9;
      if (!path.empty() && path.back() > meet && delta < meet) path.push_back(meet);
      path.push_back(delta);
    }
    double least = 0.0;
    for (double delta : path) {
      const double f = force_at(delta);
      ASSERT_NEAR(std::max(k2 * (delta - delta_0), -kc * delta), f, 1e-9 * k1 * delta_max)
          << "unloading at " << delta << " m, factor " << factor;
      least = std::min(least, f);
    }
    if (factor == 0.0) EXPECT_EQ(0.0, least) << "the paper's bonded-stage law holds no tension";
    else ExpectRelNear(pull_off, -least, 1e-9, "pull-off force at factor " + std::to_string(factor));
  }
}

// Factor 0 is the paper's bonded-stage law, every field; factor 1 restores the compaction law.
TEST(ContactAdhesion, FactorZeroIsThePapersLawAndOneTheCompactionLaw) {
  const Model m = ModelFrom({});
  const auto& compaction = std::get<PaperContactLaw>(m.particle_contact);
  ASSERT_GT(compaction.kc_coef, 0.0);
  for (double factor : {0.0, 1.0}) {
    const ContactLaw bonded = BondedLaw(m.particle_contact, factor);
    const auto& got = std::get<PaperContactLaw>(bonded);
    const ContactLaw expected = factor == 0.0 ? WithoutAdhesion(m.particle_contact) : m.particle_contact;
    const auto& want = std::get<PaperContactLaw>(expected);
    EXPECT_EQ(want.scale_with_r_eff, got.scale_with_r_eff);
    EXPECT_EQ(want.k1_coef, got.k1_coef);
    EXPECT_EQ(want.k2_coef, got.k2_coef);
    EXPECT_EQ(want.kc_coef, got.kc_coef) << "factor " << factor;
    EXPECT_EQ(want.kt_coef, got.kt_coef);
    EXPECT_EQ(want.beta, got.beta);
    EXPECT_EQ(want.mu, got.mu);
    EXPECT_EQ(want.mu_roll, got.mu_roll);
  }
  // The linear law has no adhesion to keep.
  const Model linear = ModelFrom({{"contact", {{"law", "linear"}}}});
  const ContactLaw same = BondedLaw(linear.particle_contact, 4.0);
  EXPECT_EQ(std::get<LinearContactLaw>(linear.particle_contact).kn, std::get<LinearContactLaw>(same).kn);
}

// The touching pairs of a state and the largest delta_0 / delta among them: above 1 a contact is in
// tension (its force k2 (delta - delta_0) < 0), on the adhesive line at 1 + k_c / k2.
struct AdhesiveTension {
  std::size_t touching = 0, in_tension = 0;
  double highest = 0.0;
};
AdhesiveTension MeasureTension(const State& s) {
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  AdhesiveTension t;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    const double delta = s.particles.r(i) + s.particles.r(j) -
                         (s.particles.x(j) + shifts[s.pairs.image[k]] - s.particles.x(i)).norm();
    if (delta <= 0.0) continue;
    ++t.touching;
    const double ratio = s.pairs.history[k].delta_n0 / delta;
    if (ratio > 1.0) ++t.in_tension;
    t.highest = std::max(t.highest, ratio);
  }
  return t;
}

// On the shared relaxed tablet, the bonded stage with factor 4: at its end (past the peak) a contact's plastic
// overlap is at most delta (1 + k_c / k2) (its force at or above the adhesive line -k_c delta), and
// the contacts pulled onto that line reach it: with Table 1's k_c = 300 and k2 = 1.2e5 N/m at the mean
// radius (the same ratio at every r*, Eq. 4 and 8) delta_0 / delta = 1 + 4 x 300 / 1.2e5 = 1.01.
// The paper's bonded stage (the shared run's last state) holds no contact in tension.
TEST(ContactAdhesion, OnATabletTheBondedStagesContactsHoldTensionOnTheAdhesiveLine) {
  nlohmann::json run = shared::ProtocolScenario();
  run["effects"]["contact_adhesion"] = {{"kc_factor", 4.0}};
  AdhesiveTension with;
  ProtocolOptions at_end;
  at_end.on_stage_end = [&](Stage stage, const Simulation& sim, const ProtocolRecord&) {
    if (stage == Stage::kDiametral) with = MeasureTension(sim.state());
  };
  RunBondedStage(ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kRelaxation)), run, at_end);
  ASSERT_GT(with.touching, 300u);
  EXPECT_GT(with.in_tension, 0u) << "contacts in tension at the end of the stage";
  EXPECT_NEAR(1.0 + 4.0 * 300.0 / 1.2e5, with.highest, 1e-9) << "the adhesive line, k_c = 4 x the compaction value";
  const AdhesiveTension paper =
      MeasureTension(ReadProtocolCheckpoint(CheckpointPath(shared::ProtocolRunDir(), Stage::kDiametral)).state);
  ASSERT_GT(paper.touching, 300u);
  EXPECT_EQ(0u, paper.in_tension);
  EXPECT_LE(paper.highest, 1.0);
}

}  // namespace
}  // namespace agglofit::testing
