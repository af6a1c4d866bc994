#pragma once
// Stability bound of the explicit integrator. A linear spring k between two bodies of equivalent mass
// m* oscillates at omega = sqrt(k/m*); velocity Verlet is stable for omega dt < 2, so
// dt < 2 sqrt(m*/k). In the tangential mode the rotation of solid spheres lowers the effective mass to
// 2/7 of m* (the contact point moves 1 + 5/2 times faster than the centre under a tangential force),
// and a bond's bending and twisting springs act on the equivalent moment of inertia. The bound is the
// smallest of these over the extreme pairs of the sample (smallest and largest radius, both against a
// wall), with contact and bond springs in parallel. With stiffness proportional to r* (the default),
// the bound of the default PSD at the default density scale is 7.1e-6 s (normal unloading spring k2 of a
// 5 um sphere against another or a wall), so the paper's 3e-6 s is 42% of it. Bonds lower it, and so
// does a dashpot that an extension puts beside a bond (effects/bond_hooks.h): with time constant tau, a
// mode of stiffness k (k_b of it the bond's) is stable while dt (dt + 2 tau k_b / k) < (2/w)^2, w^2 = k/m.
#include <stdexcept>
#include <string>

#include "agglofit/engine/model.h"
#include "agglofit/engine/state.h"

namespace agglofit::engine {

struct StabilityBound {
  double dt = 0.0;        // [s]
  std::string limiting;   // which spring and pair sets it
};

StabilityBound ComputeStabilityBound(const Model& model, const State& state);

class TimeStepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace agglofit::engine
