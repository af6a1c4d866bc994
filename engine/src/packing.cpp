#include "agglofit/engine/packing.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "agglofit/engine/observables.h"
#include "agglofit/engine/simulation.h"

namespace agglofit::engine {

std::vector<Vec3> RandomSequentialAddition(const std::vector<double>& radii, const InsertionRegion& region,
                                           Rng& rng) {
  const std::size_t n = radii.size();
  std::vector<std::uint32_t> order(n);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return radii[a] > radii[b]; });
  const double r_max = n ? radii[order[0]] : 0.0;
  const Vec3 len = region.hi - region.lo;
  const double cell = 2.0 * r_max;
  int nc[3];
  for (int a = 0; a < 3; ++a) nc[a] = std::max(1, static_cast<int>(std::floor(len[a] / cell)));
  const Vec3 cl(len.x() / nc[0], len.y() / nc[1], len.z() / nc[2]);
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
  auto key = [&](int x, int y, int z) { return (static_cast<std::int64_t>(z) * nc[1] + y) * nc[0] + x; };
  const Vec3 centre = 0.5 * (region.lo + region.hi);
  const double cyl_r = 0.5 * len.x();
  std::vector<Vec3> pos(n, Vec3::Zero());
  for (std::uint32_t i : order) {
    const double r = radii[i];
    bool placed = false;
    for (int trial = 0; trial < 200000 && !placed; ++trial) {
      Vec3 x;
      for (int a = 0; a < 3; ++a) {
        const double margin = region.periodic[a] ? 0.0 : r;
        x[a] = rng.Uniform(region.lo[a] + margin, region.hi[a] - margin);
      }
      if (region.cylinder && std::hypot(x.x() - centre.x(), x.y() - centre.y()) > cyl_r - r) continue;
      int c[3];
      for (int a = 0; a < 3; ++a) c[a] = std::clamp(static_cast<int>((x[a] - region.lo[a]) / cl[a]), 0, nc[a] - 1);
      bool ok = true;
      for (int dz = -1; dz <= 1 && ok; ++dz)
        for (int dy = -1; dy <= 1 && ok; ++dy)
          for (int dx = -1; dx <= 1 && ok; ++dx) {
            int q[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
            bool skip = false;
            for (int a = 0; a < 3; ++a) {
              if (q[a] < 0 || q[a] >= nc[a]) {
                if (region.periodic[a]) q[a] = (q[a] + nc[a]) % nc[a]; else skip = true;
              }
            }
            if (skip) continue;
            auto it = grid.find(key(q[0], q[1], q[2]));
            if (it == grid.end()) continue;
            for (std::uint32_t j : it->second) {
              Vec3 d = pos[j] - x;
              for (int a = 0; a < 3; ++a)
                if (region.periodic[a]) d[a] -= len[a] * std::round(d[a] / len[a]);
              const double rs = r + radii[j];
              if (d.squaredNorm() < rs * rs) { ok = false; break; }
            }
          }
      if (!ok) continue;
      pos[i] = x;
      grid[key(c[0], c[1], c[2])].push_back(i);
      placed = true;
    }
    if (!placed)
      throw std::runtime_error("random insertion: no free place for a sphere of radius " + std::to_string(r) +
                               " m; the region is too small for the particles");
  }
  return pos;
}

State LoosePeriodicPacking(const Material& material, std::size_t n, double phi, Rng& rng) {
  const std::vector<double> radii = SampleRadii(material.psd, n, rng);
  double solid = 0.0;
  for (double r : radii) solid += 4.0 / 3.0 * kPi * r * r * r;
  const double edge = std::cbrt(solid / phi);
  InsertionRegion region;
  region.hi = Vec3(edge, edge, edge);
  region.periodic = {true, true, true};
  const std::vector<Vec3> pos = RandomSequentialAddition(radii, region, rng);
  State s;
  s.domain.hi = region.hi;
  s.domain.periodic = {true, true, true};
  s.particles.Reserve(n);
  for (std::size_t i = 0; i < n; ++i) s.particles.Add(pos[i], radii[i], material.Density(), static_cast<std::int64_t>(i + 1));
  return s;
}

State BuildDensePacking(const DensePackingSpec& spec, const Material& material) {
  Rng rng(spec.seed);
  State s = LoosePeriodicPacking(material, spec.particles, spec.phi_loose, rng);
  const double l0 = s.domain.hi.x();
  const double lt = l0 * std::cbrt(spec.phi_loose / spec.phi_dense);

  Model m;
  LinearContactLaw law;
  law.mu = 0.0;
  m.particle_contact = law;
  m.wall_contact = law;
  m.gravity = Vec3::Zero();
  m.viscous_drag = spec.drag_kg_s;
  m.allow_dt_above_bound = true;  // the peers' dt, above the two-body bound of the smallest spheres
  Simulation sim(m, std::move(s));
  auto report = [&](const char* stage, int k) {
    if (spec.progress && k % 1000 == 0) spec.progress(stage, k, ContactsPerParticle(sim.state()));
  };
  // Homothetic shrink about the origin (LAMMPS fix deform ... remap x).
  const double factor = std::pow(lt / l0, 1.0 / spec.shrink_steps);
  for (int k = 0; k < spec.shrink_steps; ++k) {
    State& st = sim.mutable_state();
    for (Placement& pl : st.particles.place) pl.x *= factor;
    st.domain.hi *= factor;
    st.domain.lo *= factor;
    const StepStatus status = sim.Step();
    if (!status.ok()) throw std::runtime_error("dense packing: " + status.message);
    report("shrink", k);
  }
  sim.mutable_state().domain.hi = Vec3(lt, lt, lt);
  auto relax = [&](const char* stage) {
    for (int k = 0; k < spec.relax_steps; ++k) {
      const StepStatus status = sim.Step();
      if (!status.ok()) throw std::runtime_error("dense packing: " + status.message);
      report(stage, k);
    }
  };
  relax("relax");
  law.mu = 0.5;
  m.particle_contact = law;
  m.wall_contact = law;
  sim.SetModel(m);
  relax("relax-friction");
  m.viscous_drag = 0.0;
  sim.SetModel(m);
  relax("relax-free");
  State out = std::move(sim).ReleaseState();
  out.time = 0.0;
  out.step = 0;
  return out;
}

}  // namespace agglofit::engine
