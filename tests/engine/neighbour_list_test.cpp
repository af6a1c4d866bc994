// The cell-grid neighbour list against a brute-force search, and the history carried by key.
#include "agglofit/engine/neighbour_list.h"

#include <map>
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
  const PairList list = BuildPairList(s.particles, s.domain, skin);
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
    const PairList list = BuildPairList(s.particles, s.domain, 4e-6);
    ASSERT_GE(list.schedule.strip_start.size(), 3u) << "the test needs two strips or more";
    ExpectStripsDisjoint(list, s.particles.size(), false);
    ExpectStripsDisjoint(list, s.particles.size(), true);
  }
}

TEST(NeighbourList, HistoryFollowsThePairAcrossARenumbering) {
  // Keys (3, 7) renumbered to (7 -> 1, 3 -> 5): the key becomes (1, 5) with the tangential spring
  // seen from the other particle, i.e. reversed; (2, 4) keeps its order and goes before it.
  PairList list;
  list.first = {2, 3};
  list.second = {4, 7};
  list.image = {13, 13};
  list.history = {{1e-7, Vec3(3e-9, 0, 0)}, {2e-7, Vec3(1e-8, -2e-8, 0)}};
  list.KeepLiveOnly();
  std::vector<std::uint32_t> new_index(8);
  for (std::uint32_t k = 0; k < 8; ++k) new_index[k] = k;
  new_index[7] = 1;
  new_index[3] = 5;
  new_index[1] = 7;
  new_index[5] = 3;
  list.RenameLive(new_index);
  ASSERT_EQ(2u, list.size());
  EXPECT_EQ(1u, list.first[0]);
  EXPECT_EQ(5u, list.second[0]);
  EXPECT_EQ(2e-7, list.history[0].delta_n0);
  EXPECT_EQ(Vec3(-1e-8, 2e-8, 0), list.history[0].xi);
  EXPECT_EQ(2u, list.first[1]);
  EXPECT_EQ(4u, list.second[1]);
  EXPECT_EQ(Vec3(3e-9, 0, 0), list.history[1].xi);
}

// The rebuild carries each live history, in the list's own storage, to the candidate of the same
// pair, against a map kept beside it: when the list grows past its storage, when it shrinks, and when
// live pairs have moved beyond the cutoff (their histories are dropped, the rest keep theirs).
TEST(NeighbourList, RebuildCarriesEachLiveHistoryToItsPair) {
  State s = RandomCloud(2000, 0.5e-3, true, 3);
  const double skin = 4e-6;
  PairList list = BuildPairList(s.particles, s.domain, skin);
  Rng rng(9);
  using Key = std::pair<std::uint32_t, std::uint32_t>;
  std::map<Key, ContactHistory> expected;
  auto set_histories = [&] {
    expected.clear();
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (rng.Uniform(0, 1) < 0.5) {
        list.history[k] = {};
        continue;
      }
      list.history[k] = {rng.Uniform(0, 1e-7), Vec3(rng.Uniform(-1e-8, 1e-8), rng.Uniform(-1e-8, 1e-8), 0)};
      expected[{list.first[k], list.second[k]}] = list.history[k];
    }
  };
  auto expect_carried = [&](const char* what) {
    std::size_t live = 0;
    const std::set<Key> candidates = BruteForce(s, skin);
    ASSERT_EQ(candidates.size(), list.size()) << what;
    for (std::size_t k = 0; k < list.size(); ++k) {
      const auto it = expected.find({list.first[k], list.second[k]});
      if (it == expected.end()) {
        ASSERT_FALSE(IsLive(list.history[k])) << what << ": pair " << list.first[k] << "-" << list.second[k];
        continue;
      }
      ++live;
      ASSERT_EQ(it->second.delta_n0, list.history[k].delta_n0) << what;
      ASSERT_EQ(it->second.xi, list.history[k].xi) << what;
    }
    std::size_t expected_live = 0;
    for (const auto& [key, h] : expected) expected_live += candidates.count(key);
    EXPECT_EQ(expected_live, live) << what;
    EXPECT_GT(live, 100u) << what << ": the test needs histories to carry";
  };
  // Compressed by 3 %: more candidates than the list's storage holds.
  set_histories();
  const std::size_t capacity = list.history.capacity();
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.x(i) *= 0.97;
  s.domain.hi *= 0.97;
  RebuildPairList(s.particles, s.domain, skin, list);
  ASSERT_GT(list.size(), capacity) << "the list outgrew its storage";
  expect_carried("grown");
  // Expanded back: fewer candidates; some live pairs are now beyond the cutoff.
  set_histories();
  for (std::size_t i = 0; i < s.particles.size(); ++i) s.particles.x(i) /= 0.97;
  s.domain.hi /= 0.97;
  RebuildPairList(s.particles, s.domain, skin, list);
  std::size_t dropped = 0;
  const std::set<Key> candidates = BruteForce(s, skin);
  for (const auto& [key, h] : expected) dropped += 1 - candidates.count(key);
  EXPECT_GT(dropped, 100u) << "live pairs moved beyond the cutoff";
  expect_carried("shrunk");
  // A live pair is moved away by itself, in the middle of the list.
  set_histories();
  const std::uint32_t moved = list.first[list.size() / 2];
  s.particles.x(moved) += Vec3(0.25e-3, 0.25e-3, 0.25e-3);
  WrapPositions(s.particles, s.domain);
  RebuildPairList(s.particles, s.domain, skin, list);
  expect_carried("one particle moved");
}
}  // namespace
}  // namespace agglofit::testing
