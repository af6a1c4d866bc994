#include "agglofit/protocol/tablet_measures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "agglofit/engine/contact_forces.h"
#include "agglofit/engine/observables.h"

namespace agglofit::protocol {

using namespace agglofit::engine;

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

namespace {

// The motion of the particles with member[i] set (all of them when member is empty).
InternalMotion MeasureMotionOf(const Particles& p, const std::vector<std::uint8_t>& member) {
  auto in = [&](std::size_t i) { return member.empty() || member[i] != 0; };
  InternalMotion out;
  double ke = 0.0;
  Vec3 momentum = Vec3::Zero(), first_moment = Vec3::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!in(i)) continue;
    out.mass += p.m(i);
    momentum += p.m(i) * p.v(i);
    first_moment += p.m(i) * p.x(i);
    ke += 0.5 * p.m(i) * p.v(i).squaredNorm() + 0.5 * p.w(i).squaredNorm() / p.inv_I(i);
  }
  if (!(out.mass > 0.0)) return {};
  out.drift = momentum / out.mass;
  out.centre = first_moment / out.mass;
  // Angular momentum about the centre of mass and the inertia tensor of the spheres about it.
  Vec3 L = Vec3::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!in(i)) continue;
    const Vec3 r = p.x(i) - out.centre;
    const double I = 1.0 / p.inv_I(i);
    L += p.m(i) * r.cross(p.v(i) - out.drift) + I * p.w(i);
    J += p.m(i) * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()) + I * Eigen::Matrix3d::Identity();
  }
  out.spin = J.ldlt().solve(L);
  out.kinetic_energy = std::max(0.0, ke - 0.5 * out.mass * out.drift.squaredNorm() - 0.5 * out.spin.dot(L));
  return out;
}

}  // namespace

InternalMotion MeasureInternalMotion(const State& s) { return MeasureMotionOf(s.particles, InContact(s)); }

InternalMotion MeasureRigidMotion(const Particles& p) { return MeasureMotionOf(p, {}); }

void RemoveRigidMotion(Particles& p, const InternalMotion& m) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.v(i) -= m.drift + m.spin.cross(p.x(i) - m.centre);
    p.w(i) -= m.spin;
  }
}

double SolidVolume(const Particles& p) {
  double v = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) v += 4.0 / 3.0 * kPi * p.r(i) * p.r(i) * p.r(i);
  return v;
}

Eigen::Matrix3d AverageStress(const Model& model, const State& state, const Box& box) {
  return AverageStresses(model, state, {box})[0];
}

namespace {

// Sums l f^T of the pair forces whose point lies in each box (Eq. 12 before the division by V).
class StressSums {
 public:
  explicit StressSums(const std::vector<Box>& boxes) : boxes_(boxes), sum_(boxes.size(), Eigen::Matrix3d::Zero()) {
    if (boxes.empty()) return;
    all_ = boxes[0];
    for (const Box& b : boxes) {
      all_.lo = all_.lo.cwiseMin(b.lo);
      all_.hi = all_.hi.cwiseMax(b.hi);
    }
  }
  void Add(const PairForce& c) {
    // Most pairs lie outside every box: one test against their hull first.
    if (boxes_.empty() || !all_.Contains(c.point)) return;
    for (std::size_t b = 0; b < boxes_.size(); ++b)
      if (boxes_[b].Contains(c.point)) sum_[b] += c.branch * c.force_on_j.transpose();
  }
  // Adds another's sums (of the same boxes), box by box.
  void Merge(const StressSums& other) {
    for (std::size_t b = 0; b < sum_.size(); ++b) sum_[b] += other.sum_[b];
  }
  std::vector<Eigen::Matrix3d> Stresses() && {
    for (std::size_t b = 0; b < boxes_.size(); ++b) sum_[b] /= boxes_[b].Volume();
    return std::move(sum_);
  }

 private:
  const std::vector<Box>& boxes_;
  std::vector<Eigen::Matrix3d> sum_;
  Box all_;  // the boxes' hull (half-open like them, so a point in a box is in it)
};

}  // namespace

std::vector<Eigen::Matrix3d> AverageStresses(const Model& model, const State& state, const std::vector<Box>& boxes) {
  std::vector<Eigen::Matrix3d> stresses;
  MeasureContacts(model, state, boxes, stresses);
  return stresses;
}

ContactStatistics MeasureContacts(const Model& model, const State& state, const std::vector<Box>& boxes,
                                  std::vector<Eigen::Matrix3d>& stresses, int team) {
  // One partial sum per chunk of the list (and of the bonds), added up in chunk order.
  struct Partial {
    std::size_t contacts = 0;
    double sum_abs_fn = 0.0;
    StressSums stress;
  };
  const std::size_t chunks = std::max(VisitChunks(state.pairs.size()), VisitChunks(state.bonds.size()));
  std::vector<Partial> parts(chunks, Partial{0, 0.0, StressSums(boxes)});
  VisitContactForcesByChunk(
      model, state,
      [&](std::size_t chunk, const PairForce& c) {
        Partial& part = parts[chunk];
        ++part.contacts;
        part.sum_abs_fn += std::abs(c.fn);
        part.stress.Add(c);
      },
      team);
  StressSums sums(boxes);
  if (!boxes.empty()) {
    for (const Partial& part : parts) sums.Merge(part.stress);
    std::vector<StressSums> bond_parts(chunks, StressSums(boxes));
    VisitBondForcesByChunk(state, [&](std::size_t chunk, const PairForce& c) { bond_parts[chunk].Add(c); }, team);
    for (const StressSums& part : bond_parts) sums.Merge(part);
  }
  ContactStatistics s;
  double sum = 0.0;
  for (const Partial& part : parts) {
    s.contacts += part.contacts;
    sum += part.sum_abs_fn;
  }
  stresses = std::move(sums).Stresses();
  s.mean_abs_fn = s.contacts ? sum / static_cast<double>(s.contacts) : 0.0;
  s.coordination = state.particles.size() ? 2.0 * static_cast<double>(s.contacts) / static_cast<double>(state.particles.size()) : 0.0;
  return s;
}

ContactStatistics MeasureContacts(const Model& model, const State& state, int team) {
  std::vector<Eigen::Matrix3d> none;
  return MeasureContacts(model, state, {}, none, team);
}

BondForceStatistics MeasureBondForces(const Bonds& b) {
  BondForceStatistics out;
  double shear_t = 0.0, shear_c = 0.0, tension = 0.0, compression = 0.0;
  for (std::size_t k = 0; k < b.size(); ++k) {
    if (!b.intact[k]) continue;
    const double fn = b.state[k].fn, ft = b.state[k].ft.norm();
    ++out.intact;
    if (fn < 0.0) {  // compression is positive
      ++out.in_tension;
      tension -= fn;
      shear_t += ft;
    } else {
      ++out.in_compression;
      compression += fn;
      shear_c += ft;
    }
  }
  const auto mean = [](double sum, std::size_t n) { return n ? sum / static_cast<double>(n) : 0.0; };
  out.mean_shear = mean(shear_t + shear_c, out.intact);
  out.mean_shear_in_tension = mean(shear_t, out.in_tension);
  out.mean_shear_in_compression = mean(shear_c, out.in_compression);
  out.mean_tension = mean(tension, out.in_tension);
  out.mean_compression = mean(compression, out.in_compression);
  return out;
}

double BondShearToTensionRatio(const Bonds& b) { return MeasureBondForces(b).ShearToTension(); }

DeepContacts MeasureDeepContacts(const State& s) {
  const Particles& p = s.particles;
  Vec3 shifts[27];
  ImageShifts(s.domain, shifts);
  DeepContacts out;
  for (std::size_t k = 0; k < s.pairs.size(); ++k) {
    const std::uint32_t i = s.pairs.first[k], j = s.pairs.second[k];
    const double delta = p.r(i) + p.r(j) - (p.x(j) + shifts[s.pairs.image[k]] - p.x(i)).norm();
    if (delta <= 0.0) continue;
    ++out.contacts;
    const double ratio = delta / std::min(p.r(i), p.r(j));
    if (ratio > 1.0) ++out.deeper_than_radius;
    out.max_overlap_over_radius = std::max(out.max_overlap_over_radius, ratio);
  }
  return out;
}

double OccupiedFraction(const Particles& p, const Vec3& axis, double radius, double z_lo, double z_hi, double h,
                        std::size_t max_lattice_bytes) {
  // Lattice points (ix + 1/2, iy + 1/2, iz + 1/2) h from the box corner; each sphere marks the points
  // it covers, so the cost is the spheres' volume over h^3, not points x spheres. The lattice is
  // swept in slabs of layers of at most max_lattice_bytes (the whole 2.5 mm die at h = 2.5 um would
  // be 460 MB).
  const Vec3 lo(axis.x() - radius, axis.y() - radius, z_lo);
  const auto nx = static_cast<std::int64_t>(std::ceil(2.0 * radius / h));
  const auto nz = static_cast<std::int64_t>(std::ceil((z_hi - z_lo) / h));
  if (nx <= 0 || nz <= 0) return 0.0;
  const std::int64_t layer = nx * nx;
  const std::int64_t slab = std::max<std::int64_t>(1, static_cast<std::int64_t>(max_lattice_bytes) / layer);
  auto range = [&](double centre, double r, double origin, std::int64_t n, std::int64_t& first, std::int64_t& last) {
    first = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((centre - r - origin) / h - 0.5)));
    last = std::min<std::int64_t>(n - 1, static_cast<std::int64_t>(std::floor((centre + r - origin) / h - 0.5)));
  };
  std::vector<std::uint8_t> solid;
  std::size_t inside = 0, filled = 0;
  for (std::int64_t from = 0; from < nz; from += slab) {
    const std::int64_t to = std::min(nz, from + slab);  // layers [from, to)
    solid.assign(static_cast<std::size_t>(layer * (to - from)), 0);
    auto index = [&](std::int64_t a, std::int64_t b, std::int64_t c) {
      return static_cast<std::size_t>(((c - from) * nx + b) * nx + a);
    };
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec3 x = p.x(i);
      const double r = p.r(i), r2 = r * r;
      std::int64_t a0, a1, b0, b1, c0, c1;
      range(x.z(), r, lo.z(), nz, c0, c1);
      c0 = std::max(c0, from);
      c1 = std::min(c1, to - 1);
      if (c0 > c1) continue;
      range(x.x(), r, lo.x(), nx, a0, a1);
      range(x.y(), r, lo.y(), nx, b0, b1);
      for (std::int64_t c = c0; c <= c1; ++c) {
        const double dz = lo.z() + (c + 0.5) * h - x.z();
        for (std::int64_t b = b0; b <= b1; ++b) {
          const double dy = lo.y() + (b + 0.5) * h - x.y();
          const double rest = r2 - dz * dz - dy * dy;
          if (rest < 0.0) continue;
          for (std::int64_t a = a0; a <= a1; ++a) {
            const double dx = lo.x() + (a + 0.5) * h - x.x();
            if (dx * dx <= rest) solid[index(a, b, c)] = 1;
          }
        }
      }
    }
    for (std::int64_t c = from; c < to; ++c) {
      const double z = lo.z() + (c + 0.5) * h;
      if (z > z_hi) continue;
      for (std::int64_t b = 0; b < nx; ++b)
        for (std::int64_t a = 0; a < nx; ++a) {
          const double dx = lo.x() + (a + 0.5) * h - axis.x(), dy = lo.y() + (b + 0.5) * h - axis.y();
          if (dx * dx + dy * dy > radius * radius) continue;
          ++inside;
          filled += solid[index(a, b, c)];
        }
    }
  }
  return inside ? static_cast<double>(filled) / static_cast<double>(inside) : 0.0;
}

InteriorCoordination MeasureInteriorBondCoordination(const State& s, const TabletGeometry& g, double depth) {
  const Particles& p = s.particles;
  std::vector<std::uint8_t> interior(p.size(), 0);
  InteriorCoordination out;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Vec3 x = p.x(i);
    const double from_side = g.radius - std::hypot(x.x() - g.centre.x(), x.y() - g.centre.y());
    const double from_faces = std::min(x.z() - g.z_min, g.z_max - x.z());
    interior[i] = std::min(from_side, from_faces) > depth;
    out.particles += interior[i];
  }
  if (out.particles == 0) return out;
  std::size_t ends = 0;  // bond ends on interior particles
  for (std::size_t k = 0; k < s.bonds.size(); ++k) {
    if (!s.bonds.intact[k]) continue;
    ends += interior[s.bonds.first[k]] + interior[s.bonds.second[k]];
  }
  out.bond_coordination = static_cast<double>(ends) / static_cast<double>(out.particles);
  return out;
}

}  // namespace agglofit::protocol
