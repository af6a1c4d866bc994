#include "agglofit/engine/particles.h"
#include "detail/gather_in_place.h"

namespace agglofit::engine {

void Particles::Add(const Vec3& position, double radius, double density, std::int64_t identifier) {
  const double m = density * 4.0 / 3.0 * kPi * radius * radius * radius;
  place.push_back({position, radius});
  motion.push_back({Vec3::Zero(), 1.0 / m, Vec3::Zero(), 1.0 / (0.4 * m * radius * radius)});
  load.push_back({Vec3::Zero(), Vec3::Zero()});
  mass.push_back(m);
  id.push_back(identifier);
}

void Particles::Reserve(std::size_t n) {
  place.reserve(n);
  motion.reserve(n);
  load.reserve(n);
  mass.reserve(n);
  id.reserve(n);
}

std::vector<Vec3> Particles::Positions() const {
  std::vector<Vec3> out(size());
  for (std::size_t i = 0; i < size(); ++i) out[i] = place[i].x;
  return out;
}

std::vector<double> Particles::Radii() const {
  std::vector<double> out(size());
  for (std::size_t i = 0; i < size(); ++i) out[i] = place[i].r;
  return out;
}

void Particles::Permute(const std::vector<std::uint32_t>& order) {
  // A re-ordering is applied in place, so that no array is ever held twice (the motion records
  // alone are 64 bytes a particle).
  detail::Reorder(order, place, motion, load, mass, id);
}

double Particles::TotalMass() const {
  double m = 0.0;
  for (double x : mass) m += x;
  return m;
}

}  // namespace agglofit::engine
