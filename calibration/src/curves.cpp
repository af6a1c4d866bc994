#include "agglofit/calibration/curves.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "agglofit/calibration/curve_csv.h"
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
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used == 0 || used != text.size()) return std::nullopt;
  return v;
}

double ParseNumber(const std::string& text, const std::string& where) {
  const std::optional<double> v = WholeNumber(text);
  if (!v) throw CurveError(where + ": '" + text + "' is not a number");
  if (!std::isfinite(*v)) throw CurveError(where + ": " + text + " is not a finite number");
  return *v;
}

bool SkippedRow(const std::string& line) {
  return line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r,") == std::string::npos;
}

}  // namespace detail

using namespace detail;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMinPoints = 5;

void CheckCurve(const Curve& c, const std::string& path, std::vector<std::string>& warnings) {
  if (c.dLD.size() < kMinPoints)
    throw CurveError(c.source + ": " + std::to_string(c.dLD.size()) + " points; at least " + std::to_string(kMinPoints) +
                     " are needed");
  for (std::size_t k = 1; k < c.dLD.size(); ++k)
    if (!(c.dLD[k] > c.dLD[k - 1])) {
      std::ostringstream m;
      m << c.source << ": dL/D is not increasing at point " << k + 1 << " (" << c.dLD[k - 1] << " then " << c.dLD[k]
        << "); sort the rows or remove the unloading part";
      throw CurveError(m.str());
    }
  const double peak = *std::max_element(c.sigma1.begin(), c.sigma1.end());
  // Tablet strengths are of order 0.1-10 MPa: a peak of more than 1000 "MPa" is a unit slip.
  if (peak > 1e9)
    throw CurveError(c.source + ": peak sigma_1 " + std::to_string(peak / 1e6) +
                     " MPa is not a tablet strength; is the column in Pa while its name says MPa?");
  if (peak < 1e3) warnings.push_back(c.source + ": peak sigma_1 is only " + std::to_string(peak / 1e6) +
                                     " MPa; is the column in MPa x 1e-6 (or kPa)?");
  if (c.dLD.back() > 0.5) warnings.push_back(c.source + ": dL/D reaches " + std::to_string(c.dLD.back()) +
                                             "; is it in percent rather than a fraction?");
  (void)path;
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
  std::ifstream in(path);
  if (!in) throw CurveError(path + ": cannot open");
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
                     line + "'");
  if (!direct && (size.radius_m <= 0.0 || size.thickness_m <= 0.0))
    throw CurveError(path + ": displacement_m,force_N needs the tablet radius and thickness (Eq. 1)");
  std::map<std::string, Curve> by_label;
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
      x = ParseNumber(cells[c_dld], Where(path, line_no, col::kDLD));
      y = 1e6 * ParseNumber(cells[c_sig], Where(path, line_no, col::kSigma1));
    } else {
      x = ParseNumber(cells[c_disp], Where(path, line_no, col::kDisplacement)) / (2.0 * size.radius_m);
      y = ParseNumber(cells[c_force], Where(path, line_no, col::kForce)) / (kPi * size.radius_m * size.thickness_m);
    }
    if (!by_label.count(label)) {
      order.push_back(label);
      by_label[label].source = path + (label.empty() ? "" : " (replicate " + label + ")");
    }
    by_label[label].dLD.push_back(x);
    by_label[label].sigma1.push_back(y);
  }
  std::vector<Curve> out;
  for (const std::string& l : order) {
    CheckCurve(by_label[l], path, warnings);
    out.push_back(std::move(by_label[l]));
  }
  if (out.empty()) throw CurveError(path + ": no data rows");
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
