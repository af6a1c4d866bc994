#include "agglofit/engine/contact_forces.h"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "detail/bond_loads.h"
#include "detail/contact_batch.h"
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

// The touching pairs among candidates [begin, end) of the list, in order.
void VisitContactRange(const Model& model, const State& s, std::uint32_t begin, std::uint32_t end,
                       const std::function<void(const PairForce&)>& visit) {
  const Particles& p = s.particles;
  const PairList& list = s.pairs;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  // A contact's force and normal, as the force loop gives them; its contact point mid-overlap.
  const auto visit_one = [&](const detail::Candidate& c, const Vec3& n, double delta, const Vec3& force_on_j) {
    visit({c.i, c.j, c.d, Wrapped(s.domain, p.x(c.i) + (c.ri - 0.5 * delta) * n), force_on_j, force_on_j.dot(n)});
  };
  std::visit(
      [&](const auto& law) {
        std::uint32_t k = begin;
#if AGGLOFIT_LANES
        // Eight candidates at a time, the touching ones evaluated eight at a time (contact_batch.h),
        // each visited in the list's order with the bits of one at a time.
        detail::ContactBatch batch;
        const auto visit_lanes = [&] {
          const int n = std::min(batch.count, kLanes);
          const detail::LaneEvaluation e = detail::EvaluateLanes(law, p, list, batch, model.dt);
          for (int l = 0; l < n; ++l) {
            detail::Candidate c{batch.k[l], batch.i[l], batch.j[l], Vec3(batch.d[0][l], batch.d[1][l], batch.d[2][l]),
                                batch.ri[l], batch.rj[l], batch.dist2[l], true};
            visit_one(c, Vec3(e.g.n.x[l], e.g.n.y[l], e.g.n.z[l]), e.g.delta[l],
                      Vec3(e.c.force_on_j.x[l], e.c.force_on_j.y[l], e.c.force_on_j.z[l]));
          }
        };
        alignas(32) std::uint32_t run[kLanes];
        for (; k + kLanes <= end; k += kLanes) {
          for (int l = 0; l < kLanes; ++l) run[l] = k + static_cast<std::uint32_t>(l);
          batch.AddEight(run, list, p, shifts);
          batch.ForgetSeparated();
          if (batch.Ready()) {
            visit_lanes();
            batch.DropEvaluated();
          }
        }
        for (; k < end; ++k) {
          batch.Add(detail::CandidateOf(list, p, shifts, k));
          batch.ForgetSeparated();
          if (batch.Ready()) {
            visit_lanes();
            batch.DropEvaluated();
          }
        }
        if (batch.count > 0) visit_lanes();
#else
        for (; k < end; ++k) {
          const detail::Candidate c = detail::CandidateOf(list, p, shifts, k);
          if (!c.touching) continue;
          const ContactGeometry g = detail::PairGeometry(p, c.i, c.j, c.d, std::sqrt(c.dist2), model.dt);
          ContactHistory h = list.history[k];
          visit_one(c, g.n, g.delta, law.Evaluate(g, h).force_on_j);
        }
#endif
      },
      model.particle_contact);
}

// The intact bonds among [begin, end), in order.
void VisitBondRange(const State& s, std::size_t begin, std::size_t end, const std::function<void(const PairForce&)>& visit) {
  const Particles& p = s.particles;
  const Bonds& b = s.bonds;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  for (std::size_t k = begin; k < end; ++k) {
    if (!b.intact[k]) continue;
    const std::uint32_t i = b.first[k], j = b.second[k];
    const Vec3 d = p.x(j) + shifts[b.image[k]] - p.x(i);
    Vec3 force, torque;
    detail::BondLoadsOnJ(p, b, k, shifts, force, torque);
    visit({i, j, d, Wrapped(s.domain, p.x(i) + 0.5 * d), force, force.dot(d.normalized())});
  }
}

// Chunks of `items` side by side: each runs range(chunk, begin, end).
void ForEachChunk(std::size_t items, int team, const std::function<void(std::size_t, std::size_t, std::size_t)>& range) {
  const auto chunks = static_cast<std::int64_t>(VisitChunks(items));
  if (team <= 0) team = omp_get_max_threads();
#pragma omp parallel for num_threads(std::max(1, std::min<int>(team, static_cast<int>(chunks)))) schedule(static)
  for (std::int64_t c = 0; c < chunks; ++c) {
    const auto chunk = static_cast<std::size_t>(c);
    range(chunk, chunk * kVisitChunk, std::min(items, (chunk + 1) * kVisitChunk));
  }
}

}  // namespace

void VisitContactForces(const Model& model, const State& s, const std::function<void(const PairForce&)>& visit) {
  VisitContactRange(model, s, 0, static_cast<std::uint32_t>(s.pairs.size()), visit);
}

void VisitBondForces(const State& s, const std::function<void(const PairForce&)>& visit) {
  VisitBondRange(s, 0, s.bonds.size(), visit);
}

std::size_t VisitChunks(std::size_t items) { return (items + kVisitChunk - 1) / kVisitChunk; }

void VisitContactForcesByChunk(const Model& model, const State& s,
                               const std::function<void(std::size_t, const PairForce&)>& visit, int team) {
  ForEachChunk(s.pairs.size(), team, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    VisitContactRange(model, s, static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(end),
                      [&](const PairForce& c) { visit(chunk, c); });
  });
}

void VisitBondForcesByChunk(const State& s, const std::function<void(std::size_t, const PairForce&)>& visit, int team) {
  ForEachChunk(s.bonds.size(), team, [&](std::size_t chunk, std::size_t begin, std::size_t end) {
    VisitBondRange(s, begin, end, [&](const PairForce& c) { visit(chunk, c); });
  });
}

}  // namespace agglofit::engine
