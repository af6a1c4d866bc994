// `agglofit demo`: the engine end to end on a small die: random filling, compaction by a piston to a
// target axial stress, unloading, bond formation; writes the compaction curve and VTK snapshots.
// The piston is faster than the paper's 1e-3 m/s so that the demonstration takes seconds.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "agglofit/engine/model_config.h"
#include "agglofit/engine/observables.h"
#include "agglofit/engine/packing.h"
#include "agglofit/engine/simulation.h"
#include "agglofit/engine/vtk_writer.h"
#include "commands.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;

struct DemoOptions {
  std::size_t particles = 2000;
  double sigma_z_MPa = 38.0;
  double piston_speed = 0.01;
  std::string out = "out/demo";
  std::string config;  // engine JSON (model_config.h); empty: Table 1 / SPEC defaults
  std::uint64_t seed = 1;
};

void RunDemo(const DemoOptions& o) {
  std::filesystem::create_directories(o.out);
  const EngineConfig cfg =
      o.config.empty() ? ParseEngineConfig(nlohmann::json::object()) : ParseEngineConfig(ReadJsonFile(o.config), o.config + ": $");
  Rng rng(o.seed);
  const std::vector<double> radii = SampleRadii(cfg.material.psd, o.particles, rng);
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * kPi * r * r * r;
  // Die diameter scaled from the paper's 2.5 mm for 120,000 particles (SPEC "Particles").
  const double die_r = 1.25e-3 * std::cbrt(static_cast<double>(o.particles) / 120000.0);
  const double area = kPi * die_r * die_r;
  const double fill_h = solid / 0.30 / area;
  InsertionRegion region;
  region.lo = Vec3(-die_r, -die_r, 0.0);
  region.hi = Vec3(die_r, die_r, fill_h);
  region.cylinder = true;
  const std::vector<Vec3> pos = RandomSequentialAddition(radii, region, rng);
  State s;
  for (std::size_t i = 0; i < radii.size(); ++i) s.particles.Add(pos[i], radii[i], cfg.material.Density(), static_cast<std::int64_t>(i));
  Simulation sim(cfg.model, std::move(s));
  sim.AddWall(Wall::Cylinder("die", Vec3::Zero(), Vec3::UnitZ(), die_r));
  sim.AddWall(Wall::Plane("floor", Vec3::Zero(), Vec3::UnitZ()));
  const std::size_t piston = sim.AddWall(Wall::Plane("piston", Vec3(0, 0, fill_h), -Vec3::UnitZ()));
  std::printf("demo: %zu particles in a die of diameter %.3f mm, filled to %.3f mm (solid fraction 0.30)\n",
              o.particles, 2e3 * die_r, 1e3 * fill_h);

  std::ofstream curve(o.out + "/compaction.csv");
  curve << "time_s,piston_z_m,sigma_z_MPa,porosity,contacts_per_particle\n";
  const auto t0 = std::chrono::steady_clock::now();
  auto sigma_z = [&] { return sim.state().walls[piston].force.z() / area; };  // force on the piston, +z
  auto porosity = [&] { return 1.0 - solid / (area * sim.state().walls[piston].point.z()); };
  auto stage = [&](const char* name, double velocity, auto done) {
    sim.mutable_state().walls[piston].velocity = Vec3(0, 0, velocity);
    for (std::int64_t k = 0;; ++k) {
      const StepStatus st = sim.Step();
      if (!st.ok()) throw std::runtime_error(std::string(name) + ": " + st.message);
      if (k % 500 == 0) {
        curve << sim.state().time << ',' << sim.state().walls[piston].point.z() << ',' << sigma_z() / 1e6 << ','
              << porosity() << ',' << ContactsPerParticle(sim.state()) << '\n';
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "\r%-11s step %8lld  sigma_z %7.2f MPa  porosity %.3f  %.2e particle-steps/s", name,
                     static_cast<long long>(sim.state().step), sigma_z() / 1e6, porosity(),
                     sim.state().step * static_cast<double>(o.particles) / secs);
      }
      if (done()) break;
      if (sim.state().walls[piston].point.z() <= 0.0) throw std::runtime_error(std::string(name) + ": piston reached the floor");
    }
    std::fprintf(stderr, "\n");
  };
  stage("compaction", -o.piston_speed, [&] { return sigma_z() >= o.sigma_z_MPa * 1e6; });
  const double porosity_at_target = porosity();
  WriteVtkSnapshot(o.out + "/compacted", sim.state());
  stage("unloading", o.piston_speed, [&] { return sigma_z() <= 0.0; });
  const BondFormation bonds = sim.FormBonds();
  WriteVtkSnapshot(o.out + "/bonded", sim.state());
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("compacted to sigma_z = %.1f MPa: in-die porosity %.3f\n", o.sigma_z_MPa, porosity_at_target);
  std::printf("after unloading: %zu bonds, bond coordination number %.2f, rb %.2f um, mean overlap %.3f um\n",
              bonds.bonds, 2.0 * bonds.bonds / o.particles, bonds.radius * 1e6, bonds.mean_overlap * 1e6);
  std::printf("%lld steps in %.1f s; outputs: %s/compaction.csv, %s/{compacted,bonded}_{particles,bonds}.vtp\n",
              static_cast<long long>(sim.state().step), secs, o.out.c_str(), o.out.c_str());
}

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto o = std::make_shared<DemoOptions>();
  CLI::App* cmd = app.add_subcommand("demo", "compact a small sample in a die, form bonds, write curves and VTK");
  cmd->add_option("--particles", o->particles, "number of particles")->check(CLI::Range(100, 1000000));
  cmd->add_option("--sigma-z", o->sigma_z_MPa, "target axial stress [MPa]")->check(CLI::PositiveNumber);
  cmd->add_option("--piston-speed", o->piston_speed, "piston speed [m/s]")->check(CLI::PositiveNumber);
  cmd->add_option("--seed", o->seed, "seed of the filling");
  cmd->add_option("--out", o->out, "output folder");
  cmd->add_option("--config", o->config, "engine configuration (JSON); defaults: Table 1 and SPEC.md")
      ->check(CLI::ExistingFile);
  cmd->callback([o] { RunDemo(*o); });
}

}  // namespace agglofit::app
