#pragma once
// The constant part of a simulation: laws and their parameters, time step, gravity, neighbour
// settings and state checks (as MuJoCo separates mjModel from mjData). Mutable data lives in State.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <variant>
#include <vector>

#include "agglofit/engine/effects/bond_hooks.h"
#include "agglofit/engine/laws/linear_spring_dashpot.h"
#include "agglofit/engine/laws/paper_contact.h"

namespace agglofit::engine {

// The contact laws the engine knows; the choice is resolved once per force loop by std::visit.
using ContactLaw = std::variant<PaperContactLaw, LinearContactLaw>;

enum class BondRadiusRule : std::uint8_t {
  kMeanOverlap = 0,  // pi rb^2 = pi r_mean delta_mean over the bonded pairs (Eq. 13), one rb for all
  kFixed = 1,        // a given rb (e.g. Fig. 14's values)
  kLocal = 2,        // per bond rb^2 = r* delta_n (an extension)
};

struct BondModel {
  double E_b = 220e6;          // bond Young's modulus [Pa], Eq. (10)
  double sigma_c = 12e6;       // tensile strength [Pa], Eq. (11)
  double tau_c = 12e6;         // shear strength [Pa], Eq. (11)
  double shear_ratio = 0.4;    // kt_b / kn_b = 1/(2(1+nu)) with nu = 0.25
  BondRadiusRule radius_rule = BondRadiusRule::kMeanOverlap;
  double fixed_radius = 0.0;   // [m], for BondRadiusRule::kFixed
  // Pairs bond when their centre distance is below this x (ri + rj): EDEM's contact radius over the
  // physical radius, which its bond models want above 1 so that neighbours a small gap apart bond too.
  // 1: only overlapping pairs. A pair bonded across a gap counts as overlap 0 in the mean-overlap rule.
  double contact_radius_factor = 1.0;
  // Seed of anything random about the bonds (per-bond draws of the effects): a bond's draw depends
  // on this seed and its two particle ids only, so it is the same whatever the order or the threads.
  std::uint64_t seed = 1;
  // Extensions of the bond model (effects/bond_hooks.h), called in this order; none: the paper's bonds.
  std::vector<std::shared_ptr<const BondHooks>> hooks;
  // Whether an extension adds loads beside the bond's springs (the bond pass then stores the j sides).
  bool HooksAddLoads() const {
    for (const auto& h : hooks)
      if (h->AddsLoads()) return true;
    return false;
  }
};

struct Model {
  ContactLaw particle_contact = PaperContactLaw{};
  ContactLaw wall_contact = PaperContactLaw{};  // the particle law with wall friction, no adhesion
  BondModel bond;
  double dt = 3e-6;                            // time step [s]
  Vec3 gravity = Vec3(0.0, 0.0, -9.81e-6);     // already divided by the density scale [m/s^2]
  double skin = 4e-6;                          // Verlet skin [m]
  double viscous_drag = 0.0;                  // background drag -c v on every particle [kg/s] (off in the paper)
  int rebuild_every = 0;                       // force a list rebuild every n steps (0: skin only)
  int reorder_every_builds = 20;               // re-sort particles by grid cell every n list builds
  // Pass-through guard: stop when delta_n > this x min(ri, rj). At 2 (the default) the smaller sphere
  // lies wholly inside its neighbour, or a sphere wholly behind a wall: the contact no longer
  // describes two touching surfaces and the sphere is on its way through. Deep overlaps below that
  // are the paper's model at 153 MPa (Eq. 4: small spheres reach ~1.5 of their radius against a
  // large one) and are counted, not stopped on (DeepContacts in tablet_measures.h).
  double max_overlap_fraction = 2.0;
  bool allow_dt_above_bound = false;           // only for benchmarks that reproduce a peer's dt
  // The bond pass stores the bonds' j-side loads (48 B a bond) while they take at most this many
  // bytes, and the particle pass adds them; above it the particle pass recomputes them from the
  // bonds' records instead, the same bits (detail/bond_loads.h) for less memory. Storing is about
  // 4 % faster on a 5,000-particle tablet (15,000 bonds, 0.7 MB); 8 MB is about 55,000 particles,
  // below the 100,000 at which the memory budget of 1 kB per particle holds. Extensions that add
  // loads beside the bond's springs always store them (BondModel::HooksAddLoads).
  std::size_t stored_bond_j_sides_max_bytes = std::size_t{8} << 20;
};

// The particle law with the adhesion switched off (the bonded stage, SPEC "Parallel bonds").
ContactLaw WithoutAdhesion(const ContactLaw& law);
// The particle law as it acts between a particle and a wall: wall friction, no adhesion.
ContactLaw ForWalls(const ContactLaw& law, double wall_friction);

}  // namespace agglofit::engine
