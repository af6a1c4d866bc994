// The cell-grid neighbour list against a brute-force search, and the history carried by key.
#include "agglofit/engine/neighbour_list.h"

#include <set>

#include "agglofit/engine/packing.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

State RandomCloud(std::size_t n, double box, bool periodic, std::uint64_t seed) {
  Rng rng(seed);
  State s;
  s.domain.hi = Vec3(box, box, box);
  s.domain.periodic = {periodic, periodic, periodic};
  const std::vector<double> r = SampleRadii({}, n, rng);
  for (std::size_t i = 0; i < n; ++i)
    s.particles.Add(Vec3(rng.Uniform(0, box), rng.Uniform(0, box), rng.Uniform(0, box)), r[i], 1.54e9, i);
  return s;
}

std::set<std::pair<std::uint32_t, std::uint32_t>> BruteForce(const State& s, double skin) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> out;
  const Particles& p = s.particles;
  const Vec3 len = s.domain.Length();
  for (std::uint32_t i = 0; i < p.size(); ++i)
    for (std::uint32_t j = i + 1; j < p.size(); ++j) {
      Vec3 d = p.x(j) - p.x(i);
      for (int a = 0; a < 3; ++a)
        if (s.domain.periodic[a]) d[a] -= len[a] * std::round(d[a] / len[a]);
      const double cut = p.r(i) + p.r(j) + skin;
      if (d.squaredNorm() < cut * cut) out.insert({i, j});
    }
  return out;
}

void ExpectSameAsBruteForce(bool periodic) {
  State s = RandomCloud(1500, 0.5e-3, periodic, 11);
  const double skin = 4e-6;
  const PairList list = BuildPairList(s.particles, s.domain, skin, {});
  std::set<std::pair<std::uint32_t, std::uint32_t>> got;
  for (std::size_t k = 0; k < list.size(); ++k) got.insert({list.first[k], list.second[k]});
  EXPECT_EQ(got.size(), list.size()) << "no duplicate pairs";
  EXPECT_EQ(BruteForce(s, skin), got);
  // Every pair appears in exactly one slab pass of the schedule.
  std::vector<int> seen(list.size(), 0);
  for (std::uint32_t q = 0; q < list.schedule.start.back(); ++q) ++seen[list.schedule.pairs[q]];
  for (int c : seen) ASSERT_EQ(1, c);
}

TEST(NeighbourList, OpenBoxMatchesBruteForce) { ExpectSameAsBruteForce(false); }
TEST(NeighbourList, PeriodicBoxMatchesBruteForce) { ExpectSameAsBruteForce(true); }

// Which strip touches each particle in one phase; fails if two strips touch the same particle.
void ExpectStripsDisjoint(const PairList& list, std::size_t n, bool seams) {
  const SlabSchedule& s = list.schedule;
  std::vector<int> owner(n, -1);
  for (std::size_t k = 0; k + 1 < s.strip_start.size(); ++k) {
    const std::uint32_t first = seams ? s.strip_start[k + 1] - 1 : s.strip_start[k];
    const std::uint32_t last = seams ? s.strip_start[k + 1] : s.strip_start[k + 1] - 1;
    for (std::uint32_t slab = first; slab < last; ++slab)
      for (std::uint32_t q = s.start[slab]; q < s.start[slab + 1]; ++q) {
        const std::uint32_t pair = s.pairs[q];
        for (std::uint32_t p : {list.first[pair], list.second[pair]}) {
          ASSERT_TRUE(owner[p] == -1 || owner[p] == static_cast<int>(k))
              << "particle " << p << " touched by strips " << owner[p] << " and " << k << (seams ? " (seams)" : "");
          owner[p] = static_cast<int>(k);
        }
      }
  }
}

TEST(NeighbourList, ConcurrentPassesShareNoParticle) {
  // The property the lock-free force loop relies on, in both phases, for periodic and open boxes.
  for (bool periodic : {true, false}) {
    State s = RandomCloud(3000, 0.7e-3, periodic, 5);
    const PairList list = BuildPairList(s.particles, s.domain, 4e-6, {});
    ASSERT_GT(list.schedule.strip_start.size(), 3u) << "the test needs several strips";
    ExpectStripsDisjoint(list, s.particles.size(), false);
    ExpectStripsDisjoint(list, s.particles.size(), true);
  }
}

TEST(NeighbourList, HistoryFollowsThePairAcrossARenumbering) {
  // Keys (3, 7) renumbered to (7 -> 1, 3 -> 5): the key becomes (1, 5) with the tangential spring
  // seen from the other particle, i.e. reversed.
  std::vector<KeyedHistory> h = {{3, 7, {2e-7, Vec3(1e-8, -2e-8, 0)}}};
  std::vector<std::uint32_t> new_index(8);
  for (std::uint32_t k = 0; k < 8; ++k) new_index[k] = k;
  new_index[7] = 1;
  new_index[3] = 5;
  new_index[1] = 7;
  new_index[5] = 3;
  RemapHistories(h, new_index);
  EXPECT_EQ(1u, h[0].i);
  EXPECT_EQ(5u, h[0].j);
  EXPECT_EQ(2e-7, h[0].history.delta_n0);
  EXPECT_EQ(Vec3(-1e-8, 2e-8, 0), h[0].history.xi);
}

}  // namespace
}  // namespace agglofit::testing
