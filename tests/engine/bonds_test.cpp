// Bonds::Remap, the bonds' side of a particle re-ordering: every bond keeps its own state under the
// new particle indices, seen from the lower index (a swapped bond reverses its shear force and
// bending moment and mirrors its image), and the list comes out sorted by (i, j) with its index.
#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <utility>

#include "test_util.h"

namespace agglofit::testing {
namespace {

constexpr std::size_t kParticles = 200;

// A bond list over kParticles with random ends, images and states, sorted by (i, j) as formed.
Bonds RandomBonds(std::mt19937& rng) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> pairs;
  std::uniform_int_distribution<std::uint32_t> particle(0, kParticles - 1);
  while (pairs.size() < 700) {
    const std::uint32_t a = particle(rng), b = particle(rng);
    if (a != b) pairs[{std::min(a, b), std::max(a, b)}] = 0;
  }
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> image(0, 26);
  Bonds b;
  for (const auto& [ij, unused] : pairs) {
    b.first.push_back(ij.first);
    b.second.push_back(ij.second);
    b.image.push_back(static_cast<std::uint8_t>(image(rng)));
    b.intact.push_back(u(rng) > 0.0 ? 1 : 0);
    ParallelBondState s;
    s.rb = 1.0 + u(rng);
    s.fn = u(rng);
    s.ft = Vec3(u(rng), u(rng), u(rng));
    s.mn = u(rng);
    s.mt = Vec3(u(rng), u(rng), u(rng));
    s.damage = 0.5 + 0.5 * u(rng);
    b.state.push_back(s);
  }
  b.formed = true;
  b.Reindex(kParticles);
  return b;
}

TEST(BondsRemap, EachBondKeepsItsStateSeenFromTheLowerNewIndexAndTheListIsSorted) {
  std::mt19937 rng(7);
  const Bonds before = RandomBonds(rng);
  std::vector<std::uint32_t> new_index_of_old(kParticles);
  std::iota(new_index_of_old.begin(), new_index_of_old.end(), 0u);
  std::shuffle(new_index_of_old.begin(), new_index_of_old.end(), rng);
  Bonds after = before;
  after.Remap(new_index_of_old, kParticles);
  ASSERT_EQ(before.size(), after.size());

  // Where each new (i, j) sits after the remap.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> at;
  for (std::size_t k = 0; k < after.size(); ++k) {
    EXPECT_LT(after.first[k], after.second[k]) << "bond " << k;
    if (k > 0) {
      EXPECT_TRUE(std::make_pair(after.first[k - 1], after.second[k - 1]) < std::make_pair(after.first[k], after.second[k]))
          << "bonds " << k - 1 << " and " << k << " out of (i, j) order";
    }
    at[{after.first[k], after.second[k]}] = k;
  }
  ASSERT_EQ(before.size(), at.size());
  std::size_t swapped = 0;
  for (std::size_t k = 0; k < before.size(); ++k) {
    const std::uint32_t i = new_index_of_old[before.first[k]], j = new_index_of_old[before.second[k]];
    const bool swap = i > j;
    swapped += swap;
    const auto found = at.find({std::min(i, j), std::max(i, j)});
    ASSERT_NE(at.end(), found) << "old bond " << k;
    const std::size_t m = found->second;
    const ParallelBondState &s0 = before.state[k], &s1 = after.state[m];
    const double sign = swap ? -1.0 : 1.0;
    EXPECT_EQ(before.intact[k], after.intact[m]);
    EXPECT_EQ(swap ? 26 - before.image[k] : before.image[k], after.image[m]);
    EXPECT_EQ(s0.rb, s1.rb);
    EXPECT_EQ(s0.fn, s1.fn);
    EXPECT_EQ(s0.mn, s1.mn);
    EXPECT_EQ(s0.damage, s1.damage);
    EXPECT_EQ(sign * s0.ft, s1.ft);
    EXPECT_EQ(sign * s0.mt, s1.mt);
  }
  EXPECT_GT(swapped, 100u) << "a random order swaps about half of the bonds";
  EXPECT_LT(swapped, 600u);

  // The index lists each particle's bonds as i from start[p] and as j from incoming.
  for (std::uint32_t p = 0; p < kParticles; ++p) {
    for (std::uint32_t k = after.index.start[p]; k < after.index.start[p + 1]; ++k) EXPECT_EQ(p, after.first[k]);
    for (std::uint32_t q = after.index.incoming_start[p]; q < after.index.incoming_start[p + 1]; ++q)
      EXPECT_EQ(p, after.second[after.index.incoming[q]]);
  }
  EXPECT_EQ(after.size(), after.index.start[kParticles]);
  EXPECT_EQ(after.size(), after.index.incoming_start[kParticles]);
}

}  // namespace
}  // namespace agglofit::testing
