// Reading and averaging sigma_1(dL/D) curves: formats, Eq. 1 conversion, replicate statistics, errors.
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "agglofit/calibration/curves.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "agglofit_curves_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text, const TabletSize& size = {}) {
  const std::string path = WriteFile("bad.csv", text);
  std::vector<std::string> warnings;
  try {
    ReadCurves(path, size, warnings);
  } catch (const CurveError& e) {
    return e.what();
  }
  return "no error";
}


TEST(Curves, ReadsTensionStressInMPaWithCommentsAndReplicates) {
  const std::string path = WriteFile("ok.csv", std::string("# a comment\ndLD,sigma1_MPa,replicate\n") +
                                                   "0.001,0.1,a\n0.002,0.2,a\n0.003,0.3,a\n0.004,0.25,a\n0.005,0.1,a\n"
                                                   "0.001,0.2,b\n0.002,0.4,b\n0.003,0.6,b\n0.004,0.5,b\n0.005,0.2,b\n");
  std::vector<std::string> warnings;
  const std::vector<Curve> c = ReadCurves(path, {}, warnings);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0].sigma1[2], 0.3e6);  // stored in Pa
  EXPECT_DOUBLE_EQ(c[1].dLD[4], 0.005);
  EXPECT_TRUE(warnings.empty());
}

TEST(Curves, DisplacementAndForceAreConvertedByEquationOne) {
  // sigma_1 = P / (pi R t), dL/D = displacement / (2 R): with R = 5 mm, t = 4.8 mm (the lab tablets)
  // 100 N gives 100 / (pi 5e-3 4.8e-3) = 1.3263 MPa, and 0.1 mm gives dL/D = 0.01.
  const std::string path = WriteFile("raw.csv", "displacement_m,force_N\n2e-5,10\n4e-5,40\n6e-5,70\n8e-5,100\n1e-4,60\n");
  std::vector<std::string> warnings;
  const std::vector<Curve> c = ReadCurves(path, {5e-3, 4.8e-3}, warnings);
  ExpectRelNear(0.01, c[0].dLD[4], 1e-12, "dL/D");
  ExpectRelNear(100.0 / (kPi * 5e-3 * 4.8e-3), c[0].sigma1[3], 1e-12, "sigma_1");
  EXPECT_NE(ErrorOf("displacement_m,force_N\n1e-5,1\n"), "no error");  // no tablet size given
}

TEST(Curves, BadInputIsNamedByFileLineAndColumn) {
  const std::string nan = ErrorOf("dLD,sigma1_MPa\n0.001,0.1\n0.002,nan\n");
  EXPECT_NE(nan.find(":3: column 'sigma1_MPa'"), std::string::npos) << nan;
  const std::string word = ErrorOf("dLD,sigma1_MPa\n0.001,0.1\n0.002,x1\n");
  EXPECT_NE(word.find("'x1' is not a number"), std::string::npos) << word;
  EXPECT_NE(ErrorOf("dLD,sigma1_MPa\n0.001,0.1\n0.002,0.2\n").find("at least 5"), std::string::npos);
  EXPECT_NE(ErrorOf("dLD,sigma1_MPa\n0.001,0.1\n0.003,0.2\n0.002,0.3\n0.004,0.2\n0.005,0.1\n").find("not increasing"),
            std::string::npos);
  EXPECT_NE(ErrorOf("x,y\n1,2\n").find("expected columns dLD,sigma1_MPa"), std::string::npos);
  EXPECT_NE(ErrorOf("dLD,sigma1_MPa\n0.001,0.1,7\n").find("3 cells; the header has 2"), std::string::npos);
  // Pa written into an MPa column: a peak of 8.4e5 "MPa" is refused.
  EXPECT_NE(ErrorOf("dLD,sigma1_MPa\n0.001,1e5\n0.002,4e5\n0.003,8.4e5\n0.004,5e5\n0.005,1e5\n").find("in Pa"),
            std::string::npos);
}

TEST(Curves, ReplicatesAreAveragedOnTheirCommonRange) {
  // Two straight lines y = x and y = 3x on overlapping ranges: on [0.2, 0.8] the mean is 2x and the
  // sample standard deviation sqrt(((x - 2x)^2 + (3x - 2x)^2) / 1) = sqrt(2) x.
  Curve a{"a", {0.0, 0.2, 0.4, 0.6, 0.8}, {0.0, 0.2, 0.4, 0.6, 0.8}};
  Curve b{"b", {0.2, 0.4, 0.6, 0.8, 1.0}, {0.6, 1.2, 1.8, 2.4, 3.0}};
  const CurveSet s = Resample({a, b}, 7);
  EXPECT_DOUBLE_EQ(s.grid.front(), 0.2);
  EXPECT_DOUBLE_EQ(s.grid.back(), 0.8);
  for (std::size_t k = 0; k < s.grid.size(); ++k) {
    ExpectRelNear(2.0 * s.grid[k], s.mean[k], 1e-12, "mean");
    ExpectRelNear(std::sqrt(2.0) * s.grid[k], s.sd[k], 1e-9, "sd");
  }
  EXPECT_THROW(Resample({Curve{"c", {0, 0.1, 0.2, 0.3, 0.4}, {0, 1, 2, 3, 4}}, Curve{"d", {1, 2, 3, 4, 5}, {0, 1, 2, 3, 4}}}),
               CurveError);
}

TEST(Curves, ASubsetOfTheReplicatesKeepsTheGridAndTakesItsOwnMeanAndSd) {
  // Three straight lines sigma = a x on [0, 1]: at x the subset {a = 1, a = 3} has mean 2x and sd
  // sqrt(2) x, whatever the third replicate is.
  std::vector<Curve> c;
  c.push_back({"slope 1", {0.0, 1.0}, {0.0, 1.0}});
  c.push_back({"slope 5", {0.0, 1.0}, {0.0, 5.0}});
  c.push_back({"slope 3", {0.0, 1.0}, {0.0, 3.0}});
  const CurveSet all = Resample(c, 5);
  const CurveSet s = Subset(all, {0, 2});
  ASSERT_EQ(s.grid, all.grid);
  ASSERT_EQ(s.replicates.size(), 2u);
  EXPECT_EQ(s.replicates[1].source, all.replicates[2].source);
  for (std::size_t k = 0; k < s.grid.size(); ++k) {
    EXPECT_NEAR(2.0 * s.grid[k], s.mean[k], 1e-12);
    EXPECT_NEAR(std::sqrt(2.0) * s.grid[k], s.sd[k], 1e-12);
  }
  EXPECT_THROW(Subset(all, {}), CurveError);
  EXPECT_THROW(Subset(all, {3}), std::out_of_range);
}

}  // namespace
}  // namespace agglofit::testing
