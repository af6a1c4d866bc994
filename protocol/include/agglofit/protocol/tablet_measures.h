#pragma once
// What the paper measures on a tablet (SPEC "What is measured"): its size after relaxation, the
// Eq. 12 stress in a representative volume, mean contact force, coordination numbers.
#include <cmath>
#include <vector>

#include "agglofit/engine/model.h"
#include "agglofit/engine/state.h"
#include "agglofit/protocol/engine_names.h"

namespace agglofit::protocol {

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
// The tablet's internal motion: the particles that touch another one, without the motion of the
// whole (the translation of their centre of mass and the rigid rotation about it), and without
// particles flying off it. A free tablet keeps its angular momentum: the die release leaves it
// spinning slowly, and that spin is no motion that could decay.
struct InternalMotion {
  double kinetic_energy = 0.0;  // [J], of the motion relative to the rigid-body motion
  double mass = 0.0;            // of the particles in contact [kg]
  Vec3 drift = Vec3::Zero();    // their centre-of-mass velocity [m/s]
  Vec3 centre = Vec3::Zero();   // their centre of mass [m]
  Vec3 spin = Vec3::Zero();     // the rigid rotation I^-1 L about the centre of mass [rad/s]
  double RmsSpeed() const { return mass > 0.0 ? std::sqrt(2.0 * kinetic_energy / mass) : 0.0; }
};
InternalMotion MeasureInternalMotion(const State& s);
// The same over every particle, without the contact test (cheap enough for every step).
InternalMotion MeasureRigidMotion(const Particles& p);
// Subtracts the rigid-body motion of `m` from every particle (v -= drift + spin x (x - centre),
// w -= spin). Relative velocities at the contacts do not change: the lever arms of a contact add up
// to the centre distance, so a rigid rotation moves both contact points alike.
void RemoveRigidMotion(Particles& p, const InternalMotion& m);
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
// The same in several boxes, from one pass over the contacts and bonds.
std::vector<Eigen::Matrix3d> AverageStresses(const Model& model, const State& state, const std::vector<Box>& boxes);

struct ContactStatistics {
  std::size_t contacts = 0;       // touching particle pairs
  double mean_abs_fn = 0.0;       // mean |f_n| over them [N]
  double coordination = 0.0;      // CN = 2 contacts / particles
};
// On `team` threads (0: the OpenMP limit), the same bits on any team (engine/contact_forces.h's
// chunks, their sums added up in order).
ContactStatistics MeasureContacts(const Model& model, const State& state, int team = 0);
// The same and AverageStresses in `boxes`, from one pass over the contacts.
ContactStatistics MeasureContacts(const Model& model, const State& state, const std::vector<Box>& boxes,
                                  std::vector<Eigen::Matrix3d>& stresses, int team = 0);

// The intact bonds' forces split by the sign of F_n, so that the ratio of Sec. 4.1.2 ("the mean bond
// tangent force ... of the mean bond normal tension force"; the paper does not say over which bonds
// it averages |F_t|) can be read either way. Means are 0 over an empty set.
struct BondForceStatistics {
  std::size_t intact = 0, in_tension = 0, in_compression = 0;
  double mean_shear = 0.0;                 // mean |F_t| of the intact bonds [N]
  double mean_shear_in_tension = 0.0;      // ... of those in tension
  double mean_shear_in_compression = 0.0;  // ... of those in compression (F_n >= 0)
  double mean_tension = 0.0;               // mean -F_n of the bonds in tension [N]
  double mean_compression = 0.0;           // mean F_n of the bonds in compression [N]
  // mean |F_t| of all intact bonds over the mean tension (0 when none is in tension).
  double ShearToTension() const { return mean_tension > 0.0 ? mean_shear / mean_tension : 0.0; }
  // mean |F_t| of the bonds in tension over their mean tension.
  double ShearToTensionOfTensionBonds() const { return mean_tension > 0.0 ? mean_shear_in_tension / mean_tension : 0.0; }
};
BondForceStatistics MeasureBondForces(const Bonds& bonds);
// Sec. 4.1.2: MeasureBondForces(bonds).ShearToTension(), how much of the bond load is shear.
double BondShearToTensionRatio(const Bonds& bonds);

// Contacts deeper than the smaller sphere's radius. Under Eq. 4 at 153 MPa small spheres overlap
// large ones that far: the paper's model, reported so that it is visible (the pass-through guard
// of Model::max_overlap_fraction stops only a sphere wholly inside its neighbour).
struct DeepContacts {
  std::size_t contacts = 0;          // touching particle pairs
  std::size_t deeper_than_radius = 0;  // ... with delta_n > min(ri, rj)
  double max_overlap_over_radius = 0.0;  // max delta_n / min(ri, rj)
};
DeepContacts MeasureDeepContacts(const State& s);

// The solid fraction of a cylinder (axis z through `axis`, radius R, z in [z_lo, z_hi]) counted on
// a lattice of spacing h: a lattice point is solid when it lies in any sphere, so overlap volume
// counts once (SolidVolume counts it twice). Accurate to about h / r_min of the sphere surfaces'
// share; h = r_min / 2 is the default of the protocol.
double OccupiedFraction(const Particles& p, const Vec3& axis, double radius, double z_lo, double z_hi, double h,
                        std::size_t max_lattice_bytes = std::size_t{1} << 24);

// Bonds per particle 2 B_i / N_i over the particles whose centre lies deeper than `depth` inside the
// tablet (from its curved face and both flat faces), with their count: the bond coordination number
// without the surface, where particles have fewer neighbours.
struct InteriorCoordination {
  std::size_t particles = 0;
  double bond_coordination = 0.0;
};
InteriorCoordination MeasureInteriorBondCoordination(const State& s, const TabletGeometry& g, double depth);

}  // namespace agglofit::protocol
