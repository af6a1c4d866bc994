#pragma once
// Breakage mode of a diametral-compression curve sigma_1(dL/D): brittle, semi-brittle or ductile.
//
// What the modes look like (Horabik et al. 2020, Sec. 1, 4.1.3-4.1.6, Fig. 6, 7, 9, 11):
//   brittle       "a sharp peak", "a sudden drop of sigma_1 after approaching the peak stress"; the
//                 rise is close to linear (no plastic strain before failure); one tension crack; the
//                 kinetic energy of the particles jumps at the peak (Fig. 11d).
//   semi-brittle  "a round force-displacement response", "a round and slowly flattening sigma_1(dL/D)
//                 with a clear maximum", then a gradual fall; the bond-break rate has a maximum
//                 (Fig. 11c) and the kinetic energy rises from the peak on, but less abruptly.
//   ductile       "a growing range of the deformation dL/D with a constant value of sigma_1" (a
//                 plateau) or a rise that never turns over; the break rate is almost constant and
//                 the kinetic energy grows slowly (Fig. 11c-d).
// The paper finds a clear transition between ductile and semi-brittle (a sigma_c/E_b threshold, Fig. 7b,
// 8b) and "no clear threshold" between semi-brittle and brittle: the two alternate for E_b/E between
// 0.12 and 0.2. The rule below mirrors that: one decision "did the tablet fail?" (ductile or not) and,
// for a failed tablet, one decision "how abruptly?" (brittle or semi-brittle), each a margin turned into a
// probability by a logistic function:
//   P(fail) = L(g m_fail),  P(brittle | fail) = L(g m_brittle),  L(z) = 1 / (1 + exp(-z)),
//   P(brittle) = P(fail) P(brittle | fail),  P(semi-brittle) = P(fail) (1 - P(brittle | fail)),
//   P(ductile) = 1 - P(fail),
// so the three sum to one. Each margin is the mean of a few feature terms (f - threshold) / scale,
// clamped to [-2, 2] so that no single feature decides alone; the thresholds and scales are in
// BreakageRule with the reasons for their values.
//
// The features are measured on the curve lightly smoothed by a moving average over
// +-smoothing_half_width of dL/D (simulated curves carry particle-scale noise of a few per cent; lab
// curves are logged densely). Stresses are fractions of the peak and strains are in dL/D, so the rule
// does not depend on the tablet's strength or size.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::calibration {

enum class BreakageMode { kBrittle, kSemiBrittle, kDuctile };

std::string_view ToString(BreakageMode mode);  // "brittle", "semi-brittle", "ductile"

// Per-row simulation outputs (the columns of the curve.csv written by `agglofit simulate`), one value per
// curve point. Empty vectors mean "not available" (a lab curve).
struct SimulationExtras {
  std::vector<double> break_rate_norm;       // Delta N / Delta L_0 * D / N_0, Fig. 11c [-]
  std::vector<double> kinetic_energy_ratio;  // E_k / E_k,0, Fig. 11d [-]
};

// A curve of the diametral stage, as the classifier reads it: sigma_1(dL/D) and the per-row extras.
struct SimulatedCurve {
  Curve curve;
  SimulationExtras extras;
};
// FromCurveRows (curve_csv.h) makes one from the diametral stage's rows.

// Thresholds and scales of the rule. The values were set on the simulated Fig. 11 curves (E_b 400, 200
// and 25 MPa) and on analytic shapes, and are justified by the mode descriptions above.
struct BreakageRule {
  double smoothing_half_width = 0.0005;  // [dL/D]; 1/10 of the drop window, so a step stays a step
  double drop_window = 0.005;            // [dL/D]; the strain window of the drop features
  double tangent_window = 0.002;         // [dL/D]; the chord length of the initial-tangent estimate
  double energy_window = 0.01;           // [dL/D]; the windows before and after the peak for E_k
  double break_rate_half_width = 0.001;  // [dL/D]; the break rate is counted in whole bonds: smooth more
  double end_window = 0.001;             // a peak this close to the end of the record is "at the end"

  // -- did the tablet fail? (ductile vs. the others)
  // A fall of 10 % of the peak within 0.005 of dL/D is a fracture: the Fig. 11 failing curves fall by
  // ~30 % in that window, a ductile plateau by less than the noise (~2 %).
  double failure_drop = 0.10, failure_drop_scale = 0.05;
  // The rounded tops of the failing curves stay above 90 % of the peak over ~0.01 of dL/D; a plateau
  // twice as long is the "growing range of deformation at constant sigma_1" of a ductile tablet.
  double plateau_length = 0.02, plateau_length_scale = 0.005;  // [dL/D]
  // A simulated tablet that fails breaks more than 1 % of its bonds per 0.01 of dL/D at the peak of the
  // break rate (Fig. 11 brittle and semi-brittle: ~6 %); the ductile one breaks almost none.
  double failure_break_rate = 1.0, failure_break_rate_scale = 0.5;
  // A record whose stress still rises at its end has not failed, but it only speaks for ductility when
  // it goes well past the failure strains of brittle and semi-brittle tablets (dL/D 0.02-0.03).
  double conclusive_record = 0.05;  // [dL/D]

  // -- how abruptly? (brittle vs. semi-brittle)
  // Steepest fall: brittle 0.35, semi-brittle 0.27 of the peak per 0.005 (Fig. 11 twins); the
  // threshold sits between them and the scale is about their half difference.
  double brittle_drop = 0.31, brittle_drop_scale = 0.05;
  // Fall rate from 90 % to 60 % of the peak, per 0.005 of dL/D: the brittle fall is concentrated
  // (0.40), the semi-brittle one spread out (0.23).
  double brittle_fall_rate = 0.30, brittle_fall_rate_scale = 0.08;
  // Peak roundness (1 for a linear rise up to a sharp peak): brittle 2.3, semi-brittle 3.6.
  double brittle_roundness = 2.9, brittle_roundness_scale = 0.6;
  // Kinetic-energy jump (extra ln-growth of E_k in the 0.01 after the peak over the 0.01 before):
  // brittle 0.8 (a burst of released elastic energy), semi-brittle 0.0 (E_k already rising).
  double brittle_energy_jump = 0.35, brittle_energy_jump_scale = 0.3;

  double gain = 2.0;  // logistic gain g: a margin of 1 gives 0.88, the clamp of 2 gives 0.98
};

// What the rule looks at. Fractions are of the (smoothed) peak stress; strains are in dL/D.
struct BreakageFeatures {
  double peak_Pa = 0.0;          // smoothed peak sigma_1 [Pa]
  double peak_dLD = 0.0;         // where it is
  double record_end_dLD = 0.0;   // the last dL/D of the record
  // The peak is at the end of the record: the stress still rises, nothing has failed yet (ductile-like).
  bool peak_at_end = false;
  // Fraction of the peak lost within drop_window after the peak. Reported, not scored: for a flat top
  // the peak's position is set by noise, and a brittle tablet may hold its peak before it cracks.
  double drop_after_peak = 0.0;
  // Steepest post-peak fall: the largest loss within drop_window anywhere after the peak, as a fraction of
  // the peak. A crack shows as a large loss in a short strain window.
  double steepest_drop = 0.0;
  // Fraction of the peak per drop_window while the stress falls from 90 % to 60 % of the peak (the first
  // such fall after the peak); absent when the record does not fall to 60 %. It measures how
  // concentrated the fall is, independently of how long the peak was held.
  std::optional<double> fall_rate;
  // dL/D width of the band around the peak where sigma_1 >= 90 % of the peak (on both sides of the
  // peak, since for a flat top the argmax is arbitrary). Long = plateau = ductile.
  double plateau_length = 0.0;
  // Pre-peak non-linearity at the top: the dL/D the rise takes from 90 % of the peak to the peak, over
  // what a straight rise at the steepest pre-peak tangent would take (0.1 peak / tangent). 1 for a
  // linear rise to a sharp peak; larger for a rounded top.
  double peak_roundness = 1.0;
  // Secant modulus at the peak over the steepest pre-peak tangent modulus: 1 for a linear rise; lower
  // for a rise that softens before the peak (or that starts with a seating toe).
  double secant_to_tangent = 1.0;
  // Post-peak to pre-peak area under sigma_1(dL/D) (work per unit volume after vs. before the peak).
  // Reported, not scored: it depends on where the record was stopped.
  double energy_ratio = 0.0;
  // -- simulated curves only
  std::optional<double> break_rate_peak;       // maximum of the smoothed break rate [-]
  // Break-rate peak over its mean between the first and the last break: a sharp failure event (> 1) vs.
  // the almost constant rate of ductile flow (~1). Reported: with 5000 particles it separates brittle
  // from semi-brittle too weakly (2.1 vs 1.8) to be scored.
  std::optional<double> break_rate_sharpness;
  // ln[E_k(peak + w) / E_k(peak)] - ln[E_k(peak) / E_k(peak - w)], w = energy_window: how much faster
  // the kinetic energy grows after the peak than before it. Absent without a full window on both sides.
  std::optional<double> kinetic_energy_jump;
};

struct BreakageClassification {
  BreakageMode mode = BreakageMode::kDuctile;  // the most probable
  double p_brittle = 0.0, p_semi_brittle = 0.0, p_ductile = 0.0;
  double failure_margin = 0.0;     // > 0: the tablet failed
  double brittleness_margin = 0.0; // > 0: abruptly (brittle), < 0: gradually (semi-brittle)
  // False when the record stops, still rising, before conclusive_record: "ductile" is then a lean, not
  // a finding.
  bool conclusive = true;
  BreakageFeatures features;
};

// The mode of one material or parameter set from the curves of several of its tablets (lab replicates,
// or packings of a simulation): the mean of their probabilities, a soft vote. Where brittle and
// semi-brittle are close, one tablet's call can flip with its packing (README: the Fig. 11 sets on
// several packings); the mean over tablets is the call for the material. Throws invalid_argument if empty.
struct EnsembleClassification {
  BreakageMode mode = BreakageMode::kDuctile;  // the most probable
  double p_brittle = 0.0, p_semi_brittle = 0.0, p_ductile = 0.0;
  std::size_t curves = 0;
};
EnsembleClassification CombineClassifications(const std::vector<BreakageClassification>& each);

// Throws CurveError for a curve with fewer than 3 points, unsorted dL/D, a non-positive peak, or extras
// whose length differs from the curve's.
BreakageFeatures MeasureBreakageFeatures(const Curve& curve, const SimulationExtras& extras = {},
                                         const BreakageRule& rule = {});
BreakageClassification ClassifyBreakage(const BreakageFeatures& features, const BreakageRule& rule = {});
BreakageClassification ClassifyBreakage(const Curve& curve, const SimulationExtras& extras = {},
                                        const BreakageRule& rule = {});

// The break_rate_norm and kinetic_energy_ratio columns of a curve CSV (as written by `agglofit
// simulate`), one value per data row, in the order ReadCurves reads them; a column that is absent gives
// an empty vector. Throws CurveError naming the file, line and column of a bad cell. A file with a
// replicate column has no per-replicate extras: both vectors are empty.
SimulationExtras ReadSimulationExtras(const std::string& path);

}  // namespace agglofit::calibration
