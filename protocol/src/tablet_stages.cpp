// Relaxation and diametral compression: the tablet out of the die (Sec. 3, Fig. 3d-e).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <type_traits>
#include <unordered_map>
#include <variant>

#include "agglofit/engine/observables.h"
#include "agglofit/protocol/tablet_measures.h"
#include "seated_states.h"
#include "stages.h"

namespace agglofit::protocol::detail {

using namespace agglofit::engine;

namespace {

std::string Num(double v, int precision = 4) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

// The angular frequency of two mean spheres on the unloading spring (k2 of the paper's law, kn of the
// linear one) [rad/s].
double ContactFrequency(const Model& m, double r_mean, double density) {
  const double k = std::visit(
      [&](const auto& law) {
        if constexpr (std::is_same_v<std::decay_t<decltype(law)>, PaperContactLaw>) return law.Stiffness(0.5 * r_mean).k2;
        else return law.kn;
      },
      m.particle_contact);
  const double m_eff = 0.5 * density * 4.0 / 3.0 * kPi * r_mean * r_mean * r_mean;
  return std::sqrt(k / m_eff);
}

// The piston is removed and the die widens at the release speed until no particle touches it: the
// radial stress is released as gently as the axial one was at unloading (removing the die at once
// launches the outer particles off the tablet). Then the die and its floor go, and the tablet relaxes
// until the kinetic energy of its internal motion (about its centre of mass) has decayed below a
// fraction of the stage's peak, or its rms speed below a fraction of the release speed. The free
// tablet may drift and spin as a whole (nothing holds it: the scaled gravity is 1e-6 g, and its
// angular momentum is conserved), so the kinetic energy tested is that of the motion relative to the
// rigid-body motion, and at the end the tablet is placed at rest: its rigid-body velocity and spin are
// subtracted, which leaves its internal state untouched. Particles that have flown off the tablet are
// removed (counted).
bool TouchesWall(const State& s, std::size_t wall) {
  const Wall& w = s.walls[wall];
  double delta;
  Vec3 n;
  for (std::size_t i = 0; i < s.particles.size(); ++i)
    if (WallOverlap(w, s.particles.x(i), s.particles.r(i), delta, n)) return true;
  return false;
}

// Particles that touch no other one and lie outside the tablet's extent (knocked off its surface).
// Rattlers in its pores stay. Removing them keeps the grid small (a particle flying away would
// stretch it) and keeps them from sitting where a platen will be placed.
std::size_t RemoveEscapedParticles(Simulation& sim) {
  const State& s = sim.state();
  const std::vector<std::uint8_t> member = InContact(s);
  const TabletGeometry g = MeasureTablet(s);
  std::vector<std::uint8_t> escaped(member.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < member.size(); ++i) {
    if (member[i]) continue;
    const Vec3 x = s.particles.x(i);
    const double r = s.particles.r(i);
    // Inside: within the radius and the z and y extents of the particles in contact (the platens
    // are placed at the y extent, so a loose particle beyond it would start inside a platen).
    const bool inside = std::hypot(x.x() - g.centre.x(), x.y() - g.centre.y()) + r <= g.radius &&
                        x.z() - r >= g.z_min && x.z() + r <= g.z_max && x.y() - r >= g.y_min &&
                        x.y() + r <= g.y_max;
    escaped[i] = !inside;
    any = any || !inside;
  }
  return any ? sim.RemoveParticles(escaped) : 0;
}

// Particles that hang from the tablet by a single contact, removed until none is left (a chain of
// them goes link by link). The bonded model would give each one bond; it sticks out of the surface,
// so it would set where a platen is placed, be knocked off at the first touch, and leave the platen
// travelling up to a particle diameter (several % of dL/D on a small tablet) before it meets the tablet.
std::size_t RemoveDanglingParticles(Simulation& sim) {
  std::size_t removed = 0;
  while (true) {
    const std::vector<std::uint32_t> count = ContactCounts(sim.state());
    std::vector<std::uint8_t> dangling(count.size(), 0);
    bool any = false;
    for (std::size_t i = 0; i < count.size(); ++i) any = (dangling[i] = count[i] == 1) || any;
    if (!any) return removed;
    removed += sim.RemoveParticles(dangling);
  }
}

class Relaxation final : public StageRunner {
 public:
  Stage id() const override { return Stage::kRelaxation; }
  std::string Run(StageContext& c) override {
    const RelaxationSpec& spec = c.scenario.relaxation;
    std::int64_t release_steps = 0;
    ProtocolRecord& rec = c.record;
    rec.removed_particles = 0;
    c.sim->RemoveWall(rec.piston_wall);
    c.sim->mutable_state().walls[rec.die_wall].radial_speed = spec.die_release_speed;
    while (TouchesWall(c.sim->state(), rec.die_wall)) {
      for (int k = 0; k < 10; ++k) c.Step("relaxation");
      if (c.stage_steps >= spec.max_steps)
        throw ProtocolError("relaxation: the die still touches the tablet after relaxation.max_steps = " +
                            std::to_string(spec.max_steps) + " steps of widening");
      c.Progress("relaxation", [&](ProgressInfo& p) {
        p.quantity = "die release, radius " + Num(c.sim->state().walls[rec.die_wall].radius * 1e3) + " mm";
      });
    }
    release_steps = c.stage_steps;
    c.sim->RemoveWall(rec.die_wall);
    c.sim->RemoveWall(rec.floor_wall);
    InternalMotion motion = MeasureInternalMotion(c.sim->state());
    double peak = motion.kinetic_energy, ke = peak;
    // Quasi-static: the internal motion is slow against the loading speeds of the protocol.
    const double slow = spec.rms_speed_fraction * spec.die_release_speed;
    const double omega = ContactFrequency(c.sim->model(), rec.mean_radius, c.scenario.engine.material.Density());
    std::string settled;
    while (true) {
      c.Step("relaxation");
      if (c.stage_steps % spec.check_every == 0) {
        rec.removed_particles += RemoveEscapedParticles(*c.sim);
        motion = MeasureInternalMotion(c.sim->state());
        ke = motion.kinetic_energy;
        peak = std::max(peak, ke);
        if (c.stage_steps - release_steps >= spec.min_steps) {
          if (ke <= spec.kinetic_energy_ratio * peak) settled = "E_k fell to " + Num(peak > 0 ? ke / peak : 0.0, 3) + " of its peak";
          else if (motion.RmsSpeed() <= slow) settled = "the rms speed fell to " + Num(motion.RmsSpeed(), 3) + " m/s";
          else if (c.stage_steps - release_steps >= spec.ringing_after &&
                   motion.RmsSpeed() / omega <= spec.ringing_amplitude_fraction * rec.mean_radius)
            settled = "only elastic ringing is left (amplitude " + Num(motion.RmsSpeed() / omega / rec.mean_radius, 3) +
                      " of the mean radius, rms speed " + Num(motion.RmsSpeed(), 3) + " m/s)";
          if (!settled.empty()) break;
        }
      }
      if (c.stage_steps >= spec.max_steps)
        throw ProtocolError("relaxation: the tablet did not settle: E_k / E_k,peak = " + Num(peak > 0 ? ke / peak : 0.0) +
                            " after relaxation.max_steps = " + std::to_string(spec.max_steps) +
                            " steps (thresholds: relaxation.kinetic_energy_ratio = " + Num(spec.kinetic_energy_ratio) +
                            ", rms speed " + Num(slow) + " m/s; it is " + Num(motion.RmsSpeed()) + " m/s)");
      c.Progress("relaxation", [&](ProgressInfo& p) {
        p.quantity = "E_k/E_k,peak " + Num(peak > 0 ? ke / peak : 0.0, 3);
        p.fraction = c.stage_steps - release_steps < spec.min_steps || !(ke > 0.0) || !(peak > ke)
                         ? -1.0
                         : std::clamp(std::log(ke / peak) / std::log(spec.kinetic_energy_ratio), 0.0, 1.0);
      });
    }
    rec.dangling_removed = RemoveDanglingParticles(*c.sim);
    rec.removed_particles += rec.dangling_removed + RemoveEscapedParticles(*c.sim);
    const InternalMotion whole = MeasureInternalMotion(c.sim->state());
    RemoveRigidMotion(c.sim->mutable_state().particles, whole);
    const Vec3 drift = whole.drift;
    // Relative velocities do not change, so the forces stay what they were (no walls are active).
    const TabletGeometry g = MeasureTablet(c.sim->state());
    rec.coordination_relaxed = ContactsPerParticle(c.sim->state());
    rec.tablet_centre = g.centre;
    rec.tablet_radius = g.radius;
    rec.tablet_thickness = g.thickness;
    rec.tablet_y_min = g.y_min;
    rec.tablet_y_max = g.y_max;
    rec.relaxation_ke_peak = peak;
    rec.relaxation_ke_end = ke;
    rec.relaxation_drift_speed = drift.norm();
    rec.relaxation_spin = whole.spin.norm();
    return "the die released the tablet in " + std::to_string(release_steps) + " steps; " + settled + " (peak " +
           Num(peak, 3) + " J); " +
           std::to_string(rec.removed_particles) + " particles off the tablet were removed (" +
           std::to_string(rec.dangling_removed) + " hanging by one contact); the tablet, drifting at " + Num(drift.norm(), 3) + " m/s and spinning at " +
           Num(whole.spin.norm(), 3) + " rad/s, was placed at rest";
  }
};

// Bonds form between the overlapping pairs; two platens normal to y are placed at the tablet's
// extent, seat it (scenario.h) and then close at the platen speed until sigma_1 has fallen below a
// fraction of its peak, or dL/D reaches its limit.
class Diametral final : public StageRunner {
 public:
  Stage id() const override { return Stage::kDiametral; }
  std::string Run(StageContext& c) override {
    const DiametralSpec& spec = c.scenario.diametral;
    const ProtocolRecord& rec = c.record;
    DiametralResult& out = c.diametral;
    const bool on_reference = spec.seating_sigma1 > 0.0 && spec.seating_bonds == DiametralSpec::SeatingBonds::kReference;
    std::optional<Simulation> relaxed;  // the tablet before bonds, for the seating on reference bonds
    if (on_reference) relaxed.emplace(c.Sim().model(), c.Sim().state());
    Simulation& sim = c.Sim();
    const std::size_t n = sim.state().particles.size();
    out.formation = FormBondsOf(c.scenario, sim);
    const double n0 = static_cast<double>(out.formation.bonds);
    out.bond_coordination_initial = 2.0 * n0 / static_cast<double>(n);
    out.mean_overlap_over_r = out.formation.mean_overlap / rec.mean_radius;
    const InteriorCoordination interior =
        MeasureInteriorBondCoordination(sim.state(), MeasureTablet(sim.state()), 4.0 * rec.mean_radius);
    out.bond_coordination_interior = interior.bond_coordination;
    out.interior_particles = interior.particles;

    const double D = 2.0 * rec.tablet_radius, area = kPi * rec.tablet_radius * rec.tablet_thickness;
    const Vec3 centre = rec.tablet_centre;
    const double y_mid = 0.5 * (rec.tablet_y_min + rec.tablet_y_max);
    const std::size_t bottom = sim.AddWall(
        Wall::Plane("platen_bottom", Vec3(centre.x(), rec.tablet_y_min - spec.initial_gap, centre.z()), Vec3::UnitY()));
    const std::size_t top = sim.AddWall(
        Wall::Plane("platen_top", Vec3(centre.x(), rec.tablet_y_max + spec.initial_gap, centre.z()), -Vec3::UnitY()));
    auto gap = [&] { return sim.state().walls[top].point.y() - sim.state().walls[bottom].point.y(); };
    const double gap_placed = gap() - 2.0 * spec.initial_gap;  // the tablet's extent
    std::string seated;
    const double preload = spec.seating_sigma1 * area, min_gap = gap_placed - spec.seating_max_travel * D;
    if (on_reference) seated = SeatOnReferenceBonds(c, std::move(*relaxed), bottom, top, preload, min_gap);
    else if (spec.seating_sigma1 > 0.0) seated = Seat(c, bottom, top, preload, min_gap, spec.seating_min_contacts);
    Model doubled = sim.model();
    doubled.dt *= 2.0;
    out.loading_step_factor = LoadingStepFactor(spec, sim.state().particles.size(),
                                                doubled.dt <= ComputeStabilityBound(doubled, sim.state()).dt);
    if (out.loading_step_factor != 1.0) {
      Model loading = sim.model();
      loading.dt *= out.loading_step_factor;
      NamingTimeStep(kBondedTimeStepSetting, [&] { sim.SetModel(std::move(loading)); });
    }
    out.seating_travel_over_D = (gap_placed - gap()) / D;
    out.seating_bonds_broken = sim.state().bonds.size() - sim.state().bonds.CountIntact();
    // dL/D counts from the seated gap; without seating, from the tablet's extent.
    const double gap0 = spec.seating_sigma1 > 0.0 ? gap() : gap_placed;
    std::int64_t loading_steps = 0;
    const double dt = sim.model().dt;
    const auto steps_per_row =
        std::max<std::int64_t>(1, std::llround(spec.output_every_dLD * D / (spec.platen_speed * dt)));
    const double ke0 = ComputeKineticEnergy(sim.state().particles).total();

    double f_top = 0.0, f_bottom = 0.0, peak = 0.0, dLD_prev = 0.0, last_sigma1 = 0.0;
    std::size_t broken_prev = 0;
    std::string stop;
    const MeasureContext measure{D, area};
    const ProfileRves profile_rves = MakeProfileRves(Vec3(centre.x(), y_mid, centre.z()), D, rec.tablet_thickness,
                                                     spec.rve_fraction, spec.profile_points);
    while (stop.empty()) {
      Balance(sim.mutable_state(), bottom, top, spec);
      if (!c.scenario.effects.empty()) MovePlatens(c, bottom, top, gap(), gap0, D);
      c.Step("diametral");
      if (spec.rigid_motion == DiametralSpec::RigidMotion::kHeld) HoldRigidMotion(sim.mutable_state().particles);
      ++loading_steps;
      const State& s = sim.state();
      f_top += s.walls[top].force.y();
      f_bottom -= s.walls[bottom].force.y();
      // Reported on any step, not only on rows: Progress asks every 32nd step, which a row may never be.
      c.Progress("diametral", [&](ProgressInfo& p) {
        const double at = (gap0 - gap()) / D;
        p.quantity = "dL/D " + Num(at, 3) + ", sigma_1 " + Num(last_sigma1 / 1e6, 3) + " MPa (peak " + Num(peak / 1e6, 3) + ")";
        p.fraction = std::clamp(at / spec.max_dLD, 0.0, 1.0);  // an upper bound: the drop may stop it sooner
        p.fraction_from_step = c.stage_steps - loading_steps;  // dL/D counts from the seated gap
      });
      if (loading_steps % steps_per_row != 0) continue;
      const double t = static_cast<double>(loading_steps) * dt;
      const double dLD = (gap0 - gap()) / D;
      const double rows = static_cast<double>(steps_per_row);
      CurveRow row{};
      row.step = s.step;
      row.time = t;
      row.dLD = dLD;
      row.force_top = f_top / rows;
      row.force_bottom = f_bottom / rows;
      f_top = f_bottom = 0.0;
      for (const ActiveEffect& e : c.scenario.effects) e.effect->Measure(measure, row);
      // A machine's crosshead does not go back: where an effect's recorded travel would (a compliant
      // machine or a seating layer giving back its deflection as the force falls), the row is not
      // recorded, and the force drop shows at the travel reached, as on a lab curve.
      const bool advances = c.scenario.effects.empty() || out.curve.empty() || row.dLD > dLD_prev;
      if (row.dLD >= 0.0 && advances) {
        row.sigma1 = 0.5 * (row.force_top + row.force_bottom) / area;
        row.bonds_intact = s.bonds.CountIntact();
        row.bonds_broken = s.bonds.size() - row.bonds_intact;
        for (const BondBreakEvent& e : s.bonds.breaks) (e.mode == BondBreak::kTension ? row.tension_breaks : row.shear_breaks)++;
        row.break_rate = n0 > 0 && row.dLD > dLD_prev
                             ? static_cast<double>(row.bonds_broken - broken_prev) / (row.dLD - dLD_prev) / n0
                             : 0.0;
        row.kinetic_energy = ComputeKineticEnergy(s.particles).total();
        row.kinetic_energy_ratio = ke0 > 0.0 ? row.kinetic_energy / ke0 : 0.0;
        // At a new peak the same pass over the contacts gives the sigma_x profile's stresses.
        const bool new_peak = row.sigma1 > peak;
        std::vector<Eigen::Matrix3d> stresses;
        const ContactStatistics cs = new_peak ? MeasureContacts(sim.model(), s, profile_rves.boxes, stresses, sim.team())
                                              : MeasureContacts(sim.model(), s, sim.team());
        row.mean_abs_fn = cs.mean_abs_fn;
        row.coordination = cs.coordination;
        row.bond_coordination = 2.0 * static_cast<double>(row.bonds_intact) / static_cast<double>(n);
        broken_prev = row.bonds_broken;
        dLD_prev = row.dLD;
        out.curve.push_back(row);
        if (new_peak) {
          // The peak's measures are taken at each new peak, not from a copy of the state (which
          // would double the stage's memory).
          peak = row.sigma1;
          out.peak_row = out.curve.size() - 1;
          out.bond_forces_at_peak = MeasureBondForces(s.bonds);
          out.profile = SigmaXProfile(stresses, profile_rves);
          if (c.options.peak_snapshot) TakeSnapshot(s, out.peak);
        }
        // A drop only counts once bonds break: the first touches of single protruding particles make
        // small early peaks that are not the tablet's failure.
        if (peak > 0.0 && row.dLD >= spec.min_dLD_for_stop && row.sigma1 < spec.stop_fraction * peak &&
            static_cast<double>(row.bonds_broken) >= spec.min_broken_fraction * n0)
          stop = "sigma_1 fell below " + Num(spec.stop_fraction) + " of its peak";
      }
      if (dLD >= spec.max_dLD) {
        if (!(peak > 0.0))
          throw ProtocolError("diametral: the platens never touched the tablet (no platen force up to dL/D = " +
                              Num(dLD) + "; diametral.initial_gap_m = " + Num(spec.initial_gap) + " m)");
        if (stop.empty()) stop = "dL/D reached diametral.max_dLD = " + Num(spec.max_dLD);
      }
      last_sigma1 = row.sigma1;
    }
    const State& s = sim.state();
    out.bonds_broken = s.bonds.size() - s.bonds.CountIntact();
    for (const BondBreakEvent& e : s.bonds.breaks) (e.mode == BondBreak::kTension ? out.tension_breaks : out.shear_breaks)++;
    out.seating_check = CheckSeating(out.curve, out.peak_row, spec.seating_sigma1);
    out.stop = stop;
    return seated.empty() ? stop : seated + "; " + stop;
  }

 private:
  // Forms the bonds on the relaxed tablet and sets the bonded stage's contact laws: the paper's
  // switches the adhesion off (SPEC "Parallel bonds") and keeps the wall law of stages 1-4 for the
  // platens; effects may change both (effects/effect.h). Seating runs at the die stages' step (the
  // platens settle on a few surface spheres); the loading at time_step_factor times it (set once seated).
  static BondFormation FormBondsOf(const Scenario& scenario, Simulation& sim) {
    const BondFormation formed = sim.FormBonds();
    Model bonded = sim.model();
    bonded.particle_contact = WithoutAdhesion(sim.model().particle_contact);
    for (const ActiveEffect& e : scenario.effects) {
      e.effect->BondedContactLaw(sim.model().particle_contact, bonded.particle_contact);
      e.effect->BondedWallLaw(sim.model().wall_contact, bonded.wall_contact);
    }
    NamingTimeStep(kBondedTimeStepSetting, [&] { sim.SetModel(std::move(bonded)); });
    return formed;
  }

  // What makes the seated state on reference bonds: the tablet (its particles' positions and radii)
  // and the resolved scenario but the settings that do not act before the loading (the test's bond
  // parameters, the loading's stop and output).
  static std::string SeatingKey(const Scenario& scenario, const State& relaxed) {
    nlohmann::json j = scenario.resolved;
    for (const char* k : {"E_b_Pa", "sigma_c_Pa", "tau_c_Pa"}) j["engine"]["bond"].erase(k);
    for (const char* k : {"stop_fraction_of_peak", "min_dLD_for_stop", "min_broken_fraction", "max_dLD", "output_every_dLD",
                          "rve_fraction_of_D", "profile_points", "time_step_factor", "platen_balance_gain"})
      j["diametral"].erase(k);
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the positions and radii
    auto mix = [&](double v) {
      unsigned char b[sizeof v];
      std::memcpy(b, &v, sizeof v);
      for (unsigned char x : b) h = (h ^ x) * 1099511628211ull;
    };
    const Particles& p = relaxed.particles;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 x = p.x(i);
      mix(x.x()), mix(x.y()), mix(x.z()), mix(p.r(i));
    }
    return std::to_string(p.size()) + ":" + std::to_string(h) + ":" + j.dump();
  }

  // diametral.seating_bonds "reference" (scenario.h). `relaxed` is the tablet before bonds; c's
  // simulation holds it with the test's bonds and the two platens placed. The tablet seated on the
  // reference bonds (made here once per tablet and settings, else taken from the checkpoint's
  // copies) replaces it, its bonds replaced by the test's on the same pairs; the platens then seat
  // again on their first spheres.
  static std::string SeatOnReferenceBonds(StageContext& c, Simulation relaxed, std::size_t bottom, std::size_t top,
                                          double preload, double min_gap) {
    const DiametralSpec& spec = c.scenario.diametral;
    DiametralResult& out = c.diametral;
    const std::string key = SeatingKey(c.scenario, relaxed.state());
    Model test_model = c.Sim().model();
    State test = std::move(*c.sim).ReleaseState();
    bool made_here = false;
    const std::shared_ptr<const SeatedTablet> seated = c.seated->Get(key, [&] {
      made_here = true;
      Model reference = relaxed.model();
      reference.bond.E_b = spec.seating_reference_E_b;
      reference.bond.sigma_c = reference.bond.tau_c = spec.seating_reference_sigma_c;
      reference.bond.hooks.clear();  // the effects' per-bond properties belong to the test
      NamingTimeStep(kBondedTimeStepSetting, [&] { relaxed.SetModel(std::move(reference)); });
      FormBondsOf(c.scenario, relaxed);
      for (std::size_t w : {bottom, top}) {
        Wall platen = test.walls[w];
        platen.history.clear();
        if (relaxed.AddWall(std::move(platen)) != w) throw std::logic_error("the platens' walls moved");
      }
      c.sim.emplace(std::move(relaxed));
      Seat(c, bottom, top, preload, min_gap, spec.seating_min_contacts);
      SeatedTablet t;
      t.state = std::move(*c.sim).ReleaseState();
      t.bottom = bottom;
      t.top = top;
      t.steps = out.seating_steps;
      t.stops = out.seating_stops;
      t.spheres_top = out.seating_spheres_top;
      t.spheres_bottom = out.seating_spheres_bottom;
      t.bonds_broken = t.state.bonds.size() - t.state.bonds.CountIntact();
      return t;
    });
    if (seated->bottom != bottom || seated->top != top) throw std::logic_error("the seated tablet's platens moved");
    // The test's bonds, formed on the relaxed tablet, renamed to the seated tablet's particle order.
    State s = seated->state;
    std::vector<std::uint32_t> at(s.particles.size());
    {
      std::unordered_map<std::int64_t, std::uint32_t> index_of_id;
      for (std::size_t i = 0; i < s.particles.size(); ++i) index_of_id[s.particles.id[i]] = static_cast<std::uint32_t>(i);
      for (std::size_t i = 0; i < test.particles.size(); ++i) at[i] = index_of_id.at(test.particles.id[i]);
    }
    Bonds bonds = std::move(test.bonds);
    bonds.Remap(at, s.particles.size());
    // Each keeps its own stiffness and strength and takes the state of its reference bond there: its
    // loads (the tablet stays in equilibrium) and whether the seating broke it. So the seated tablet,
    // the damage at the platens included, is the same for every test.
    const Bonds& held = s.bonds;
    if (held.first != bonds.first || held.second != bonds.second)
      throw std::logic_error("the seated tablet's bonds are not the test's pairs");
    for (std::size_t k = 0; k < bonds.size(); ++k) {
      ParallelBondState& b = bonds.state[k];
      const ParallelBondState& r = held.state[k];
      b.fn = r.fn;
      b.ft = r.ft;
      b.mn = r.mn;
      b.mt = r.mt;
    }
    bonds.intact = held.intact;
    bonds.breaks = held.breaks;
    s.bonds = std::move(bonds);
    s.forces_valid = false;
    NamingTimeStep(kBondedTimeStepSetting, [&] { c.sim.emplace(std::move(test_model), std::move(s)); });
    const std::int64_t made_steps = made_here ? out.seating_steps : 0;
    out.seating_steps = 0;
    out.seating_stops = 0;
    std::string again = Seat(c, bottom, top, preload, min_gap, 1);
    out.seating_reference_steps = seated->steps;
    out.seating_reference_bonds_broken = seated->bonds_broken;
    out.seating_reused = !made_here;
    out.seating_steps += made_steps;
    out.seating_stops += seated->stops;
    out.seating_spheres_top = seated->spheres_top;
    out.seating_spheres_bottom = seated->spheres_bottom;
    return (made_here ? "seated on the reference bonds in " + std::to_string(seated->steps) + " steps, then "
                      : "from the tablet seated on the reference bonds, ") + again;
  }

  // The spheres a wall overlaps.
  static std::int64_t SpheresTouching(const State& s, std::size_t wall) {
    std::int64_t n = 0;
    double delta;
    Vec3 normal;
    for (std::size_t i = 0; i < s.particles.size(); ++i)
      n += WallOverlap(s.walls[wall], s.particles.x(i), s.particles.r(i), delta, normal) ? 1 : 0;
    return n;
  }

  // Removes the tablet's rigid-body motion but its centre-of-mass velocity along the loading axis y,
  // which the platens' balance lets it have (scenario.h, rigid_motion).
  static void HoldRigidMotion(Particles& p) {
    InternalMotion m = MeasureRigidMotion(p);
    m.drift.y() = 0.0;
    RemoveRigidMotion(p, m);
  }

  // The effects' platen motion (effects/effect.h), after Balance.
  static void MovePlatens(StageContext& c, std::size_t bottom, std::size_t top, double gap, double gap0, double D) {
    State& s = c.Sim().mutable_state();
    PlatenState ps{gap, gap0, s.walls[top].force.y(), -s.walls[bottom].force.y(), c.scenario.diametral.platen_speed, D};
    double v_bottom = s.walls[bottom].velocity.y(), v_top = -s.walls[top].velocity.y();
    for (const ActiveEffect& e : c.scenario.effects) e.effect->PlatenMotion(ps, v_bottom, v_top);
    s.walls[bottom].velocity = Vec3(0, v_bottom, 0);
    s.walls[top].velocity = Vec3(0, -v_top, 0);
  }

  // The gap closes at the platen speed; the platens' common motion follows the tablet (scenario.h):
  // u = gain (v/2) (F_top - F_bottom) / mean force, within +-v/2, so that at most one platen stands
  // still while the other moves at the full speed, as in a machine with one fixed platen.
  static void Balance(State& s, std::size_t bottom, std::size_t top, const DiametralSpec& spec) {
    const double half = 0.5 * spec.platen_speed;
    const double f_top = s.walls[top].force.y(), f_bottom = -s.walls[bottom].force.y();
    const double mean = 0.5 * (f_top + f_bottom);
    const double u =
        mean > 0.0 ? std::clamp(spec.platen_balance_gain * half * (f_top - f_bottom) / mean, -half, half) : 0.0;
    s.walls[bottom].velocity = Vec3(0, half + u, 0);
    s.walls[top].velocity = Vec3(0, -half + u, 0);
  }

  // Each platen closes at half the platen speed while its force is below the preload (or it has
  // not yet touched its seating_min_contacts spheres) and stands still once it has reached it.
  // Seated on one sphere it never backs off: a proportional force control chatters on the first
  // stiff sphere it meets, whose unloading spring turns one step of travel into more than the
  // preload; on k > 1 spheres it backs off at a trimmed speed (below). Seated: both forces at least
  // (1 - tolerance) x the preload (and at most the back-off band's top), and the tablet's centre of
  // mass at rest, for seating_confirm steps in a row. A tablet that rolls or slides off a platen
  // lets that platen's force fall, and the platen closes again.
  static std::string Seat(StageContext& c, std::size_t bottom, std::size_t top, double preload, double min_gap,
                          std::int64_t min_contacts) {
    const DiametralSpec& spec = c.scenario.diametral;
    DiametralResult& out = c.diametral;
    Simulation& sim = c.Sim();
    const double half = 0.5 * spec.platen_speed, reached = (1.0 - spec.seating_tolerance) * preload;
    std::int64_t confirmed = 0;
    double f_top = 0.0, f_bottom = 0.0;
    bool touched = false;
    // A platen keeps closing until it has touched seating_min_contacts spheres at once (scenario.h);
    // once it has, that count is not asked again (a sphere at the edge of the contact zone touches
    // and leaves as the platen stands still).
    auto enough_on = [&](std::size_t wall) {
      if (min_contacts <= 1) return true;
      const std::int64_t on = SpheresTouching(sim.state(), wall);
      std::int64_t& most = wall == top ? out.seating_spheres_top : out.seating_spheres_bottom;
      most = std::max(most, on);
      return on >= min_contacts;
    };
    bool top_on = enough_on(top), bottom_on = enough_on(bottom);
    auto SpheresAsked = [&]() -> std::string {
      if (min_contacts <= 1) return "";
      return "; the most spheres each platen touched at once: " + std::to_string(out.seating_spheres_top) + " (top) and " +
             std::to_string(out.seating_spheres_bottom) + " (bottom) of the diametral.seating_min_contacts = " +
             std::to_string(min_contacts) + " asked";
    };
    // Closing onto k spheres drives a platen's force far past the preload (8-11x on a 5,000-particle
    // tablet): once both platens have their k spheres (one backing off while the other still closes
    // would carry the tablet along at a constant gap), each backs off until its force is at most
    // kBackOffBelow x the preload, so the test starts near the preload. On the spheres' stiff
    // unloading springs one step of travel at v/2 can move the force by more than the band
    // [preload, kBackOffBelow x preload] and make the platen chatter; so a platen halves its
    // trimming speed each time it turns back, and regains it by 1 % a step while it keeps its way
    // (a tablet that gives way later is followed at up to v/2 again).
    constexpr double kBackOffBelow = 2.0;
    const double most = min_contacts > 1 ? kBackOffBelow * preload : std::numeric_limits<double>::infinity();
    struct Trim {
      double speed, last = 0.0;
    };
    Trim trim_top{half}, trim_bottom{half};
    auto speed = [&](double f, bool on, Trim& t) {
      if (!on) return half;
      const double want = f < preload ? 1.0 : f > most && top_on && bottom_on ? -1.0 : 0.0;
      if (want != 0.0 && t.last != 0.0) t.speed = want != t.last ? 0.5 * t.speed : std::min(half, 1.01 * t.speed);
      if (want != 0.0) t.last = want;
      return want * t.speed;
    };
    while (confirmed < spec.seating_confirm) {
      State& s = sim.mutable_state();
      f_top = s.walls[top].force.y();
      f_bottom = -s.walls[bottom].force.y();
      s.walls[bottom].velocity = Vec3(0, speed(f_bottom, bottom_on, trim_bottom), 0);
      s.walls[top].velocity = Vec3(0, -speed(f_top, top_on, trim_top), 0);
      c.Step("diametral");
      if (spec.rigid_motion == DiametralSpec::RigidMotion::kHeld) HoldRigidMotion(sim.mutable_state().particles);
      ++out.seating_steps;
      top_on = enough_on(top) || top_on;  // counted on every step, for the most it touched
      bottom_on = enough_on(bottom) || bottom_on;
      const bool forces_right = f_top >= reached && f_bottom >= reached && f_top <= most && f_bottom <= most;
      confirmed = forces_right && top_on && bottom_on ? confirmed + 1 : 0;
      // The centre of mass only once the forces are right (it costs a pass over the particles).
      if (confirmed == spec.seating_confirm && TotalMomentum(s.particles).norm() / s.particles.TotalMass() > 0.01 * half) {
        // Still sliding or rolling on its platens: "seating" stops it there, as a hand would.
        if (spec.rigid_motion == DiametralSpec::RigidMotion::kStoppedWhenSeated) {
          Particles& p = sim.mutable_state().particles;
          RemoveRigidMotion(p, MeasureRigidMotion(p));
          ++out.seating_stops;
        }
        confirmed = 0;
      }
      const double gap = s.walls[top].point.y() - s.walls[bottom].point.y();
      touched = touched || f_top > 0.0 || f_bottom > 0.0;
      if (gap <= min_gap && !touched)
        throw ProtocolError("diametral: the platens never touched the tablet (no platen force while they closed by "
                            "diametral.seating_max_travel_over_D x D; diametral.initial_gap_m = " + Num(spec.initial_gap) + " m)");
      if (gap <= min_gap)
        throw ProtocolError("diametral: the platens did not seat the tablet before they had closed by "
                            "diametral.seating_max_travel_over_D x D "
                            "(platen forces " + Num(f_top) + " and " + Num(f_bottom) + " N against the preload " +
                            Num(preload) + " N, diametral.seating_sigma1_Pa = " + Num(spec.seating_sigma1) + SpheresAsked() + ")");
      if (out.seating_steps >= spec.seating_max_steps)
        throw ProtocolError("diametral: the platens did not seat the tablet within diametral.seating_max_steps = " +
                            std::to_string(spec.seating_max_steps) + " steps (platen forces " + Num(f_top) + " and " +
                            Num(f_bottom) + " N against the preload " + Num(preload) + " N, diametral.seating_sigma1_Pa = " +
                            Num(spec.seating_sigma1) + SpheresAsked() + ")");
      c.Progress("diametral", [&](ProgressInfo& p) {
        p.quantity = "seating: platen forces " + Num(f_top / preload, 3) + " and " + Num(f_bottom / preload, 3) + " of the preload";
      });
    }
    out.seated_force_top = f_top;
    out.seated_force_bottom = f_bottom;
    out.seating_preload = preload;
    return "seated in " + std::to_string(out.seating_steps) + " steps at a preload of " + Num(preload, 3) + " N";
  }

  // The RVEs of the sigma_x profile: (f D) x (f D) x t boxes centred on the tablet axis plane, moved
  // along y from -(1 - f)/2 D to (1 - f)/2 D.
  struct ProfileRves {
    std::vector<double> y_over_D;
    std::vector<Box> boxes;
  };
  static ProfileRves MakeProfileRves(const Vec3& centre, double D, double t, double f, int points) {
    ProfileRves rves;
    const double half = 0.5 * f * D, span = 0.5 - 0.5 * f;
    for (int k = 0; k < points; ++k) {
      const double y = -span + 2.0 * span * k / (points - 1);
      const Vec3 mid = centre + Vec3(0, y * D, 0);
      rves.y_over_D.push_back(y);
      rves.boxes.push_back({mid - Vec3(half, half, t), mid + Vec3(half, half, t)});  // the whole thickness
    }
    return rves;
  }

  // Eq. 12 sigma_xx in the profile's RVEs (from their stresses), tension positive, normalised by the
  // largest tension.
  static std::vector<ProfilePoint> SigmaXProfile(const std::vector<Eigen::Matrix3d>& stress, const ProfileRves& rves) {
    std::vector<ProfilePoint> prof;
    double top = 0.0;
    for (std::size_t k = 0; k < stress.size(); ++k) {
      const double sx = -stress[k](0, 0);
      prof.push_back({rves.y_over_D[k], sx, 0.0});
      top = std::max(top, sx);
    }
    if (!(top > 0.0))
      for (const ProfilePoint& q : prof) top = std::max(top, std::abs(q.sigma_x));
    for (ProfilePoint& q : prof) q.normalised = top > 0.0 ? q.sigma_x / top : 0.0;
    return prof;
  }
};

}  // namespace

std::unique_ptr<StageRunner> MakeRelaxation() { return std::make_unique<Relaxation>(); }
std::unique_ptr<StageRunner> MakeDiametral() { return std::make_unique<Diametral>(); }

}  // namespace agglofit::protocol::detail

namespace agglofit::protocol {

SeatingCheck CheckSeating(const std::vector<CurveRow>& curve, std::size_t peak_row, double preload_sigma1) {
  SeatingCheck out;
  if (curve.empty()) return out;
  const double peak = curve[peak_row].sigma1;
  if (!(peak > 0.0)) return out;
  double running_max = 0.0;
  const double counted_from = std::max(0.02 * peak, 2.0 * preload_sigma1);
  for (std::size_t k = 0; k <= peak_row; ++k) {
    const CurveRow& r = curve[k];
    running_max = std::max(running_max, r.sigma1);
    out.pre_peak_drop = std::max(out.pre_peak_drop, (running_max - r.sigma1) / peak);
    if (running_max >= counted_from) out.load_lost = std::max(out.load_lost, (running_max - r.sigma1) / running_max);
    const double mean = 0.5 * (r.force_top + r.force_bottom);
    if (r.sigma1 >= 0.1 * peak && mean > 0.0)
      out.force_imbalance = std::max(out.force_imbalance, std::abs(r.force_top - r.force_bottom) / mean);
  }
  return out;
}

}  // namespace agglofit::protocol
