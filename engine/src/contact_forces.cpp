#include "agglofit/engine/contact_forces.h"

#include <cmath>

#include "detail/bond_loads.h"
#include "detail/pair_geometry.h"

namespace agglofit::engine {

namespace {

// A contact point across a periodic boundary lies outside the box by less than a radius: wrap it.
Vec3 Wrapped(const Domain& d, Vec3 x) {
  for (int a = 0; a < 3; ++a) {
    if (!d.periodic[a]) continue;
    const double len = d.hi[a] - d.lo[a];
    if (x[a] < d.lo[a]) x[a] += len;
    else if (x[a] >= d.hi[a]) x[a] -= len;
  }
  return x;
}

}  // namespace

void VisitContactForces(const Model& model, const State& s, const std::function<void(const PairForce&)>& visit) {
  const Particles& p = s.particles;
  const PairList& list = s.pairs;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  std::visit(
      [&](const auto& law) {
        for (std::size_t k = 0; k < list.size(); ++k) {
          const std::uint32_t i = list.first[k], j = list.second[k];
          const Vec3 d = p.x(j) + shifts[list.image[k]] - p.x(i);
          const double dist = d.norm();
          if (dist >= p.r(i) + p.r(j)) continue;
          const ContactGeometry g = detail::PairGeometry(p, i, j, d, dist, model.dt);
          ContactHistory h = list.history[k];
          const ContactResult c = law.Evaluate(g, h);
          visit({i, j, d, Wrapped(s.domain, p.x(i) + (p.r(i) - 0.5 * g.delta) * g.n), c.force_on_j, c.force_on_j.dot(g.n)});
        }
      },
      model.particle_contact);
}

void VisitBondForces(const State& s, const std::function<void(const PairForce&)>& visit) {
  const Particles& p = s.particles;
  const Bonds& b = s.bonds;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (!b.intact[k]) continue;
    const std::uint32_t i = b.first[k], j = b.second[k];
    const Vec3 d = p.x(j) + shifts[b.image[k]] - p.x(i);
    Vec3 force, torque;
    detail::BondLoadsOnJ(p, b, k, shifts, force, torque);
    visit({i, j, d, Wrapped(s.domain, p.x(i) + 0.5 * d), force, force.dot(d.normalized())});
  }
}

}  // namespace agglofit::engine
