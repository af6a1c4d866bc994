#pragma once
// The loads of a bond from its record and the particles' positions, shared by the bond pass, the
// particle pass (the bonds' j sides) and the measurements, so that each evaluates the same
// expression on the same inputs: with floating-point contraction off (CMakeLists.txt) the j side
// recomputed from the record is bit for bit the load the bond pass applied to i, mirrored.
#include "agglofit/engine/bonds.h"
#include "agglofit/engine/laws/parallel_bond.h"
#include "agglofit/engine/particles.h"

namespace agglofit::engine::detail {

// Unit normal of bond k, i -> j, with x_j the position of its j (without the periodic shift).
AGGLOFIT_KERNEL Vec3 BondNormal(const Particles& p, const Bonds& b, std::size_t k, const Vec3& x_j,
                                const Vec3* shifts) {
  const Vec3 d = x_j + shifts[b.image[k]] - p.x(b.first[k]);
  return d.normalized();
}

// The force on j and the torque on j of intact bond k from its record (the springs' loads), with
// x_j and r_j those of its j. Only for bonds whose j side is not stored (Bonds::force_on_j).
AGGLOFIT_KERNEL void RecordLoadsOnJ(const Particles& p, const Bonds& b, std::size_t k, const Vec3& x_j, double r_j,
                                    const Vec3* shifts, Vec3& force, Vec3& torque) {
  ContactResult c;
  ParallelBondLoads(BondNormal(p, b, k, x_j, shifts), p.r(b.first[k]), r_j, b.state[k], c);
  force = c.force_on_j;
  torque = c.torque_j;
}

// The force on j and the torque on j of intact bond k: the stored j side when the bond pass keeps
// one (an extension adds loads), otherwise the record's.
AGGLOFIT_KERNEL void BondLoadsOnJ(const Particles& p, const Bonds& b, std::size_t k, const Vec3* shifts, Vec3& force,
                                  Vec3& torque) {
  if (!b.force_on_j.empty()) {
    force = b.force_on_j[k];
    torque = b.torque_j[k];
    return;
  }
  const std::uint32_t j = b.second[k];
  RecordLoadsOnJ(p, b, k, p.x(j), p.r(j), shifts, force, torque);
}

}  // namespace agglofit::engine::detail
