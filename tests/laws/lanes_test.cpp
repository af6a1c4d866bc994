// Eight contacts at a time (engine/lanes.h) against one at a time: the same law source, evaluated on
// vectors of lanes, must give every lane the bits of the scalar evaluation, in every branch of the
// laws; and the force loop's batches must apply each pair's result to the right particles.
#include <cstring>
#include <random>

#include "../engine/scenarios.h"
#include "agglofit/engine/contact_forces.h"
#include "agglofit/engine/lanes.h"
#include "agglofit/engine/laws/linear_spring_dashpot.h"
#include "agglofit/engine/laws/paper_contact.h"
#include "agglofit/engine/neighbour_list.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool SameBits(const Vec3& a, const Vec3& b) { return SameBits(a.x(), b.x()) && SameBits(a.y(), b.y()) && SameBits(a.z(), b.z()); }

struct Contact {
  ContactGeometry g;
  ContactHistory h;
};

// Contacts spread over the laws' branches: loading, unloading and the adhesive line (delta_n0 from 0
// to past the overlap), stick and slip (springs from nothing to far beyond the Coulomb limit), springs
// in the contact plane and tilted out of it, rolling with and without the clamp, and zero spins.
std::vector<Contact> RandomContacts(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto vec = [&](double scale) { return Vec3(scale * (2 * u(rng) - 1), scale * (2 * u(rng) - 1), scale * (2 * u(rng) - 1)); };
  std::vector<Contact> out(n);
  for (Contact& c : out) {
    const double ri = 5e-6 + 30e-6 * u(rng), rj = 5e-6 + 30e-6 * u(rng);
    ContactGeometry& g = c.g;
    g.n = vec(1.0).normalized();
    g.delta = (0.001 + 0.2 * u(rng)) * std::min(ri, rj);
    g.v_rel = u(rng) < 0.1 ? Vec3::Zero() : vec(std::pow(10.0, -4 + 3 * u(rng)));
    g.w_rel = u(rng) < 0.15 ? Vec3::Zero() : vec(std::pow(10.0, -2 + 5 * u(rng)));
    g.r_i = ri - 0.5 * g.delta;
    g.r_j = rj - 0.5 * g.delta;
    g.r_eff = ri * rj / (ri + rj);
    const double mi = SphereMass(ri), mj = SphereMass(rj);
    g.m_eff = 1.0 / (1.0 / mi + 1.0 / mj);
    g.inv_I_i = 1.0 / (0.4 * mi * ri * ri);
    g.inv_I_j = 1.0 / (0.4 * mj * rj * rj);
    g.dt = 2e-8;
    c.h.delta_n0 = u(rng) < 0.2 ? 0.0 : 1.3 * g.delta * u(rng);
    const double spring = u(rng) < 0.2 ? 0.0 : std::pow(10.0, -3 + 3 * u(rng)) * g.delta;
    Vec3 xi = vec(1.0);
    if (u(rng) < 0.5) xi -= xi.dot(g.n) * g.n;  // in the plane
    else if (u(rng) < 0.5) xi -= (1.0 - 1e-10) * xi.dot(g.n) * g.n;  // barely out of it
    c.h.xi = spring * xi.normalized();
  }
  return out;
}

template <class Law>
void ExpectLanesMatchOneAtATime(const Law& law, const std::vector<Contact>& contacts, const std::string& what) {
  ASSERT_EQ(contacts.size() % kLanes, 0u);
  int mismatches = 0;
  for (std::size_t base = 0; base < contacts.size(); base += kLanes) {
    LaneContactGeometry g;
    LaneContactHistory h;
    const auto lanes3 = [](LaneVec3& v, int l, const Vec3& s) { v.x[l] = s.x(), v.y[l] = s.y(), v.z[l] = s.z(); };
    for (int l = 0; l < kLanes; ++l) {
      const Contact& c = contacts[base + l];
      lanes3(g.n, l, c.g.n);
      lanes3(g.v_rel, l, c.g.v_rel);
      lanes3(g.w_rel, l, c.g.w_rel);
      g.delta[l] = c.g.delta;
      g.r_i[l] = c.g.r_i;
      g.r_j[l] = c.g.r_j;
      g.r_eff[l] = c.g.r_eff;
      g.m_eff[l] = c.g.m_eff;
      g.inv_I_i[l] = c.g.inv_I_i;
      g.inv_I_j[l] = c.g.inv_I_j;
      h.delta_n0[l] = c.h.delta_n0;
      lanes3(h.xi, l, c.h.xi);
    }
    g.dt = contacts[base].g.dt;
    const LaneContactResult lr = law.Evaluate(g, h);
    for (int l = 0; l < kLanes; ++l) {
      ContactHistory one = contacts[base + l].h;
      const ContactResult r = law.Evaluate(contacts[base + l].g, one);
      const auto at = [l](const LaneVec3& v) { return Vec3(v.x[l], v.y[l], v.z[l]); };
      const bool same = SameBits(r.force_on_j, at(lr.force_on_j)) && SameBits(r.torque_i, at(lr.torque_i)) &&
                        SameBits(r.torque_j, at(lr.torque_j)) && SameBits(one.delta_n0, h.delta_n0[l]) &&
                        SameBits(one.xi, at(h.xi));
      if (!same && ++mismatches <= 3)
        ADD_FAILURE() << what << ": contact " << base + l << " differs from its scalar evaluation, force "
                      << r.force_on_j.transpose() << " against " << at(lr.force_on_j).transpose();
    }
  }
  EXPECT_EQ(mismatches, 0) << what;
}

TEST(Lanes, EightContactsAtATimeHaveTheBitsOfOneAtATimeInEveryBranch) {
  const std::vector<Contact> contacts = RandomContacts(8 * 4000, 11);
  PaperContactLaw paper;  // Eq. 4 coefficients of Table 1: k1 = 5 p_y r*, e = 0.5, kc = pi k_adh r*
  paper.k1_coef = 5 * 300e6;
  paper.k2_coef = paper.k1_coef / 0.25;
  paper.kc_coef = kPi * 2e6;
  paper.kt_coef = paper.k1_coef;
  paper.beta = 4.0 / (1.0 + std::pow(kPi / std::log(0.5), 2));
  paper.mu = 0.5;
  paper.mu_roll = 0.01;

  // The contacts reach every branch (counted on the scalar evaluation), so that a match means something.
  int plastic = 0, adhesive = 0, elastic = 0, slip = 0, stick = 0;
  for (const Contact& c : contacts) {
    ContactHistory h = c.h;
    const double s = c.g.r_eff;
    const ContactResult r = paper.Evaluate(c.g, h);
    const double fn = r.force_on_j.dot(c.g.n);
    const double ft = (r.force_on_j - fn * c.g.n).norm();
    const double limit = paper.mu * std::max(fn + paper.kc_coef * s * c.g.delta, 0.0);
    if (fn == paper.k1_coef * s * c.g.delta) ++plastic;
    else if (fn == -paper.kc_coef * s * c.g.delta) ++adhesive;
    else ++elastic;
    if (limit > 0.0 && std::abs(ft - limit) < 1e-12 * limit) ++slip;
    else ++stick;
  }
  const int n = static_cast<int>(contacts.size());
  for (const auto& [name, count] : {std::pair<const char*, int>{"plastic loading", plastic}, {"adhesive line", adhesive},
                                    {"elastic", elastic}, {"slip", slip}, {"stick", stick}})
    EXPECT_GT(count, n / 50) << name << ": " << count << " of " << n << " contacts";

  ExpectLanesMatchOneAtATime(paper, contacts, "paper law");
  PaperContactLaw uniform = paper;  // one stiffness for all pairs, no adhesion, no rolling
  uniform.scale_with_r_eff = false;
  uniform.k1_coef = 1.5e4;
  uniform.k2_coef = 6e4;
  uniform.kt_coef = 1.5e4;
  uniform.kc_coef = 0.0;
  uniform.mu_roll = 0.0;
  ExpectLanesMatchOneAtATime(uniform, contacts, "paper law, uniform stiffness, no adhesion, no rolling");
  ExpectLanesMatchOneAtATime(LinearContactLaw{}, contacts, "linear law");
}

TEST(Lanes, EightBondsAtATimeHaveTheBitsOfOneAtATimeIntactOrBreaking) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto vec = [&](double scale) { return Vec3(scale * (2 * u(rng) - 1), scale * (2 * u(rng) - 1), scale * (2 * u(rng) - 1)); };
  const double dt = 2e-8;
  int kept = 0, tension = 0, shear = 0, mismatches = 0;
  for (int base = 0; base < 8 * 3000; base += kLanes) {
    ParallelBondState one[kLanes];
    Vec3 n[kLanes], v[kLanes], w[kLanes];
    double ri[kLanes], rj[kLanes];
    LaneBondState lb;
    LaneVec3 ln, lv, lw;
    Lanes lri, lrj;
    const auto put = [](LaneVec3& x, int l, const Vec3& s) { x.x[l] = s.x(), x.y[l] = s.y(), x.z[l] = s.z(); };
    for (int l = 0; l < kLanes; ++l) {
      ParallelBondState& b = one[l];
      ri[l] = 5e-6 + 30e-6 * u(rng);
      rj[l] = 5e-6 + 30e-6 * u(rng);
      b.rb = (0.3 + 0.4 * u(rng)) * std::min(ri[l], rj[l]);
      b.kn_b = 220e6 / (ri[l] + rj[l]);
      b.kt_b = 0.4 * b.kn_b;
      b.sigma_c = 12e6;
      b.tau_c = 12e6;
      b.damage = u(rng) < 0.7 ? 0.0 : 0.5 * u(rng);
      // Loads from nothing to past either strength (sigma_c A is 1e-3 N for rb = 5 um).
      const double a = b.Area(), scale = std::pow(10.0, -1.5 + 2 * u(rng));
      b.fn = scale * b.sigma_c * a * (2 * u(rng) - 1.2);
      n[l] = vec(1.0).normalized();
      b.ft = u(rng) < 0.5 ? vec(scale * b.tau_c * a) : Vec3::Zero();
      b.mn = scale * b.tau_c * a * b.rb * (2 * u(rng) - 1);
      b.mt = u(rng) < 0.5 ? vec(scale * b.sigma_c * a * b.rb) : Vec3::Zero();
      v[l] = vec(std::pow(10.0, -4 + 3 * u(rng)));
      w[l] = u(rng) < 0.2 ? Vec3::Zero() : vec(std::pow(10.0, -1 + 4 * u(rng)));
      lb.rb[l] = b.rb, lb.kn_b[l] = b.kn_b, lb.kt_b[l] = b.kt_b, lb.sigma_c[l] = b.sigma_c, lb.tau_c[l] = b.tau_c;
      lb.fn[l] = b.fn, lb.mn[l] = b.mn, lb.damage[l] = b.damage;
      put(lb.ft, l, b.ft);
      put(lb.mt, l, b.mt);
      put(ln, l, n[l]);
      put(lv, l, v[l]);
      put(lw, l, w[l]);
      lri[l] = ri[l];
      lrj[l] = rj[l];
    }
    const Lanes code = AdvanceParallelBond(BondStrengthNow(lb), ln, lv, lw, dt, lb);
    LaneContactResult lc;
    ParallelBondLoads(ln, lri, lrj, lb, lc);
    for (int l = 0; l < kLanes; ++l) {
      ContactResult c;
      const BondBreak brk = UpdateParallelBond(one[l].Strength(), n[l], v[l], w[l], ri[l], rj[l], dt, one[l], c);
      const auto at = [l](const LaneVec3& x) { return Vec3(x.x[l], x.y[l], x.z[l]); };
      bool same = static_cast<int>(code[l]) == static_cast<int>(brk) && SameBits(one[l].fn, lb.fn[l]) &&
                  SameBits(one[l].mn, lb.mn[l]) && SameBits(one[l].ft, at(lb.ft)) && SameBits(one[l].mt, at(lb.mt));
      if (brk == BondBreak::kNone) {
        ++kept;
        same = same && SameBits(c.force_on_j, at(lc.force_on_j)) && SameBits(c.torque_i, at(lc.torque_i)) &&
               SameBits(c.torque_j, at(lc.torque_j));
      } else {
        ++(brk == BondBreak::kTension ? tension : shear);
      }
      if (!same && ++mismatches <= 3) ADD_FAILURE() << "bond " << base + l << " differs from its scalar evaluation";
    }
  }
  EXPECT_EQ(mismatches, 0);
  for (const auto& [name, count] : {std::pair<const char*, int>{"intact", kept}, {"tension", tension}, {"shear", shear}})
    EXPECT_GT(count, 8 * 3000 / 50) << name << ": " << count << " bonds";
}

TEST(Lanes, Transpose8x8TurnsRecordsIntoFieldsAndBack) {
  Lanes m[8];
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c) m[r][c] = 10 * r + c;
  Transpose8x8(m);
  for (int f = 0; f < 8; ++f)
    for (int l = 0; l < 8; ++l) EXPECT_EQ(m[f][l], 10 * l + f) << "field " << f << ", lane " << l;
  Transpose8x8(m);
  for (int r = 0; r < 8; ++r)
    for (int c = 0; c < 8; ++c) EXPECT_EQ(m[r][c], 10 * r + c);
}

// The force loop against the scalar law applied pair by pair: each contact's history after one
// evaluation has the same bits (it depends on its own pair only), and each particle's force and
// torque is the sum of its pairs' (summed here in another order, so to rounding).
// One force evaluation of `loaded` under `model` without walls, gravity or drag, against its pairs
// evaluated one at a time here: every pair's history bit for bit, and each particle's force and
// torque the sum of its pairs'. Returns the number of candidates across a periodic boundary.
std::size_t ExpectForceLoopIsItsPairs(Model model, const State& loaded) {
  // The same state without walls, gravity or drag: its forces are the pairs' alone.
  model.gravity = Vec3::Zero();
  model.viscous_drag = 0.0;
  Simulation sim(model, loaded);
  for (std::size_t w = 0; w < sim.state().walls.size(); ++w) sim.RemoveWall(w);
  const State before = sim.state();
  const bool evaluated = sim.EvaluateForces().ok();
  EXPECT_TRUE(evaluated);
  if (!evaluated) return 0;
  const State& after = sim.state();
  EXPECT_EQ(after.pairs.size(), before.pairs.size()) << "the evaluation rebuilt the list";
  if (after.pairs.size() != before.pairs.size()) return 0;
  const Particles& p = before.particles;

  std::vector<Vec3> f(p.size(), Vec3::Zero()), t(p.size(), Vec3::Zero());
  Vec3 shifts[27];
  ImageShifts(before.domain, shifts);
  int touching = 0, history_mismatches = 0;
  std::size_t across = 0;
  std::vector<PairForce> expected_visits;  // point: the contact point relative to x_i
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < before.pairs.size(); ++k) {
          const std::uint32_t i = before.pairs.first[k], j = before.pairs.second[k];
          across += !shifts[before.pairs.image[k]].isZero(0.0);
          const Vec3 d = p.x(j) + shifts[before.pairs.image[k]] - p.x(i);
          const double dist = d.norm();
          ContactHistory h = before.pairs.history[k];
          if (dist >= p.r(i) + p.r(j)) {
            h = ContactHistory{};
          } else {
            ++touching;
            ContactGeometry g;  // SPEC "Units and conventions"; contact point mid-overlap
            g.n = d * (1.0 / dist);
            g.delta = p.r(i) + p.r(j) - dist;
            g.r_i = p.r(i) - 0.5 * g.delta;
            g.r_j = p.r(j) - 0.5 * g.delta;
            g.v_rel = p.v(j) - p.v(i) - (g.r_i * p.w(i) + g.r_j * p.w(j)).cross(g.n);
            g.w_rel = p.w(i) - p.w(j);
            g.r_eff = p.r(i) * p.r(j) / (p.r(i) + p.r(j));
            g.m_eff = 1.0 / (p.inv_m(i) + p.inv_m(j));
            g.inv_I_i = p.inv_I(i);
            g.inv_I_j = p.inv_I(j);
            g.dt = model.dt;
            const ContactResult c = law.Evaluate(g, h);
            expected_visits.push_back({i, j, d, g.r_i * g.n, c.force_on_j, c.force_on_j.dot(g.n)});
            f[i] -= c.force_on_j;
            f[j] += c.force_on_j;
            t[i] += c.torque_i;
            t[j] += c.torque_j;
          }
          const ContactHistory& got = after.pairs.history[k];
          if (!(SameBits(got.delta_n0, h.delta_n0) && SameBits(got.xi, h.xi))) ++history_mismatches;
        }
      },
      model.particle_contact);
  EXPECT_GT(touching, static_cast<int>(2 * p.size())) << "too few contacts to test";
  EXPECT_EQ(history_mismatches, 0) << "of " << before.pairs.size() << " pairs";

  double f_scale = 0.0, t_scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) f_scale = std::max(f_scale, f[i].norm()), t_scale = std::max(t_scale, t[i].norm());
  int load_mismatches = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if ((after.particles.f(i) - f[i]).norm() > 1e-12 * f_scale || (after.particles.t(i) - t[i]).norm() > 1e-12 * t_scale)
      ++load_mismatches;
  EXPECT_EQ(load_mismatches, 0) << "particles whose force or torque is not the sum of their pairs'";

  // The measures' visit of the contacts (curve rows, stresses) sees the same contacts in the list's
  // order with the same bits.
  std::vector<PairForce> visits;
  VisitContactForces(model, before, [&](const PairForce& c) { visits.push_back(c); });
  EXPECT_EQ(visits.size(), expected_visits.size());
  int visit_mismatches = 0;
  for (std::size_t v = 0; v < std::min(visits.size(), expected_visits.size()); ++v) {
    const PairForce &got = visits[v], &want = expected_visits[v];
    Vec3 point = p.x(want.i) + want.point;
    for (int a = 0; a < 3; ++a) {  // a point past a periodic face is reported inside the box
      const Domain& box = before.domain;
      if (!box.periodic[a]) continue;
      if (point[a] < box.lo[a]) point[a] += box.hi[a] - box.lo[a];
      else if (point[a] >= box.hi[a]) point[a] -= box.hi[a] - box.lo[a];
    }
    const bool same_point = SameBits(got.point, point);
    if (!(got.i == want.i && got.j == want.j && SameBits(got.branch, want.branch) &&
          SameBits(got.force_on_j, want.force_on_j) && SameBits(got.fn, want.fn) && same_point))
      ++visit_mismatches;
  }
  EXPECT_EQ(visit_mismatches, 0) << "contacts the visit reports otherwise than the pairs one at a time";
  return across;
}

TEST(Lanes, TheForceLoopAppliesEachPairsResultToItsOwnParticles) {
  DieScenario die = SmallDie(600, 5);
  Simulation loading(die.model, die.state);
  for (int k = 0; k < 4000; ++k) ASSERT_TRUE(loading.Step().ok());  // dense, loaded, turning
  ExpectForceLoopIsItsPairs(die.model, loading.state());
}

// A dense periodic packing: candidates across the box's faces mix periodic images in one batch.
TEST(Lanes, TheForceLoopTakesEachPairsPeriodicImage) {
  DensePackingSpec spec;
  spec.particles = 800;
  spec.seed = 3;
  spec.shrink_steps = 3000;
  spec.relax_steps = 1000;
  const State packed = BuildDensePacking(spec, Material{});
  const Model model = ModelFrom({{"gravity_m_s2", 0.0}});  // the paper's law on the linear law's packing
  const std::size_t across = ExpectForceLoopIsItsPairs(model, packed);
  EXPECT_GT(across, packed.particles.size() / 10) << "too few candidates across the box's faces";
}

}  // namespace
}  // namespace agglofit::testing
