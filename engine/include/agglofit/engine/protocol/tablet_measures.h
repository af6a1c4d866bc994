#pragma once
// What the paper measures on a tablet (SPEC "What is measured"): its size after relaxation, the
// Eq. 12 stress in a representative volume, mean contact force, coordination numbers.
#include <cmath>
#include <vector>

#include "agglofit/engine/model.h"
#include "agglofit/engine/state.h"

namespace agglofit::engine {

struct TabletGeometry {
  Vec3 centre = Vec3::Zero();  // mean particle position [m]
  double radius = 0.0;         // largest distance of a sphere's surface from the axis through centre (z) [m]
  double thickness = 0.0;      // extent of the spheres along z [m]
  double y_min = 0.0, y_max = 0.0;  // extent of the spheres along y [m] (where the platens go)
  double z_min = 0.0, z_max = 0.0;  // ... and along z [m]
  std::size_t detached = 0;         // particles touching no other (left out of the measures)
};

// The caliper measures of a tablet whose axis is z, over the particles that touch another one (a
// particle knocked off the surface and flying away is not part of the tablet).
TabletGeometry MeasureTablet(const State& s);
// 1 for each particle touching another one.
std::vector<std::uint8_t> InContact(const State& s);
// How many other particles each particle touches.
std::vector<std::uint32_t> ContactCounts(const State& s);
// The tablet's internal motion: the particles that touch another one, relative to their centre of
// mass (translation and spin), without particles flying off it.
struct InternalMotion {
  double kinetic_energy = 0.0;  // [J]
  double mass = 0.0;            // of the particles in contact [kg]
  Vec3 drift = Vec3::Zero();    // their centre-of-mass velocity [m/s]
  double RmsSpeed() const { return mass > 0.0 ? std::sqrt(2.0 * kinetic_energy / mass) : 0.0; }
};
InternalMotion MeasureInternalMotion(const State& s);
// Sum of the sphere volumes [m^3] (overlaps counted twice, as a mass / solid density would).
double SolidVolume(const Particles& p);

// An axis-aligned box.
struct Box {
  Vec3 lo, hi;
  // Half-open [lo, hi), so that boxes side by side count each point once.
  bool Contains(const Vec3& x) const {
    return (x.array() >= lo.array()).all() && (x.array() < hi.array()).all();
  }
  double Volume() const { return (hi - lo).prod(); }
};

// Eq. 12 (Christoffersen et al.): sigma_ij = (1/V) sum over contacts and bonds whose contact point
// (bond centre) lies in the box of l_i f_j, with l = x_j - x_i and f the force on j. Compression
// is positive, as for the contact forces.
Eigen::Matrix3d AverageStress(const Model& model, const State& state, const Box& box);

struct ContactStatistics {
  std::size_t contacts = 0;       // touching particle pairs
  double mean_abs_fn = 0.0;       // mean |f_n| over them [N]
  double coordination = 0.0;      // CN = 2 contacts / particles
};
ContactStatistics MeasureContacts(const Model& model, const State& state);

// Mean |F_t| over mean |F_n| of the intact bonds (0 without bonds): how much of the bond load is shear.
double BondShearToNormalRatio(const Bonds& bonds);

}  // namespace agglofit::engine
