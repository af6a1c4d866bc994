#include "agglofit/calibration/curve_csv.h"

namespace agglofit::calibration {

using protocol::CurveRow;

namespace {

// Stresses in MPa, everything else in the SI unit its column name gives.
const CurveColumn kDLDColumn{curve_column::kDLD, [](std::ostream& s, const CurveRow& r) { s << r.dLD; }};
const CurveColumn kSigma1Column{curve_column::kSigma1, [](std::ostream& s, const CurveRow& r) { s << r.sigma1 / 1e6; }};
const CurveColumn kBreakRateColumn{curve_column::kBreakRate, [](std::ostream& s, const CurveRow& r) { s << r.break_rate; }};
const CurveColumn kKineticEnergyRatioColumn{curve_column::kKineticEnergyRatio,
                                            [](std::ostream& s, const CurveRow& r) { s << r.kinetic_energy_ratio; }};

}  // namespace

const std::vector<CurveColumn>& SimulatedCurveColumns() {
  static const std::vector<CurveColumn> columns = {
      kDLDColumn,
      kSigma1Column,
      {"force_top_N", [](std::ostream& s, const CurveRow& r) { s << r.force_top; }},
      {"force_bottom_N", [](std::ostream& s, const CurveRow& r) { s << r.force_bottom; }},
      {"bonds_intact", [](std::ostream& s, const CurveRow& r) { s << r.bonds_intact; }},
      {"bonds_broken", [](std::ostream& s, const CurveRow& r) { s << r.bonds_broken; }},
      {"tension_breaks", [](std::ostream& s, const CurveRow& r) { s << r.tension_breaks; }},
      {"shear_breaks", [](std::ostream& s, const CurveRow& r) { s << r.shear_breaks; }},
      kBreakRateColumn,
      {"kinetic_energy_J", [](std::ostream& s, const CurveRow& r) { s << r.kinetic_energy; }},
      kKineticEnergyRatioColumn,
      {"mean_abs_fn_N", [](std::ostream& s, const CurveRow& r) { s << r.mean_abs_fn; }},
      {"CN", [](std::ostream& s, const CurveRow& r) { s << r.coordination; }},
      {"BCN", [](std::ostream& s, const CurveRow& r) { s << r.bond_coordination; }},
      {"step", [](std::ostream& s, const CurveRow& r) { s << r.step; }},
      {"time_s", [](std::ostream& s, const CurveRow& r) { s << r.time; }},
  };
  return columns;
}

const std::vector<CurveColumn>& TwinCurveColumns() {
  static const std::vector<CurveColumn> columns = {kDLDColumn, kSigma1Column, kBreakRateColumn,
                                                   kKineticEnergyRatioColumn};
  return columns;
}

void WriteCurveRows(std::ostream& out, const std::vector<CurveRow>& rows, const std::vector<CurveColumn>& columns) {
  out.precision(9);
  for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << columns[c].name;
  out << '\n';
  for (const CurveRow& row : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      if (c) out << ',';
      columns[c].write(out, row);
    }
    out << '\n';
  }
}

SimulatedCurve FromCurveRows(const std::vector<CurveRow>& rows, std::string source) {
  SimulatedCurve s{{std::move(source), {}, {}}, {}};
  for (const CurveRow& row : rows) {
    s.curve.dLD.push_back(row.dLD);
    s.curve.sigma1.push_back(row.sigma1);
    s.extras.break_rate_norm.push_back(row.break_rate);
    s.extras.kinetic_energy_ratio.push_back(row.kinetic_energy_ratio);
  }
  return s;
}

}  // namespace agglofit::calibration
