#include "agglofit/calibration/gap/attribution.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace agglofit::calibration::gap {

namespace {

// (I - P_A) b, by a rank-revealing QR of A (A may be rank-deficient or empty).
Eigen::MatrixXd Complement(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.cols() == 0) return b;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::Index rank = qr.rank();
  if (rank == 0) return b;
  const Eigen::MatrixXd q = Eigen::MatrixXd(qr.householderQ()).leftCols(rank);
  return b - q * (q.transpose() * b);
}

}  // namespace

Explained ExplainBeyondBase(const Eigen::VectorXd& r, const Eigen::MatrixXd& base, const Eigen::MatrixXd& signature) {
  const Eigen::Index n = r.size();
  if (base.rows() != n || signature.rows() != n)
    throw std::invalid_argument("ExplainBeyondBase: residual, base sensitivities and signature differ in length");
  if (signature.cols() < 1) throw std::invalid_argument("ExplainBeyondBase: an effect needs at least one signature column");
  Explained e;
  e.total = r.squaredNorm();
  const Eigen::VectorXd r_perp = Complement(base, r);
  Eigen::MatrixXd g_perp = Complement(base, signature);
  // What is left of a column the base can mimic is round-off: it must not explain anything.
  for (Eigen::Index j = 0; j < g_perp.cols(); ++j)
    if (g_perp.col(j).norm() <= 1e-10 * signature.col(j).norm()) g_perp.col(j).setZero();
  e.signature_norm = g_perp.norm();
  const Eigen::Index q = signature.cols();
  e.step = Eigen::VectorXd::Zero(q);
  if (e.signature_norm > 0.0) {
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(g_perp);
    if (qr.rank() > 0) {
      e.step = qr.solve(-r_perp);  // the step that cancels most of the residual
      const Eigen::VectorXd fitted = g_perp * e.step;
      e.beyond_base = fitted.squaredNorm();
    }
  }
  e.fraction = e.total > 0.0 ? e.beyond_base / e.total : 0.0;
  e.bic_gain = e.beyond_base - static_cast<double>(q) * std::log(static_cast<double>(std::max<Eigen::Index>(n, 1)));
  return e;
}

double NoiseLevel::Z(double drop) const {
  if (sd > 0.0) return (drop - mean) / sd;
  return drop > mean ? std::numeric_limits<double>::infinity() : 0.0;
}

NoiseLevel ExplainedByNoise(const Eigen::MatrixXd& base, const Eigen::MatrixXd& signature, const Eigen::MatrixXd& S) {
  const Eigen::Index n = signature.rows();
  if (base.rows() != n || S.rows() != n || S.cols() != n)
    throw std::invalid_argument("ExplainedByNoise: base sensitivities, signature and noise covariance differ in size");
  Eigen::MatrixXd g_perp = Complement(base, signature);
  for (Eigen::Index j = 0; j < g_perp.cols(); ++j)
    if (g_perp.col(j).norm() <= 1e-10 * signature.col(j).norm()) g_perp.col(j).setZero();
  NoiseLevel level;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(g_perp);
  if (g_perp.norm() == 0.0 || qr.rank() == 0) return level;
  const Eigen::MatrixXd q = Eigen::MatrixXd(qr.householderQ()).leftCols(qr.rank());
  const Eigen::MatrixXd PS = q * (q.transpose() * S);
  level.mean = PS.trace();
  level.sd = std::sqrt(std::max(0.0, 2.0 * (PS * PS).trace()));
  return level;
}

double NoiseLeftByBase(const Eigen::MatrixXd& base, const Eigen::MatrixXd& S) {
  if (base.rows() != S.rows() || S.rows() != S.cols())
    throw std::invalid_argument("NoiseLeftByBase: base sensitivities and noise covariance differ in size");
  const Eigen::MatrixXd MS = Complement(base, S);              // (I - P) S
  return Complement(base, MS.transpose()).trace();             // tr((I - P) S (I - P))
}

}  // namespace agglofit::calibration::gap
