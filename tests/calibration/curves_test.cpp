// Reading and averaging sigma_1(dL/D) curves: formats, Eq. 1 conversion, replicate statistics, errors.
#include <filesystem>
#include <fstream>
#include <sstream>

#include <sys/stat.h>
#include <unistd.h>

#include "agglofit/calibration/curves.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using namespace agglofit::calibration;

std::string ErrorOfFile(const std::string& path, const TabletSize& size = {}) {
  std::vector<std::string> warnings;
  try {
    ReadCurves(path, size, warnings);
  } catch (const CurveError& e) {
    return e.what();
  }
  return "no error";
}

std::string ErrorOf(const std::string& text, const TabletSize& size = {}) {
  return ErrorOfFile(WriteScratchFile("bad.csv", text), size);
}

// A triangle: sigma_1 rises by 0.1 MPa per row to 1 MPa at row 10 (dL/D 0.010) and falls as fast,
// `rows` rows from dL/D 0.001 in steps of 0.001 (kMinCurveRows rows: 20, to dL/D 0.020).
std::string Triangle(std::size_t rows = kMinCurveRows) {
  std::ostringstream s;
  for (std::size_t k = 1; k <= rows; ++k) s << 0.001 * k << "," << 0.1 * (k <= 10 ? k : 20.0 - k) << "\n";
  return s.str();
}
const std::string kHeader = "dLD,sigma1_MPa\n";

// The error message, or "no error", for a triangle whose data row `row` (1-based; file line row + 1)
// is replaced by `replacement`.
std::string ErrorWithRow(std::size_t row, const std::string& replacement) {
  std::istringstream in(Triangle());
  std::string text = kHeader, line;
  for (std::size_t k = 1; std::getline(in, line); ++k) text += (k == row ? replacement : line) + "\n";
  return ErrorOf(text);
}


TEST(Curves, ReadsTensionStressInMPaWithCommentsAndReplicates) {
  // Two replicates of 20 rows (the reader's minimum): a rises to 0.3 MPa at row 10, b to twice that.
  std::ostringstream text;
  text << "# a comment\ndLD,sigma1_MPa,replicate\n";
  for (const char* label : {"a", "b"})
    for (int k = 1; k <= 20; ++k)
      text << 0.001 * k << "," << (label[0] == 'a' ? 1.0 : 2.0) * 0.03 * (k <= 10 ? k : 20 - k + 1) << "," << label << "\n";
  const std::string path = WriteScratchFile("ok.csv", text.str());
  std::vector<std::string> warnings;
  const std::vector<Curve> c = ReadCurves(path, {}, warnings);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_DOUBLE_EQ(c[0].sigma1[9], 0.3e6);  // stored in Pa
  EXPECT_DOUBLE_EQ(c[1].sigma1[9], 0.6e6);
  EXPECT_DOUBLE_EQ(c[1].dLD[4], 0.005);
  EXPECT_TRUE(warnings.empty());
}

TEST(Curves, DisplacementAndForceAreConvertedByEquationOne) {
  // sigma_1 = P / (pi R t), dL/D = displacement / (2 R): with R = 5 mm, t = 4.8 mm (the lab tablets)
  // 100 N gives 100 / (pi 5e-3 4.8e-3) = 1.3263 MPa, and 0.1 mm gives dL/D = 0.01.
  std::ostringstream text;
  text << "displacement_m,force_N\n";
  for (int k = 1; k <= 20; ++k) text << 1e-5 * k << "," << 10.0 * (k <= 10 ? k : 20 - k) << "\n";
  const std::string path = WriteScratchFile("raw.csv", text.str());
  std::vector<std::string> warnings;
  const std::vector<Curve> c = ReadCurves(path, {5e-3, 4.8e-3}, warnings);
  ExpectRelNear(0.01, c[0].dLD[9], 1e-12, "dL/D");
  ExpectRelNear(100.0 / (kPi * 5e-3 * 4.8e-3), c[0].sigma1[9], 1e-12, "sigma_1");
  EXPECT_NE(ErrorOf("displacement_m,force_N\n1e-5,1\n"), "no error");  // no tablet size given
}

TEST(Curves, BadInputIsNamedByFileLineAndColumn) {
  const std::string nan = ErrorWithRow(2, "0.002,nan");
  EXPECT_NE(nan.find(":3: column 'sigma1_MPa'"), std::string::npos) << nan;
  const std::string word = ErrorWithRow(2, "0.002,x1");
  EXPECT_NE(word.find("'x1' is not a number"), std::string::npos) << word;
  EXPECT_NE(ErrorOf("x,y\n1,2\n").find("expected columns dLD,sigma1_MPa"), std::string::npos);
  EXPECT_NE(ErrorOf("dLD,sigma1_MPa\n0.001,0.1,7\n").find("3 cells; the header has 2"), std::string::npos);
}

// The hard errors of a curve that reads but cannot be fitted: each names the file, the line, the value
// and what was expected.
TEST(Curves, TooFewRowsAreRefusedWithTheMinimumAndWhy) {
  const std::string e = ErrorOf(kHeader + Triangle(kMinCurveRows - 1));
  EXPECT_NE(e.find(std::to_string(kMinCurveRows - 1) + " data rows; at least " + std::to_string(kMinCurveRows)),
            std::string::npos) << e;
  EXPECT_NE(e.find("grid of 60 points"), std::string::npos) << e;  // the reason
  EXPECT_EQ(ErrorOf(kHeader + Triangle(kMinCurveRows)), "no error");
}

TEST(Curves, APeakThatIsNotPositiveIsRefused) {
  std::string zeros = kHeader, negative = kHeader;
  for (int k = 1; k <= 20; ++k) {
    zeros += std::to_string(0.001 * k) + ",0\n";
    negative += std::to_string(0.001 * k) + "," + std::to_string(-0.01 * k) + "\n";
  }
  const std::string z = ErrorOf(zeros), n = ErrorOf(negative);
  EXPECT_NE(z.find("bad.csv:2: peak sigma_1 0 MPa; expected a positive peak"), std::string::npos) << z;
  // The largest of -0.01 k is -0.01, on the first data row (line 2).
  EXPECT_NE(n.find("bad.csv:2: peak sigma_1 -0.01 MPa; expected a positive peak"), std::string::npos) << n;
}

TEST(Curves, APeakAbove100MPaIsAUnitSlip) {
  // kPa written into the MPa column: the triangle's 1 MPa peak reads as 1000 "MPa"; 345 "MPa" as well.
  const std::string kpa = ErrorWithRow(10, "0.010,345");
  EXPECT_NE(kpa.find("bad.csv:11: peak sigma_1 345 MPa; expected at most 100 MPa"), std::string::npos) << kpa;
  EXPECT_NE(kpa.find("kPa"), std::string::npos) << kpa;
  EXPECT_EQ(ErrorWithRow(10, "0.010,99"), "no error");  // a strong tablet, not a slip
}

TEST(Curves, StrainOutsideZeroToOneIsRefused) {
  const std::string shifted = ErrorWithRow(1, "-0.001,0.1");
  EXPECT_NE(shifted.find("bad.csv:2: column 'dLD': dL/D -0.001; expected in [0, 1]"), std::string::npos) << shifted;
  const std::string percent = ErrorWithRow(20, "2,0.1");
  EXPECT_NE(percent.find("bad.csv:21: column 'dLD': dL/D 2; expected in [0, 1]"), std::string::npos) << percent;
  // From displacements: 2 mm on a tablet of radius 0.5 mm is dL/D 2.
  const std::string raw = ErrorOf("displacement_m,force_N\n2e-3,1\n", {5e-4, 1e-3});
  EXPECT_NE(raw.find("bad.csv:2: column 'displacement_m': dL/D 2; expected in [0, 1]"), std::string::npos) << raw;
}

TEST(Curves, MirroredOrShuffledStrainIsRefusedNamingBothLines) {
  // Rows 4 and 5 swapped (lines 5 and 6 of the file): 0.005 then 0.004.
  const std::string swapped = ErrorOf(kHeader + "0.001,0.1\n0.002,0.2\n0.003,0.3\n0.005,0.5\n0.004,0.4\n" +
                                      Triangle().substr(Triangle().find("0.006")));
  EXPECT_NE(swapped.find("bad.csv:6: dL/D 0.004 after 0.005 at line 5; expected dL/D to increase"), std::string::npos)
      << swapped;
  const std::string repeated = ErrorWithRow(5, "0.004,0.4");
  EXPECT_NE(repeated.find("bad.csv:6: dL/D 0.004 after 0.004 at line 5"), std::string::npos) << repeated;
  // Mirrored: the triangle read backwards.
  std::istringstream in(Triangle());
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.insert(lines.begin(), l);
  std::string mirrored = kHeader;
  for (const std::string& l : lines) mirrored += l + "\n";
  const std::string m = ErrorOf(mirrored);
  EXPECT_NE(m.find("bad.csv:3: dL/D 0.019 after 0.02 at line 2"), std::string::npos) << m;
}

TEST(Curves, ASubnormalIsTheNumberItIs) {
  std::vector<std::string> warnings;
  const std::string path = WriteScratchFile("subnormal.csv", kHeader + Triangle() + "0.021,1e-320\n");
  const std::vector<Curve> c = ReadCurves(path, {}, warnings);
  EXPECT_EQ(c[0].sigma1.back(), 1e6 * 1e-320);
  const std::string huge = ErrorWithRow(3, "0.003,1e999");
  EXPECT_NE(huge.find(":4: column 'sigma1_MPa': 1e999 is not a finite number"), std::string::npos) << huge;
}

TEST(Curves, AUtf8ByteOrderMarkIsSkippedAndUtf16IsNamed) {
  std::vector<std::string> warnings;
  const std::vector<Curve> c = ReadCurves(WriteScratchFile("bom.csv", "\xEF\xBB\xBF" + kHeader + Triangle()), {}, warnings);
  EXPECT_EQ(c[0].dLD.size(), kMinCurveRows);
  const std::string utf16 = ErrorOf(std::string("\xFF\xFE" "d\0L\0D\0", 8));
  EXPECT_NE(utf16.find("bad.csv: is UTF-16"), std::string::npos) << utf16;
}

TEST(Curves, QuotedValuesAreShortAndPrintable) {
  // A one-line file of 1 MB: the message quotes at most 200 characters of it.
  const std::string e = ErrorOf(std::string(1000000, 'x') + "\n");
  EXPECT_LT(e.size(), 600u) << e.substr(0, 600);
  EXPECT_NE(e.find("(999800 more bytes)"), std::string::npos) << e.substr(0, 600);
  // Binary bytes in a cell come back escaped.
  const std::string b = ErrorWithRow(2, std::string("0.002,\x01\xFF", 8));
  EXPECT_NE(b.find("'\\x01\\xFF' is not a number"), std::string::npos) << b;
}

TEST(Curves, OnlyARegularFileIsReadAndCannotOpenSaysWhy) {
  const std::string missing = ErrorOfFile(ScratchPath("missing.csv"));
  EXPECT_NE(missing.find("missing.csv: cannot open: No such file or directory"), std::string::npos) << missing;
  const std::string dir = ScratchPath("dir.csv");
  std::filesystem::create_directories(dir);
  const std::string d = ErrorOfFile(dir);
  EXPECT_NE(d.find("dir.csv: is a directory; expected a regular file"), std::string::npos) << d;
  // A FIFO nobody writes to: opening it would block for ever.
  const std::string fifo = ScratchPath("fifo.csv");
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const std::string f = ErrorOfFile(fifo);
  EXPECT_NE(f.find("fifo.csv: is a FIFO (named pipe); expected a regular file"), std::string::npos) << f;
  std::filesystem::remove(fifo);
  std::filesystem::remove(dir);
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
