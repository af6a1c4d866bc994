// Filling, compaction and unloading: the sample in the die (Sec. 3, Fig. 3a-c).
#include <algorithm>
#include <cmath>
#include <sstream>

#include "agglofit/engine/observables.h"
#include "agglofit/engine/packing.h"
#include "agglofit/protocol/tablet_measures.h"
#include "stages.h"

namespace agglofit::protocol::detail {

using namespace agglofit::engine;

double PistonStress(const StageContext& c) {
  const double area = kPi * c.record.die_radius * c.record.die_radius;
  return c.sim->state().walls[c.record.piston_wall].force.z() / area;
}

double InDiePorosity(const StageContext& c) {
  const double area = kPi * c.record.die_radius * c.record.die_radius;
  return 1.0 - c.record.solid_volume / (area * c.sim->state().walls[c.record.piston_wall].point.z());
}

namespace {

std::string Mpa(double pa) {
  std::ostringstream s;
  s.precision(4);
  s << pa / 1e6 << " MPa";
  return s.str();
}

void RecordRow(StageContext& c, Stage stage) {
  const State& s = c.sim->state();
  c.record.compaction.push_back({stage, s.step, s.time, s.walls[c.record.piston_wall].point.z(), PistonStress(c),
                                 InDiePorosity(c), ContactsPerParticle(s)});
}

// The powder settles onto the floor under sample.settle_gravity until its kinetic energy has fallen
// to a fraction of its peak; then the engine's gravity is restored and the piston placed on the bed.
std::string Settle(StageContext& c) {
  const SampleSpec& spec = c.scenario.sample;
  Simulation& sim = c.Sim();
  const Model engine_model = sim.model();
  Model settling = engine_model;
  settling.gravity = Vec3(0.0, 0.0, -spec.settle_gravity);
  sim.SetModel(settling);
  double peak = 0.0, ke = 0.0;
  constexpr std::int64_t kCheckEvery = 50;
  while (true) {
    c.Step("filling (settling)");
    if (c.stage_steps % kCheckEvery != 0) continue;
    ke = ComputeKineticEnergy(sim.state().particles).total();
    peak = std::max(peak, ke);
    // Falling, the energy grows; it has settled once the landings have taken nearly all of it.
    if (ke < peak && ke <= spec.settle_kinetic_energy_ratio * peak) break;
    if (c.stage_steps >= spec.settle_max_steps) {
      std::ostringstream m;
      m << "filling: the powder did not settle: E_k / E_k,peak = " << (peak > 0 ? ke / peak : 0.0)
        << " after sample.settle.max_steps = " << spec.settle_max_steps << " steps (threshold sample.settle.kinetic_energy_ratio = "
        << spec.settle_kinetic_energy_ratio << ")";
      throw ProtocolError(m.str());
    }
    c.Progress("filling", [&](ProgressInfo& p) {
      p.quantity = "settling, E_k/E_k,peak " + std::to_string(peak > 0 ? ke / peak : 0.0).substr(0, 6);
    });
  }
  sim.SetModel(engine_model);
  const Particles& p = sim.state().particles;
  double top = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) top = std::max(top, p.x(i).z() + p.r(i));
  sim.mutable_state().walls[c.record.piston_wall].point.z() = top;
  std::ostringstream why;
  why << "; settled under " << spec.settle_gravity << " m/s^2 in " << c.stage_steps << " steps (E_k fell to "
      << ke / peak << " of its peak), bed top at " << top << " m";
  return why.str();
}

// Random non-overlapping insertion in the die at the fill solid fraction; die wall, floor and piston.
class Filling final : public StageRunner {
 public:
  Stage id() const override { return Stage::kFilling; }
  std::string Run(StageContext& c) override {
    const Scenario& sc = c.scenario;
    Rng rng(sc.sample.seed);
    const std::vector<double> radii = SampleRadii(sc.engine.material.psd, sc.sample.particles, rng);
    ProtocolRecord& rec = c.record;
    rec.die_radius = 0.5 * sc.sample.die_diameter;
    State s;
    for (double r : radii) rec.mean_radius += r;
    rec.mean_radius /= static_cast<double>(radii.size());
    for (double r : radii) rec.solid_volume += 4.0 / 3.0 * kPi * r * r * r;
    rec.fill_height = rec.solid_volume / (sc.sample.fill_solid_fraction * kPi * rec.die_radius * rec.die_radius);
    InsertionRegion region;
    region.lo = Vec3(-rec.die_radius, -rec.die_radius, 0.0);
    region.hi = Vec3(rec.die_radius, rec.die_radius, rec.fill_height);
    region.cylinder = true;
    const std::vector<Vec3> pos = RandomSequentialAddition(radii, region, rng);
    s.particles.Reserve(radii.size());
    for (std::size_t i = 0; i < radii.size(); ++i)
      s.particles.Add(pos[i], radii[i], sc.engine.material.Density(), static_cast<std::int64_t>(i));
    NamingTimeStep(kTimeStepSetting, [&] { c.sim.emplace(sc.engine.model, std::move(s)); });
    rec.die_wall = c.sim->AddWall(Wall::Cylinder("die", Vec3::Zero(), Vec3::UnitZ(), rec.die_radius));
    rec.floor_wall = c.sim->AddWall(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
    rec.piston_wall = c.sim->AddWall(Wall::Plane("piston", Vec3(0, 0, rec.fill_height), -Vec3::UnitZ()));
    std::ostringstream why;
    why << radii.size() << " particles inserted at random in a die of diameter " << sc.sample.die_diameter
        << " m, up to " << rec.fill_height << " m (solid fraction " << sc.sample.fill_solid_fraction << ")";
    if (sc.sample.settle_gravity > 0.0) why << Settle(c);
    return why.str();
  }
};

// The piston approaches fast until sigma_z has stayed above approach_until for approach_confirm steps,
// then moves at the piston speed until sigma_z reaches the target.
class Compaction final : public StageRunner {
 public:
  Stage id() const override { return Stage::kCompaction; }
  std::string Run(StageContext& c) override {
    const CompactionSpec& spec = c.scenario.compaction;
    Wall& piston = c.sim->mutable_state().walls[c.record.piston_wall];
    // A settled bed is compacted at the piston speed from its top (the paper's procedure).
    bool approaching = spec.approach_until > 0.0 && !(c.scenario.sample.settle_gravity > 0.0);
    std::int64_t above = 0;  // consecutive steps with sigma_z >= approach_until
    std::int64_t loading_from = -1;  // the step at which sigma_z last rose through 1 % of the target at the piston speed
    piston.velocity = Vec3(0, 0, -(approaching ? spec.approach_speed : spec.piston_speed));
    RecordRow(c, Stage::kCompaction);
    while (true) {
      c.Step("compaction");
      const double sigma = PistonStress(c);
      if (c.stage_steps % spec.record_every == 0) RecordRow(c, Stage::kCompaction);
      if (sigma >= spec.sigma_z) break;
      above = sigma >= spec.approach_until ? above + 1 : 0;
      if (approaching && above >= spec.approach_confirm) {
        approaching = false;
        c.sim->mutable_state().walls[c.record.piston_wall].velocity = Vec3(0, 0, -spec.piston_speed);
      }
      // (The fast approach can leave the bed above 1 % for a while, relaxing once the piston slows:
      // the progress counts from the last rise through 1 %.)
      if (sigma < 0.01 * spec.sigma_z) loading_from = -1;
      else if (!approaching && loading_from < 0) loading_from = c.stage_steps;
      const double porosity = InDiePorosity(c);
      if (porosity <= 0.0 || c.stage_steps >= spec.max_steps) {
        std::ostringstream m;
        m << "compaction: the target sigma_z = " << Mpa(spec.sigma_z) << " was not reached: "
          << (porosity <= 0.0 ? "the piston has pressed the sample to zero porosity"
                              : "compaction.max_steps = " + std::to_string(spec.max_steps) + " steps are used up")
          << " at sigma_z = " << Mpa(sigma) << " (in-die porosity " << porosity << ")";
        throw ProtocolError(m.str());
      }
      c.Progress("compaction", [&](ProgressInfo& p) {
        p.quantity = "sigma_z " + Mpa(sigma) + (approaching ? " (approach)" : "") + ", porosity " +
                     std::to_string(porosity).substr(0, 5);
        // At the piston speed sigma_z grows about as the travel to the power 1/0.7 once it has
        // reached 1 % of the target: from there the progress is (sigma_z / target)^0.7 (within 0.05
        // of the time fraction on 5,000- and 10,000-particle tablets at 153 MPa and a 300-particle
        // one at 38 MPa; the log scale used before read 0.84 at half the time).
        if (loading_from >= 0) {
          p.fraction = std::clamp(std::pow(std::max(sigma, 0.0) / spec.sigma_z, 0.7), 0.0, 1.0);
          p.fraction_from_step = loading_from;
        }
      });
    }
    if (c.record.compaction.back().step != c.sim->state().step) RecordRow(c, Stage::kCompaction);
    c.record.sigma_z_reached = PistonStress(c);
    c.record.porosity_in_die = InDiePorosity(c);
    c.record.coordination_in_die = ContactsPerParticle(c.sim->state());
    const State& s = c.sim->state();
    const DeepContacts deep = MeasureDeepContacts(s);
    c.record.contacts_in_die = deep.contacts;
    c.record.deep_contacts_in_die = deep.deeper_than_radius;
    c.record.max_overlap_over_radius_in_die = deep.max_overlap_over_radius;
    c.record.porosity_in_die_occupied =
        1.0 - OccupiedFraction(s.particles, Vec3::Zero(), c.record.die_radius, 0.0,
                               s.walls[c.record.piston_wall].point.z(), 0.5 * c.scenario.engine.material.psd.min_m);
    std::ostringstream why;
    why << "sigma_z reached " << Mpa(c.record.sigma_z_reached) << " (target " << Mpa(spec.sigma_z) << "); "
        << deep.deeper_than_radius << " of " << deep.contacts << " contacts deeper than the smaller radius (max "
        << deep.max_overlap_over_radius << " of it)";
    return why.str();
  }
};

// The piston moves back at the unloading speed until the particles exert no force on it.
class Unloading final : public StageRunner {
 public:
  Stage id() const override { return Stage::kUnloading; }
  std::string Run(StageContext& c) override {
    const UnloadingSpec& spec = c.scenario.unloading;
    c.sim->mutable_state().walls[c.record.piston_wall].velocity = Vec3(0, 0, spec.piston_speed);
    const double start = PistonStress(c);
    while (PistonStress(c) > 0.0) {
      c.Step("unloading");
      if (c.stage_steps % c.scenario.compaction.record_every == 0) RecordRow(c, Stage::kUnloading);
      if (c.stage_steps >= spec.max_steps)
        throw ProtocolError("unloading: the piston force is still " + Mpa(PistonStress(c)) + " after unloading.max_steps = " +
                            std::to_string(spec.max_steps) + " steps");
      c.Progress("unloading", [&](ProgressInfo& p) {
        p.quantity = "sigma_z " + Mpa(PistonStress(c));
        p.fraction = start > 0.0 ? 1.0 - PistonStress(c) / start : -1.0;
      });
    }
    RecordRow(c, Stage::kUnloading);
    c.sim->mutable_state().walls[c.record.piston_wall].velocity.setZero();
    c.record.porosity_unloaded = InDiePorosity(c);
    return "the piston force is zero";
  }
};

}  // namespace

std::unique_ptr<StageRunner> MakeFilling() { return std::make_unique<Filling>(); }
std::unique_ptr<StageRunner> MakeCompaction() { return std::make_unique<Compaction>(); }
std::unique_ptr<StageRunner> MakeUnloading() { return std::make_unique<Unloading>(); }

}  // namespace agglofit::protocol::detail
