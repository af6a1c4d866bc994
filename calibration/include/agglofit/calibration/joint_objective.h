#pragma once
// One objective over several test conditions (compaction pressures, platen speeds, variants) that
// share the fitted parameters: each condition is a CurveObjective of its own (its scenario, its
// tablets, its curves), and the joint residual vector is theirs end to end, condition after
// condition. The packing scatter of different conditions is independent (other tablets, other
// replicates), so its covariance is block-diagonal.
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "agglofit/calibration/objective.h"

namespace agglofit::calibration {

class JointObjective final : public Objective {
 public:
  // The parts must share the parameter space (names and bounds); throws std::invalid_argument if not.
  JointObjective(std::vector<std::string> names, std::vector<std::unique_ptr<CurveObjective>> parts);

  const Evaluation& Evaluate(const std::vector<double>& values) override;
  // Condition after condition, each condition's new points at once (CurveObjective::EvaluateMany).
  std::vector<const Evaluation*> EvaluateMany(const std::vector<std::vector<double>>& points) override;
  bool Cached(const std::vector<double>& values) const override;
  bool Asked(const std::vector<double>& values) const override { return asked_.count(values) > 0; }
  std::size_t asked() const override { return asked_.size(); }
  std::size_t residual_count() const override;
  std::size_t simulations() const override;
  std::size_t evaluations() const override { return cache_.size(); }
  const ParameterSpace& space() const override { return parts_.front()->space(); }
  std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation& e) const override;
  std::vector<bool> AfterPeak() const override;

  std::size_t size() const { return parts_.size(); }
  const std::string& name(std::size_t c) const { return names_[c]; }
  CurveObjective& part(std::size_t c) { return *parts_[c]; }
  const CurveObjective& part(std::size_t c) const { return *parts_[c]; }
  // The residuals of condition c within the joint vector: [offset(c), offset(c) + part(c).residual_count()).
  std::size_t offset(std::size_t c) const { return offsets_[c]; }
  // Condition c's own evaluation at values (cached there).
  const Evaluation& EvaluatePart(std::size_t c, const std::vector<double>& values) { return parts_[c]->Evaluate(values); }

 private:
  Evaluation Compose(const std::vector<double>& values);

  std::vector<std::string> names_;
  std::vector<std::unique_ptr<CurveObjective>> parts_;
  std::vector<std::size_t> offsets_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::set<std::vector<double>> asked_;
};

}  // namespace agglofit::calibration
