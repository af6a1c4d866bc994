// The evaluation farm on one rank (a build without MPI, or a run without mpirun): every run is this
// rank's, the results come back in run order, and a runner's error reaches the caller. The farm over
// several ranks is tested by tests/mpi/farm_fit_test.cpp.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "agglofit/calibration/farm.h"

namespace agglofit::calibration {
namespace {

TEST(Farm, OneRankRunsEveryRunAndReturnsThemInOrder) {
  ASSERT_EQ(farm::Size(), 1);
  EXPECT_TRUE(farm::IsRoot());
  EXPECT_EQ(farm::RoundRobin(3), (std::vector<int>{0, 0, 0}));
  std::vector<std::size_t> given;
  const std::vector<std::string> got = farm::Spread(
      farm::RoundRobin(4),
      [&](const std::vector<std::size_t>& mine) {
        given = mine;
        std::vector<std::string> out;
        for (std::size_t i : mine) out.push_back(std::string(i + 1, 'x'));  // run i: i + 1 bytes
        return out;
      },
      "runs");
  EXPECT_EQ(given, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_EQ(got, (std::vector<std::string>{"x", "xx", "xxx", "xxxx"}));
  // Bytes of any value travel unchanged, a zero byte included.
  const std::string binary("a\0b", 3);
  EXPECT_EQ(farm::Broadcast(binary), binary);
  EXPECT_EQ(farm::AllGather({binary, ""}), (std::vector<std::vector<std::string>>{{binary, ""}}));
}

TEST(Farm, ARunnersErrorReachesTheCallerAndAWrongResultCountIsRefused) {
  const auto failing = [](const std::vector<std::size_t>&) -> std::vector<std::string> {
    throw std::invalid_argument("tablet 2 did not seat");
  };
  try {
    (void)farm::Spread(farm::RoundRobin(2), failing, "runs");
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "tablet 2 did not seat");
  }
  const auto short_of_one = [](const std::vector<std::size_t>& mine) { return std::vector<std::string>(mine.size() - 1); };
  EXPECT_THROW((void)farm::Spread(farm::RoundRobin(2), short_of_one, "runs"), std::runtime_error);
}

}  // namespace
}  // namespace agglofit::calibration
