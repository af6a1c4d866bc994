#include "agglofit/calibration/curves.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/engine/input_file.h"
#include "csv_cells.h"

namespace agglofit::calibration {

namespace detail {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) {
    const auto a = cell.find_first_not_of(" \t\r"), b = cell.find_last_not_of(" \t\r");
    out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string Where(const std::string& path, std::size_t line, const std::string& column) {
  return path + ":" + std::to_string(line) + ": column '" + column + "'";
}

std::optional<double> WholeNumber(const std::string& text) {
  if (text.empty()) return std::nullopt;
  // strtod rather than stod: stod refuses a subnormal such as 1e-320 (strtod reports it with ERANGE),
  // which is the number written. Overflow gives +-HUGE_VAL, refused by the callers as not finite.
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || end != text.c_str() + text.size()) return std::nullopt;
  return v;
}

double ParseNumber(const std::string& text, const std::string& where) {
  const std::optional<double> v = WholeNumber(text);
  if (!v) throw CurveError(where + ": '" + engine::QuoteForMessage(text) + "' is not a number");
  if (!std::isfinite(*v)) throw CurveError(where + ": " + engine::QuoteForMessage(text) + " is not a finite number");
  return *v;
}

std::ifstream OpenCsvFile(const std::string& path) {
  std::ifstream in = engine::OpenInputFile<CurveError>(path);
  char head[4] = {};
  in.read(head, sizeof head);
  const std::string_view first(head, static_cast<std::size_t>(in.gcount()));
  if (const std::string why = engine::EncodingProblem(first); !why.empty()) throw CurveError(path + ": " + why);
  in.clear();
  // A UTF-8 byte-order mark (spreadsheets write one) is skipped, as the JSON reader skips it.
  in.seekg(first.substr(0, engine::kUtf8Bom.size()) == engine::kUtf8Bom ? engine::kUtf8Bom.size() : 0);
  return in;
}

bool SkippedRow(const std::string& line) {
  return line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r,") == std::string::npos;
}

}  // namespace detail

using namespace detail;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Tablet strengths are of order 0.1-10 MPa (the paper's 0.5-3 MPa at 153 MPa): a peak above this is
// a unit slip (kPa or Pa in an MPa column), not a strength.
constexpr double kMaxPeak = 100e6;  // [Pa]
// A curve read from a file, with the file line of each point.
struct ReadCurve {
  Curve curve;
  std::vector<std::size_t> lines;
};

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void CheckCurve(const ReadCurve& r, const std::string& path, std::vector<std::string>& warnings) {
  const Curve& c = r.curve;
  // "file:line (replicate a)": where point k was read.
  const std::string replicate = c.source.substr(path.size());
  auto at = [&](std::size_t k) { return path + ":" + std::to_string(r.lines[k]) + replicate; };
  if (c.dLD.size() < kMinCurveRows)
    throw CurveError(c.source + ": " + std::to_string(c.dLD.size()) + " data rows; at least " +
                     std::to_string(kMinCurveRows) + " are needed: " + kMinCurveRowsWhy);
  for (std::size_t k = 1; k < c.dLD.size(); ++k)
    if (!(c.dLD[k] > c.dLD[k - 1]))
      throw CurveError(at(k) + ": dL/D " + Num(c.dLD[k]) + " after " + Num(c.dLD[k - 1]) + " at line " +
                       std::to_string(r.lines[k - 1]) + "; expected dL/D to increase row by row (sort the rows; a mirrored or unloading part cannot be fitted)");
  const std::size_t peak = static_cast<std::size_t>(std::max_element(c.sigma1.begin(), c.sigma1.end()) - c.sigma1.begin());
  const std::string peak_is = "peak sigma_1 " + Num(c.sigma1[peak] / 1e6) + " MPa";
  if (!(c.sigma1[peak] > 0.0))
    throw CurveError(at(peak) + ": " + peak_is + "; expected a positive peak (a tension stress that rises above zero)");
  if (c.sigma1[peak] > kMaxPeak)
    throw CurveError(at(peak) + ": " + peak_is + "; expected at most " + Num(kMaxPeak / 1e6) +
                     " MPa (tablet strengths are 0.1-10 MPa): is the column in kPa or Pa while its name says MPa?");
  if (c.sigma1[peak] < 1e3) warnings.push_back(c.source + ": peak sigma_1 is only " + std::to_string(c.sigma1[peak] / 1e6) +
                                               " MPa; is the column in MPa x 1e-6 (or kPa)?");
  if (c.dLD.back() > 0.5) warnings.push_back(c.source + ": dL/D reaches " + std::to_string(c.dLD.back()) +
                                             "; is it in percent rather than a fraction?");
}

// dL/D is the platen displacement over the diameter: from 0 (the start of the test) to 1 at most.
void CheckStrain(double x, const std::string& where) {
  if (!(x >= 0.0 && x <= 1.0))
    throw CurveError(where + ": dL/D " + Num(x) +
                     "; expected in [0, 1] (the platen displacement over the tablet diameter: negative is a shifted "
                     "zero, above 1 more than the diameter, e.g. percent)");
}

}  // namespace

double Interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty()) return 0.0;
  if (x <= xs.front()) return ys.front();
  if (x >= xs.back()) return ys.back();
  const auto it = std::upper_bound(xs.begin(), xs.end(), x);
  const std::size_t k = static_cast<std::size_t>(it - xs.begin());
  const double t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
  return ys[k - 1] + t * (ys[k] - ys[k - 1]);
}

std::vector<Curve> ReadCurves(const std::string& path, const TabletSize& size, std::vector<std::string>& warnings) {
  std::ifstream in = OpenCsvFile(path);
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    header = SplitCsv(line);
    break;
  }
  if (header.empty()) throw CurveError(path + ": no header line");
  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  namespace col = curve_column;
  const int c_dld = column(col::kDLD), c_sig = column(col::kSigma1), c_disp = column(col::kDisplacement),
            c_force = column(col::kForce), c_rep = column(col::kReplicate);
  const bool direct = c_dld >= 0 && c_sig >= 0;
  const bool raw = c_disp >= 0 && c_force >= 0;
  if (!direct && !raw)
    throw CurveError(path + ":" + std::to_string(line_no) +
                     ": expected columns dLD,sigma1_MPa or displacement_m,force_N (and optionally replicate); got '" +
                     engine::QuoteForMessage(line) + "'");
  if (!direct && (size.radius_m <= 0.0 || size.thickness_m <= 0.0))
    throw CurveError(path + ": displacement_m,force_N needs the tablet radius and thickness (Eq. 1)");
  std::map<std::string, ReadCurve> by_label;
  std::vector<std::string> order;
  while (std::getline(in, line)) {
    ++line_no;
    if (SkippedRow(line)) continue;
    const std::vector<std::string> cells = SplitCsv(line);
    if (cells.size() != header.size())
      throw CurveError(path + ":" + std::to_string(line_no) + ": " + std::to_string(cells.size()) + " cells; the header has " +
                       std::to_string(header.size()));
    const std::string label = c_rep >= 0 ? cells[c_rep] : "";
    double x, y;
    if (direct) {
      const std::string where = Where(path, line_no, col::kDLD);
      x = ParseNumber(cells[c_dld], where);
      CheckStrain(x, where);
      y = 1e6 * ParseNumber(cells[c_sig], Where(path, line_no, col::kSigma1));
    } else {
      const std::string where = Where(path, line_no, col::kDisplacement);
      x = ParseNumber(cells[c_disp], where) / (2.0 * size.radius_m);
      CheckStrain(x, where);
      y = ParseNumber(cells[c_force], Where(path, line_no, col::kForce)) / (kPi * size.radius_m * size.thickness_m);
    }
    if (!by_label.count(label)) {
      order.push_back(label);
      by_label[label].curve.source = path + (label.empty() ? "" : " (replicate " + engine::QuoteForMessage(label) + ")");
    }
    ReadCurve& r = by_label[label];
    r.curve.dLD.push_back(x);
    r.curve.sigma1.push_back(y);
    r.lines.push_back(line_no);
  }
  if (order.empty()) throw CurveError(path + ": no data rows");
  // Every replicate is checked before any is returned: a fit must not start on part of the data.
  for (const std::string& l : order) CheckCurve(by_label[l], path, warnings);
  std::vector<Curve> out;
  for (const std::string& l : order) out.push_back(std::move(by_label[l].curve));
  return out;
}

namespace {

// The mean and sample sd over the replicates at each grid point, from on_grid.
void SetMeanAndSd(CurveSet& s) {
  const double n = static_cast<double>(s.on_grid.size());
  s.mean.assign(s.grid.size(), 0.0);
  s.sd.assign(s.grid.size(), 0.0);
  for (std::size_t k = 0; k < s.grid.size(); ++k) {
    double sum = 0.0, sum2 = 0.0;
    for (const std::vector<double>& c : s.on_grid) {
      sum += c[k];
      sum2 += c[k] * c[k];
    }
    const double mean = sum / n;
    s.mean[k] = mean;
    s.sd[k] = n > 1 ? std::sqrt(std::max(0.0, (sum2 - n * mean * mean) / (n - 1))) : 0.0;
  }
}

}  // namespace

CurveSet Resample(std::vector<Curve> replicates, std::size_t points) {
  CurveSet s;
  s.replicates = std::move(replicates);
  if (s.replicates.empty()) throw CurveError("no curves given");
  double lo = -1e300, hi = 1e300;
  for (const Curve& c : s.replicates) {
    lo = std::max(lo, c.dLD.front());
    hi = std::min(hi, c.dLD.back());
  }
  if (!(hi > lo)) throw CurveError("the replicates share no dL/D range; they cannot be averaged");
  s.on_grid.resize(s.replicates.size());
  for (std::size_t k = 0; k < points; ++k) {
    const double x = lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(points - 1);
    s.grid.push_back(x);
    for (std::size_t r = 0; r < s.replicates.size(); ++r)
      s.on_grid[r].push_back(Interpolate(s.replicates[r].dLD, s.replicates[r].sigma1, x));
  }
  SetMeanAndSd(s);
  return s;
}

CurveSet Subset(const CurveSet& set, const std::vector<std::size_t>& replicates) {
  if (replicates.empty()) throw CurveError("a subset of the replicates needs at least one");
  CurveSet s;
  s.grid = set.grid;
  for (std::size_t r : replicates) {
    if (r >= set.replicates.size()) throw std::out_of_range("Subset: replicate index out of range");
    s.replicates.push_back(set.replicates[r]);
    s.on_grid.push_back(set.on_grid[r]);
  }
  SetMeanAndSd(s);
  return s;
}

}  // namespace agglofit::calibration
