// Bond formation (SPEC "Parallel bonds"): a bond between every overlapping pair, once; with a contact
// radius factor above 1 also between pairs a small gap apart (EDEM's contact radius).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "agglofit/engine/simulation.h"

namespace agglofit::engine {

namespace {

// The bond radius of the mean-overlap and fixed rules (one for all bonds); 0 for the local rule.
double CommonRadius(const BondModel& m, double r_mean, double mean_overlap) {
  switch (m.radius_rule) {
    case BondRadiusRule::kMeanOverlap: return std::sqrt(r_mean * mean_overlap);  // Eq. 13
    case BondRadiusRule::kFixed: return m.fixed_radius;
    case BondRadiusRule::kLocal: return 0.0;
  }
  return 0.0;
}

}  // namespace

BondFormation Simulation::FormBonds() {
  Bonds& b = state_.bonds;
  if (b.formed) throw std::logic_error("bonds are formed once; this sample already has bonds");
  if (!state_.forces_valid) EvaluateForces();
  const Particles& p = state_.particles;
  const BondModel& m = model_.bond;
  const double factor = m.contact_radius_factor;
  // The Verlet list holds every touching pair; pairs a gap apart need a list whose cutoff reaches the
  // largest gap that bonds, (factor - 1) (ri + rj) for the two largest spheres.
  PairList wider;
  if (factor > 1.0) {
    double r_max = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) r_max = std::max(r_max, p.r(i));
    wider = BuildPairList(p, state_.domain, std::max((factor - 1.0) * 2.0 * r_max, 1e-12 * r_max));
  }
  const PairList& list = factor > 1.0 ? wider : state_.pairs;
  Vec3 shifts[27];
  ImageShifts(state_.domain, shifts);
  // Pair k bonds when its centre distance d is within the contact radius.
  auto bonds_at = [&](std::size_t k, double& d) {
    const std::uint32_t i = list.first[k], j = list.second[k];
    d = (p.x(j) + shifts[list.image[k]] - p.x(i)).norm();
    const double rs = p.r(i) + p.r(j);
    return factor > 1.0 ? d < factor * rs : d < rs;
  };
  // Counted first: the bond arrays are the bonded stage's largest, and growing them would leave
  // up to half of each unused.
  std::size_t count = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    double d;
    count += bonds_at(k, d) ? 1 : 0;
  }
  b.first.reserve(count);
  b.second.reserve(count);
  b.image.reserve(count);
  std::vector<double> overlap;  // of each bonded pair, 0 across a gap [m]
  overlap.reserve(count);
  for (std::size_t k = 0; k < list.size(); ++k) {
    double d;
    if (!bonds_at(k, d)) continue;
    const std::uint32_t i = list.first[k], j = list.second[k];
    const double rs = p.r(i) + p.r(j);
    b.first.push_back(i);
    b.second.push_back(j);
    b.image.push_back(list.image[k]);
    overlap.push_back(std::max(rs - d, 0.0));
  }
  BondFormation out;
  out.bonds = b.first.size();
  out.mean_overlap = out.bonds ? std::accumulate(overlap.begin(), overlap.end(), 0.0) / out.bonds : 0.0;
  const double r_mean = p.size() ? std::accumulate(p.place.begin(), p.place.end(), 0.0, [](double s, const Placement& q) { return s + q.r; }) / p.size() : 0.0;
  if (m.radius_rule == BondRadiusRule::kMeanOverlap && out.bonds > 0 && !(out.mean_overlap > 0.0))
    throw std::invalid_argument("bond formation: none of the " + std::to_string(out.bonds) +
                                " pairs within the contact radius overlaps, so the mean-overlap rule (Eq. 13) gives "
                                "the bonds no area; use the fixed radius rule or a smaller contact_radius_factor");
  out.radius = CommonRadius(m, r_mean, out.mean_overlap);
  b.state.resize(out.bonds);
  for (std::size_t k = 0; k < out.bonds; ++k) {
    const double ri = p.r(b.first[k]), rj = p.r(b.second[k]);
    ParallelBondState& s = b.state[k];
    s.rb = m.radius_rule == BondRadiusRule::kLocal ? std::sqrt(ri * rj / (ri + rj) * overlap[k]) : out.radius;
    s.kn_b = m.E_b / (ri + rj);  // Eq. 10
    s.kt_b = m.shear_ratio * s.kn_b;
    s.sigma_c = m.sigma_c;
    s.tau_c = m.tau_c;
    if (!m.hooks.empty()) {
      const std::int64_t id_i = p.id[b.first[k]], id_j = p.id[b.second[k]];
      const BondSite site{id_i, id_j, ri, rj, overlap[k], MixSeed(m.seed, id_i, id_j), out.mean_overlap, r_mean};
      for (const auto& hook : m.hooks) hook->OnCreate(site, s);
    }
  }
  b.intact.assign(out.bonds, 1);
  b.formed = true;
  b.Reindex(p.size());
  return out;
}

}  // namespace agglofit::engine
