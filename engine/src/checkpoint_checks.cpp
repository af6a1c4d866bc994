// The consistency of a state read from a checkpoint. A checksum only says that the file is the one
// that was written; a file written by another program (or edited and re-summed) can still hold
// array lengths that disagree with the particle count, indices past the end, enums out of range or
// non-finite numbers, and the step loop indexes with all of them unchecked. Every such field is
// checked here once, at load time, and named in the error.
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "agglofit/engine/checkpoint.h"

namespace agglofit::engine {

namespace {

constexpr std::uint8_t kImageCount = 27;  // pair_index.h: periodic images coded 0..26

class Checker {
 public:
  Checker(const State& s, const std::string& where) : s_(s), where_(where), n_(s.particles.size()) {}

  void Run() {
    Scalars();
    ParticleArrays();
    NeighbourList();
    Walls();
    Bonds();
  }

 private:
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw CheckpointError(where_ + ": field '" + field + "': " + what + " (file damaged or not written by agglofit)");
  }
  static std::string At(const std::string& field, std::size_t k) { return field + "[" + std::to_string(k) + "]"; }
  static std::string Num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

  void Finite(const std::string& field, double v) const {
    if (!std::isfinite(v)) Fail(field, "got " + Num(v) + "; expected a finite number");
  }
  void Finite(const std::string& field, const Vec3& v) const {
    for (int a = 0; a < 3; ++a) Finite(field, v[a]);
  }
  void Positive(const std::string& field, double v) const {
    if (!(std::isfinite(v) && v > 0.0)) Fail(field, "got " + Num(v) + "; expected a finite number > 0");
  }
  void NonNegative(const std::string& field, double v) const {
    if (!(std::isfinite(v) && v >= 0.0)) Fail(field, "got " + Num(v) + "; expected a finite number >= 0");
  }
  void Length(const std::string& field, std::size_t got, std::size_t expected, const std::string& of) const {
    if (got != expected)
      Fail(field, std::to_string(got) + " entries; expected " + std::to_string(expected) + " (" + of + ")");
  }
  void Index(const std::string& field, std::uint64_t v, std::uint64_t size, const std::string& of) const {
    if (v >= size) Fail(field, "index " + std::to_string(v) + "; expected below " + std::to_string(size) + " (" + of + ")");
  }

  void Scalars() const {
    Finite("domain.lo", s_.domain.lo);
    Finite("domain.hi", s_.domain.hi);
    for (int a = 0; a < 3; ++a)
      if (s_.domain.periodic[a] && !(s_.domain.hi[a] > s_.domain.lo[a]))
        Fail("domain", "periodic axis " + std::to_string(a) + " has hi " + Num(s_.domain.hi[a]) + " <= lo " + Num(s_.domain.lo[a]));
    Finite("time", s_.time);
    if (s_.step < 0) Fail("step", "got " + std::to_string(s_.step) + "; expected >= 0");
    if (s_.steps_since_build < 0)
      Fail("steps_since_build", "got " + std::to_string(s_.steps_since_build) + "; expected >= 0");
  }

  void ParticleArrays() const {
    const Particles& p = s_.particles;
    // Particle indices are 32-bit throughout the neighbour list and the bonds.
    if (n_ > std::numeric_limits<std::uint32_t>::max()) Fail("particles.place", "more particles than 32-bit indices reach");
    const std::string of = std::to_string(n_) + " particles in particles.place";
    Length("particles.motion", p.motion.size(), n_, of);
    Length("particles.load", p.load.size(), n_, of);
    Length("particles.mass", p.mass.size(), n_, of);
    Length("particles.id", p.id.size(), n_, of);
    for (std::size_t i = 0; i < n_; ++i) {
      Finite(At("particles.place", i) + ".x", p.place[i].x);
      Positive(At("particles.place", i) + ".r", p.place[i].r);
      Finite(At("particles.motion", i) + ".v", p.motion[i].v);
      Finite(At("particles.motion", i) + ".w", p.motion[i].w);
      NonNegative(At("particles.motion", i) + ".inv_m", p.motion[i].inv_m);
      NonNegative(At("particles.motion", i) + ".inv_I", p.motion[i].inv_I);
      Finite(At("particles.load", i) + ".f", p.load[i].f);
      Finite(At("particles.load", i) + ".t", p.load[i].t);
      Positive(At("particles.mass", i), p.mass[i]);
    }
    if (!s_.x_at_build.empty()) Length("x_at_build", s_.x_at_build.size(), n_, of + ", or none before the first build");
    for (std::size_t i = 0; i < s_.x_at_build.size(); ++i) Finite(At("x_at_build", i), s_.x_at_build[i]);
  }

  // Pairs (first < second < N, strictly increasing in (first, second)), as both the contact list and
  // the bonds keep them.
  void Pairs(const std::string& name, const std::vector<std::uint32_t>& first, const std::vector<std::uint32_t>& second,
             const std::vector<std::uint8_t>& image) const {
    const std::string of = std::to_string(first.size()) + " entries in " + name + ".first";
    Length(name + ".second", second.size(), first.size(), of);
    Length(name + ".image", image.size(), first.size(), of);
    for (std::size_t k = 0; k < first.size(); ++k) {
      Index(At(name + ".second", k), second[k], n_, std::to_string(n_) + " particles");
      if (first[k] >= second[k])
        Fail(At(name + ".first", k), "index " + std::to_string(first[k]) + "; expected below its second, " + std::to_string(second[k]));
      if (k > 0 && (first[k] < first[k - 1] || (first[k] == first[k - 1] && second[k] <= second[k - 1])))
        Fail(At(name + ".first", k), "pair (" + std::to_string(first[k]) + ", " + std::to_string(second[k]) +
                                         ") out of order; expected pairs sorted by (first, second), each once");
      Index(At(name + ".image", k), image[k], kImageCount, "periodic image codes");
    }
  }

  void History(const std::string& field, const ContactHistory& h) const {
    Finite(field + ".delta_n0", h.delta_n0);
    Finite(field + ".xi", h.xi);
  }

  void NeighbourList() const {
    const PairList& l = s_.pairs;
    Pairs("pairs", l.first, l.second, l.image);
    const std::size_t pairs = l.size();
    Length("pairs.history", l.history.size(), pairs, std::to_string(pairs) + " entries in pairs.first");
    for (std::size_t k = 0; k < pairs; ++k) History(At("pairs.history", k), l.history[k]);
    const SlabSchedule& sc = l.schedule;
    const bool built = !s_.x_at_build.empty() && n_ > 0;
    if (!built && sc.start.empty() && sc.pairs.empty() && sc.strip_start.empty()) return;
    // The schedule of a built list: slab ranges start[0] = 0 <= ... <= start[S] = pairs over a
    // permutation of the pairs, and strips 0 = strip_start[0] < ... < strip_start[last] = S.
    if (sc.start.size() < 2) Fail("pairs.schedule.start", std::to_string(sc.start.size()) + " entries; expected at least 2");
    const std::size_t slabs = sc.start.size() - 1;
    if (sc.start.front() != 0) Fail("pairs.schedule.start[0]", "got " + std::to_string(sc.start.front()) + "; expected 0");
    for (std::size_t b = 1; b <= slabs; ++b)
      if (sc.start[b] < sc.start[b - 1]) Fail(At("pairs.schedule.start", b), "decreasing; expected non-decreasing slab starts");
    if (sc.start.back() != pairs)
      Fail(At("pairs.schedule.start", slabs), "got " + std::to_string(sc.start.back()) + "; expected the pair count " + std::to_string(pairs));
    Length("pairs.schedule.pairs", sc.pairs.size(), pairs, std::to_string(pairs) + " entries in pairs.first");
    std::vector<bool> seen(pairs, false);
    for (std::size_t q = 0; q < pairs; ++q) {
      Index(At("pairs.schedule.pairs", q), sc.pairs[q], pairs, std::to_string(pairs) + " pairs");
      if (seen[sc.pairs[q]]) Fail(At("pairs.schedule.pairs", q), "pair " + std::to_string(sc.pairs[q]) + " scheduled twice");
      seen[sc.pairs[q]] = true;
    }
    const std::vector<std::uint32_t>& st = sc.strip_start;
    if (st.size() < 2) Fail("pairs.schedule.strip_start", std::to_string(st.size()) + " entries; expected at least 2");
    if (st.front() != 0) Fail("pairs.schedule.strip_start[0]", "got " + std::to_string(st.front()) + "; expected 0");
    for (std::size_t k = 1; k < st.size(); ++k)
      if (st[k] <= st[k - 1]) Fail(At("pairs.schedule.strip_start", k), "not increasing; expected each strip to hold a slab");
    if (st.back() != slabs)
      Fail(At("pairs.schedule.strip_start", st.size() - 1), "got " + std::to_string(st.back()) + "; expected the slab count " + std::to_string(slabs));
  }

  void Walls() const {
    for (std::size_t w = 0; w < s_.walls.size(); ++w) {
      const Wall& wall = s_.walls[w];
      const std::string f = At("walls", w);
      if (wall.shape != WallShape::kPlane && wall.shape != WallShape::kCylinder)
        Fail(f + ".shape", "got " + std::to_string(static_cast<int>(wall.shape)) + "; expected 0 (plane) or 1 (cylinder)");
      Finite(f + ".point", wall.point);
      Finite(f + ".normal", wall.normal);
      if (!(std::abs(wall.normal.norm() - 1.0) < 1e-6)) Fail(f + ".normal", "length " + Num(wall.normal.norm()) + "; expected a unit vector");
      NonNegative(f + ".radius", wall.radius);
      Finite(f + ".velocity", wall.velocity);
      Finite(f + ".radial_speed", wall.radial_speed);
      Finite(f + ".force", wall.force);
      if (!wall.history.empty()) Length(f + ".history", wall.history.size(), n_, std::to_string(n_) + " particles, or none");
      for (std::size_t i = 0; i < wall.history.size(); ++i) History(At(f + ".history", i), wall.history[i]);
    }
  }

  void Bonds() const {
    const engine::Bonds& b = s_.bonds;
    Pairs("bonds", b.first, b.second, b.image);
    const std::string of = std::to_string(b.size()) + " entries in bonds.first";
    Length("bonds.state", b.state.size(), b.size(), of);
    Length("bonds.intact", b.intact.size(), b.size(), of);
    for (std::size_t k = 0; k < b.size(); ++k) {
      const ParallelBondState& x = b.state[k];
      const std::string f = At("bonds.state", k);
      NonNegative(f + ".rb", x.rb);
      NonNegative(f + ".kn_b", x.kn_b);
      NonNegative(f + ".kt_b", x.kt_b);
      NonNegative(f + ".sigma_c", x.sigma_c);
      NonNegative(f + ".tau_c", x.tau_c);
      Finite(f + ".fn", x.fn);
      Finite(f + ".ft", x.ft);
      Finite(f + ".mn", x.mn);
      Finite(f + ".mt", x.mt);
      if (!(x.damage >= 0.0 && x.damage <= 1.0)) Fail(f + ".damage", "got " + Num(x.damage) + "; expected in [0, 1]");
      if (b.intact[k] > 1) Fail(At("bonds.intact", k), "got " + std::to_string(b.intact[k]) + "; expected 0 or 1");
    }
    for (std::size_t k = 0; k < b.breaks.size(); ++k) {
      const BondBreakEvent& e = b.breaks[k];
      const std::string f = At("bonds.breaks", k);
      Finite(f + ".position", e.position);
      Finite(f + ".time", e.time);
      if (e.mode != BondBreak::kTension && e.mode != BondBreak::kShear)
        Fail(f + ".mode", "got " + std::to_string(static_cast<int>(e.mode)) + "; expected 1 (tension) or 2 (shear)");
    }
  }

  const State& s_;
  const std::string& where_;
  std::size_t n_;
};

}  // namespace

void CheckStateConsistent(const State& state, const std::string& where) { Checker(state, where).Run(); }

}  // namespace agglofit::engine
