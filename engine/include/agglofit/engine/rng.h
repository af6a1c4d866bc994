#pragma once
// A random source whose stream is fixed by its seed on every platform: mt19937_64 is specified bit for
// bit by the standard, whereas std::uniform_real_distribution and std::normal_distribution are not.
#include <cmath>
#include <cstdint>
#include <random>

namespace agglofit::engine {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : gen_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  // Standard normal by the Box-Muller transform (one of each pair is kept: simpler, still exact).
  double Normal() {
    double u1 = Uniform();
    while (u1 <= 0.0) u1 = Uniform();
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
  }

 private:
  std::mt19937_64 gen_;
};

}  // namespace agglofit::engine
