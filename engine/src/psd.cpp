#include "agglofit/engine/psd.h"

#include <cmath>
#include <functional>

#include "agglofit/engine/vec.h"

namespace agglofit::engine {

std::vector<double> SampleRadii(const TruncatedNormalPsd& psd, std::size_t n, Rng& rng) {
  std::vector<double> radii;
  radii.reserve(n);
  while (radii.size() < n) {
    const double r = psd.mean_m + psd.sd_m * rng.Normal();
    if (r >= psd.min_m && r <= psd.max_m) radii.push_back(r);
  }
  return radii;
}

namespace {

constexpr int kQuadraturePoints = 801;  // Simpson nodes; the integrands are smooth, 1e-9 relative

// Simpson weights and nodes over [min, max] with the (unnormalised) normal density folded in.
struct WeightedNodes {
  std::vector<double> r, w;
};

WeightedNodes Nodes(const TruncatedNormalPsd& psd) {
  WeightedNodes q;
  const double h = (psd.max_m - psd.min_m) / (kQuadraturePoints - 1);
  double total = 0.0;
  for (int k = 0; k < kQuadraturePoints; ++k) {
    const double r = psd.min_m + k * h;
    const double simpson = (k == 0 || k == kQuadraturePoints - 1) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    const double z = psd.sd_m > 0 ? (r - psd.mean_m) / psd.sd_m : 0.0;
    const double w = simpson * std::exp(-0.5 * z * z);
    q.r.push_back(r);
    q.w.push_back(w);
    total += w;
  }
  for (double& w : q.w) w /= total;
  return q;
}

double Expect(const TruncatedNormalPsd& psd, const std::function<double(double)>& f) {
  if (psd.sd_m <= 0.0) return f(psd.mean_m);
  const WeightedNodes q = Nodes(psd);
  double s = 0.0;
  for (std::size_t k = 0; k < q.r.size(); ++k) s += q.w[k] * f(q.r[k]);
  return s;
}

}  // namespace

double MeanEquivalentRadius(const TruncatedNormalPsd& psd) {
  if (psd.sd_m <= 0.0) return 0.5 * psd.mean_m;
  const WeightedNodes q = Nodes(psd);
  double s = 0.0;
  for (std::size_t a = 0; a < q.r.size(); ++a)
    for (std::size_t b = 0; b < q.r.size(); ++b)
      s += q.w[a] * q.w[b] * q.r[a] * q.r[b] / (q.r[a] + q.r[b]);
  return s;
}

double MeanRadius(const TruncatedNormalPsd& psd) {
  return Expect(psd, [](double r) { return r; });
}

double MeanVolume(const TruncatedNormalPsd& psd) {
  return Expect(psd, [](double r) { return 4.0 / 3.0 * kPi * r * r * r; });
}

}  // namespace agglofit::engine
