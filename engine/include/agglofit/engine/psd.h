#pragma once
// Particle size distribution of the paper (Sec. 3, Table 1): radii ~ Normal(mean, sd) truncated to
// [min, max] by rejection. Default: mean 20 um, sd 7.5 um, range 5-36 um.
#include <cstdint>
#include <vector>

#include "agglofit/engine/rng.h"

namespace agglofit::engine {

struct TruncatedNormalPsd {
  double mean_m = 20e-6;
  double sd_m = 7.5e-6;
  double min_m = 5e-6;
  double max_m = 36e-6;
};

// Draws n radii by rejection; the same seed always gives the same radii.
std::vector<double> SampleRadii(const TruncatedNormalPsd& psd, std::size_t n, Rng& rng);

// Mean of r* = ri rj / (ri + rj) for two radii drawn independently from the PSD, by 2-D quadrature of the
// truncated normal density. This is the reference radius r*_ref at which contact stiffnesses equal the
// mean values of Table 1 (SPEC "Normal contact").
double MeanEquivalentRadius(const TruncatedNormalPsd& psd);

// Mean radius E[r] and mean volume E[4/3 pi r^3] of the PSD, by quadrature.
double MeanRadius(const TruncatedNormalPsd& psd);
double MeanVolume(const TruncatedNormalPsd& psd);

}  // namespace agglofit::engine
