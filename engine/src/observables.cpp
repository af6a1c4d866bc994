#include "agglofit/engine/observables.h"

#include <vector>

#include "agglofit/engine/simulation.h"

namespace agglofit::engine {

std::uint64_t Fnv1a(const void* data, std::size_t bytes, std::uint64_t h) {
  const auto* c = static_cast<const unsigned char*>(data);
  for (std::size_t k = 0; k < bytes; ++k) {
    h ^= c[k];
    h *= 1099511628211ull;
  }
  return h;
}

KineticEnergy ComputeKineticEnergy(const Particles& p) {
  std::vector<double> et(p.size()), er(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    et[i] = 0.5 * p.m(i) * p.v(i).squaredNorm();
    er[i] = 0.5 * p.w(i).squaredNorm() / p.inv_I(i);
  }
  return {OrderedSum(et), OrderedSum(er)};
}

Vec3 TotalMomentum(const Particles& p) {
  std::vector<Vec3> q(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) q[i] = p.m(i) * p.v(i);
  return OrderedSum(q);
}

std::size_t CountTouchingPairs(const State& s) {
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  const Particles& p = s.particles;
  std::size_t c = 0;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    const double rs = p.r(i) + p.r(j);
    if ((p.x(j) + shifts[s.pairs.image[k]] - p.x(i)).squaredNorm() < rs * rs) ++c;
  }
  return c;
}

double ContactsPerParticle(const State& s) {
  return s.particles.size() ? 2.0 * static_cast<double>(CountTouchingPairs(s)) / s.particles.size() : 0.0;
}

std::uint64_t TrajectoryHash(const Particles& p) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < p.size(); ++i) {
    h = Fnv1a(p.x(i).data(), sizeof(Vec3), h);
    h = Fnv1a(p.v(i).data(), sizeof(Vec3), h);
    h = Fnv1a(p.w(i).data(), sizeof(Vec3), h);
  }
  return h;
}

}  // namespace agglofit::engine
