#pragma once
// Lab (or synthetic) curves of diametral compression, sigma_1(dL/D), read from CSV.
//
// Accepted columns (header line first, comma separated, '#' comment lines allowed before it):
//   dLD, sigma1_MPa                      the tension stress directly, or
//   displacement_m, force_N              platen displacement and force, converted by Eq. 1,
//                                        sigma_1 = P / (pi R t), dL/D = displacement / (2 R), with the
//                                        tablet radius R and thickness t given by the caller;
//   replicate (optional)                 a label: rows with the same label are one replicate.
// Replicates (from one file or several) are resampled onto a common dL/D grid (their overlap), with
// the mean and standard deviation at each grid point.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace agglofit::calibration {

class CurveError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Curve {
  std::string source;  // file (and replicate label)
  std::vector<double> dLD;
  std::vector<double> sigma1;  // [Pa]
};

struct TabletSize {
  double radius_m = 0.0;     // for displacement/force files
  double thickness_m = 0.0;
};

// The fewest data rows a curve may have, and why.
inline constexpr std::size_t kMinCurveRows = 20;
inline constexpr const char* kMinCurveRowsWhy =
    "the fit compares the curves on a grid of 60 points and the breakage mode measures drops over 0.005 of dL/D; "
    "with fewer rows both read straight lines drawn between a handful of points, and the fit's 1-sigma would count "
    "those interpolated points as data";

// Reads every replicate of one file; throws CurveError naming the file, line, column and value for a
// bad cell and for a curve that cannot be fitted: fewer than kMinCurveRows rows, dL/D outside [0, 1]
// or not increasing, a peak sigma_1 <= 0 or above 100 MPa (a unit slip). Only a regular file is read;
// a UTF-8 byte-order mark is skipped. Warnings (e.g. a suspicious magnitude) are appended to `warnings`.
std::vector<Curve> ReadCurves(const std::string& path, const TabletSize& size, std::vector<std::string>& warnings);

struct CurveSet {
  std::vector<Curve> replicates;
  std::vector<double> grid;    // dL/D
  std::vector<double> mean;    // [Pa]
  std::vector<double> sd;      // [Pa], 0 with a single replicate
  std::vector<std::vector<double>> on_grid;  // [Pa], each replicate at the grid points
};

// Resamples the replicates onto `points` evenly spaced dL/D values over the range they all cover.
CurveSet Resample(std::vector<Curve> replicates, std::size_t points = 60);

// The replicates listed (indices into set.replicates) on set's grid, with their own mean and sd.
CurveSet Subset(const CurveSet& set, const std::vector<std::size_t>& replicates);

// Linear interpolation of a curve at x (x inside the curve's range; clamps outside).
double Interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x);

}  // namespace agglofit::calibration
