#pragma once
// What a candidate effect can explain of a fit's misfit beyond what the fitted parameters can (the
// gap diagnosis, its second step), to first order at the base fit.
//
// At the base fit the weighted residual is r (n points, (model - data) / w), and the fitted
// parameters move it along the columns of J (n x p: the residual's sensitivity to E_b, sigma_c, ...).
// An effect switched on moves the simulated curve by its signature g (n x q: finite differences in
// its q parameters from "off"). Part of g is something E_b and sigma_c could do as well: that part
// is projected out first, g_perp = (I - P_J) g with P_J the projector onto the columns of J, and
// likewise r_perp = (I - P_J) r (zero at an exact least-squares optimum). The least-squares step in
// the effect's parameters and the refit of the base ones then lowers the squared residual by
//   delta = r_perp' G (G' G)^-1 G' r_perp,   G = g_perp,
// the length of r_perp's projection onto the columns of G. With the weights equal to the noise sd
// (replicate and packing scatter), delta of an effect that explains nothing is chi-square with q
// degrees of freedom, so it is judged against that: the likelihood-ratio statistic is delta itself,
// and BIC penalises it by q ln n. The refit with the effect (fit_run.h) then measures the real drop.
#include <Eigen/Dense>

namespace agglofit::calibration::gap {

struct Explained {
  double total = 0.0;           // |r|^2
  double beyond_base = 0.0;     // delta: the drop of |r|^2 the effect allows beyond the base parameters
  double fraction = 0.0;        // delta / |r|^2
  double bic_gain = 0.0;        // delta - q ln n: > 0 worth the added parameters
  Eigen::VectorXd step;         // the effect parameters' least-squares step (in g's units)
  double signature_norm = 0.0;  // |g_perp|: 0 when the base parameters can mimic the effect
};

// r: n; base: n x p (may have p = 0); signature: n x q (q >= 1). Throws std::invalid_argument on
// mismatched sizes.
Explained ExplainBeyondBase(const Eigen::VectorXd& r, const Eigen::MatrixXd& base, const Eigen::MatrixXd& signature);

// What the same effect would "explain" of residuals that are packing noise alone, e ~ N(0, S) in the
// weighted units of r (S from Objective::PackingScatter: correlated along a curve, since a packing
// shifts a whole peak, so the chi-square of unit weights does not hold). The drop is then
// e' P e, P the projector onto the columns of g_perp (they lie outside the base, so projecting the
// base out of e first changes nothing), with mean tr(P S) and variance 2 tr((P S)^2) (Gaussian e).
struct NoiseLevel {
  double mean = 0.0, sd = 0.0;
  // How far a drop lies above the noise, in its sd (0 when the noise is 0 and the drop too).
  double Z(double drop) const;
};
NoiseLevel ExplainedByNoise(const Eigen::MatrixXd& base, const Eigen::MatrixXd& signature, const Eigen::MatrixXd& S);

// The squared residual that packing noise alone leaves at a least-squares fit of the base
// parameters, tr((I - P_J) S (I - P_J)): most packing scatter is a stronger or stiffer tablet, which
// E_b and sigma_c absorb, so this is far below tr(S).
double NoiseLeftByBase(const Eigen::MatrixXd& base, const Eigen::MatrixXd& S);

}  // namespace agglofit::calibration::gap
