#pragma once
// The curve CSV files, in one place: the names (with their units) of the columns that curve files
// carry, the writer of simulated curves (simulate's curve.csv, synth's twin replicates) and the one
// conversion of the diametral stage's rows into the Curve that the objective, the classifier and the
// commands use. The readers (ReadCurves, ReadSimulationExtras) look the columns up by these names.
#include <ostream>
#include <string>
#include <vector>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::calibration::curve_column {

inline constexpr char kDLD[] = "dLD";                                   // dL/D [-]
inline constexpr char kSigma1[] = "sigma1_MPa";                         // sigma_1 = P / (pi R t), Eq. 1 [MPa]
inline constexpr char kDisplacement[] = "displacement_m";              // platen displacement [m]
inline constexpr char kForce[] = "force_N";                             // platen force [N]
inline constexpr char kReplicate[] = "replicate";                       // a label: one replicate per label
inline constexpr char kBreakRate[] = "break_rate_norm";                 // Delta N / Delta L_0 * D / N_0, Fig. 11c [-]
inline constexpr char kKineticEnergyRatio[] = "kinetic_energy_ratio";  // E_k / E_k,0, Fig. 11d [-]

}  // namespace agglofit::calibration::curve_column

namespace agglofit::calibration {

// One column of a simulated curve file: its name (unit included) and how a row prints in it.
struct CurveColumn {
  const char* name;
  void (*write)(std::ostream& out, const protocol::CurveRow& row);
};

// Every column of the diametral stage's record, in the order of simulate's curve.csv.
const std::vector<CurveColumn>& SimulatedCurveColumns();
// A synthetic twin: the two columns of a lab curve and the two the classifier reads (Fig. 11c-d).
const std::vector<CurveColumn>& TwinCurveColumns();

// The header line and one line per row, numbers with 9 significant digits.
void WriteCurveRows(std::ostream& out, const std::vector<protocol::CurveRow>& rows,
                    const std::vector<CurveColumn>& columns);

// The diametral stage's rows as sigma_1(dL/D) [Pa] with the per-row extras the classifier reads.
SimulatedCurve FromCurveRows(const std::vector<protocol::CurveRow>& rows, std::string source);

}  // namespace agglofit::calibration
