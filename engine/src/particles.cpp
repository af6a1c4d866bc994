#include "agglofit/engine/particles.h"

namespace agglofit::engine {

void Particles::Add(const Vec3& position, double radius, double density, std::int64_t identifier) {
  const double m = density * 4.0 / 3.0 * kPi * radius * radius * radius;
  place.push_back({position, radius});
  motion.push_back({Vec3::Zero(), 1.0 / m, Vec3::Zero(), 1.0 / (0.4 * m * radius * radius)});
  load.push_back({Vec3::Zero(), Vec3::Zero()});
  mass.push_back(m);
  id.push_back(identifier);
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

namespace {
template <class T>
void PermuteArray(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
  std::vector<T> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[k] = a[order[k]];
  a.swap(out);
}
}  // namespace

void Particles::Permute(const std::vector<std::uint32_t>& order) {
  PermuteArray(place, order);
  PermuteArray(motion, order);
  PermuteArray(load, order);
  PermuteArray(mass, order);
  PermuteArray(id, order);
}

double Particles::TotalMass() const {
  double m = 0.0;
  for (double x : mass) m += x;
  return m;
}

}  // namespace agglofit::engine
