#include "agglofit/engine/protocol/tablet_measures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "agglofit/engine/contact_forces.h"
#include "agglofit/engine/observables.h"

namespace agglofit::engine {

std::vector<std::uint32_t> ContactCounts(const State& s) {
  const Particles& p = s.particles;
  std::vector<std::uint32_t> count(p.size(), 0);
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    const double rs = p.r(i) + p.r(j);
    if ((p.x(j) + shifts[s.pairs.image[k]] - p.x(i)).squaredNorm() < rs * rs) {
      ++count[i];
      ++count[j];
    }
  }
  return count;
}

std::vector<std::uint8_t> InContact(const State& s) {
  const std::vector<std::uint32_t> count = ContactCounts(s);
  std::vector<std::uint8_t> touching(count.size());
  for (std::size_t i = 0; i < count.size(); ++i) touching[i] = count[i] > 0;
  return touching;
}

TabletGeometry MeasureTablet(const State& s) {
  const Particles& p = s.particles;
  TabletGeometry g;
  const std::vector<std::uint8_t> touching = InContact(s);
  std::size_t members = 0;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (touching[i]) {
      g.centre += p.x(i);
      ++members;
    }
  g.detached = p.size() - members;
  if (members == 0) return g;
  g.centre /= static_cast<double>(members);
  double z_lo = std::numeric_limits<double>::max(), z_hi = -z_lo;
  g.y_min = z_lo;
  g.y_max = z_hi;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!touching[i]) continue;
    const Vec3 x = p.x(i);
    const double r = p.r(i);
    g.radius = std::max(g.radius, std::hypot(x.x() - g.centre.x(), x.y() - g.centre.y()) + r);
    z_lo = std::min(z_lo, x.z() - r);
    z_hi = std::max(z_hi, x.z() + r);
    g.y_min = std::min(g.y_min, x.y() - r);
    g.y_max = std::max(g.y_max, x.y() + r);
  }
  g.thickness = z_hi - z_lo;
  g.z_min = z_lo;
  g.z_max = z_hi;
  return g;
}

InternalMotion MeasureInternalMotion(const State& s) {
  const Particles& p = s.particles;
  const std::vector<std::uint8_t> member = InContact(s);
  double m = 0.0, ke = 0.0;
  Vec3 momentum = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!member[i]) continue;
    m += p.m(i);
    momentum += p.m(i) * p.v(i);
    ke += 0.5 * p.m(i) * p.v(i).squaredNorm() + 0.5 * p.w(i).squaredNorm() / p.inv_I(i);
  }
  if (!(m > 0.0)) return {};
  return {ke - 0.5 * momentum.squaredNorm() / m, m, momentum / m};
}

double SolidVolume(const Particles& p) {
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) v += 4.0 / 3.0 * kPi * p.r(i) * p.r(i) * p.r(i);
  return v;
}

Eigen::Matrix3d AverageStress(const Model& model, const State& state, const Box& box) {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  auto add = [&](const PairForce& c) {
    if (box.Contains(c.point)) sum += c.branch * c.force_on_j.transpose();
  };
  VisitContactForces(model, state, add);
  VisitBondForces(state, add);
  return sum / box.Volume();
}

ContactStatistics MeasureContacts(const Model& model, const State& state) {
  ContactStatistics s;
  double sum = 0.0;
  VisitContactForces(model, state, [&](const PairForce& c) {
    ++s.contacts;
    sum += std::abs(c.fn);
  });
  if (s.contacts) s.mean_abs_fn = sum / static_cast<double>(s.contacts);
  if (state.particles.size()) s.coordination = 2.0 * static_cast<double>(s.contacts) / static_cast<double>(state.particles.size());
  return s;
}

double BondShearToNormalRatio(const Bonds& b) {
  double fn = 0.0, ft = 0.0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (!b.intact[k]) continue;
    fn += std::abs(b.state[k].fn);
    ft += b.state[k].ft.norm();
  }
  return fn > 0.0 ? ft / fn : 0.0;
}

}  // namespace agglofit::engine
