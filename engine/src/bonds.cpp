#include "agglofit/engine/bonds.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "agglofit/engine/simulation.h"

namespace agglofit::engine {

std::size_t Bonds::CountIntact() const {
  return static_cast<std::size_t>(std::count(intact.begin(), intact.end(), std::uint8_t{1}));
}

void Bonds::Reindex(std::size_t n_particles) {
  index.Build(n_particles, first, second);
  force_on_j.assign(size(), Vec3::Zero());
  torque_j.assign(size(), Vec3::Zero());
  broke_now.assign(size(), 0);
}

void Bonds::Remap(const std::vector<std::uint32_t>& new_index_of_old, std::size_t n_particles) {
  struct Entry {
    std::uint32_t i, j;
    std::uint8_t image, intact;
    ParallelBondState s;
  };
  std::vector<Entry> e(size());
  for (std::size_t k = 0; k < size(); ++k) {
    Entry x{new_index_of_old[first[k]], new_index_of_old[second[k]], image[k], intact[k], state[k]};
    if (x.i > x.j) {
      // Seen from the other particle: same normal force and twist, opposite shear force and bending.
      std::swap(x.i, x.j);
      x.image = MirrorImage(x.image);
      x.s.ft = -x.s.ft;
      x.s.mt = -x.s.mt;
    }
    e[k] = x;
  }
  std::sort(e.begin(), e.end(), [](const Entry& a, const Entry& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  for (std::size_t k = 0; k < e.size(); ++k) {
    first[k] = e[k].i;
    second[k] = e[k].j;
    image[k] = e[k].image;
    intact[k] = e[k].intact;
    state[k] = e[k].s;
  }
  Reindex(n_particles);
}

BondFormation Simulation::FormBonds() {
  Bonds& b = state_.bonds;
  if (b.formed) throw std::logic_error("bonds are formed once; this sample already has bonds");
  if (!state_.forces_valid) EvaluateForces();
  const Particles& p = state_.particles;
  const PairList& list = state_.pairs;
  Vec3 shifts[27];
  ImageShifts(state_.domain, shifts);
  std::vector<double> overlap;
  for (std::size_t k = 0; k < list.size(); ++k) {
    const std::uint32_t i = list.first[k], j = list.second[k];
    const double delta = p.r(i) + p.r(j) - (p.x(j) + shifts[list.image[k]] - p.x(i)).norm();
    if (delta <= 0.0) continue;
    b.first.push_back(i);
    b.second.push_back(j);
    b.image.push_back(list.image[k]);
    overlap.push_back(delta);
  }
  BondFormation out;
  out.bonds = b.first.size();
  out.mean_overlap = out.bonds ? std::accumulate(overlap.begin(), overlap.end(), 0.0) / out.bonds : 0.0;
  const double r_mean = p.size() ? std::accumulate(p.place.begin(), p.place.end(), 0.0, [](double s, const Placement& q) { return s + q.r; }) / p.size() : 0.0;
  const BondModel& m = model_.bond;
  switch (m.radius_rule) {
    case BondRadiusRule::kMeanOverlap: out.radius = std::sqrt(r_mean * out.mean_overlap); break;
    case BondRadiusRule::kFixed: out.radius = m.fixed_radius; break;
    case BondRadiusRule::kLocal: out.radius = 0.0; break;
  }
  b.state.resize(out.bonds);
  for (std::size_t k = 0; k < out.bonds; ++k) {
    const double ri = p.r(b.first[k]), rj = p.r(b.second[k]);
    ParallelBondState& s = b.state[k];
    s.rb = m.radius_rule == BondRadiusRule::kLocal ? std::sqrt(ri * rj / (ri + rj) * overlap[k]) : out.radius;
    s.kn_b = m.E_b / (ri + rj);
    s.kt_b = m.shear_ratio * s.kn_b;
  }
  b.intact.assign(out.bonds, 1);
  b.formed = true;
  b.Reindex(p.size());
  model_.particle_contact = WithoutAdhesion(model_.particle_contact);
  CheckModel();
  return out;
}

}  // namespace agglofit::engine
