#include "agglofit/calibration/joint_objective.h"

#include <stdexcept>

namespace agglofit::calibration {

namespace {

bool SameSpace(const ParameterSpace& a, const ParameterSpace& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (a[k].name != b[k].name || a[k].lo != b[k].lo || a[k].hi != b[k].hi || a[k].log != b[k].log) return false;
  return true;
}

}  // namespace

JointObjective::JointObjective(std::vector<std::string> names, std::vector<std::unique_ptr<CurveObjective>> parts)
    : names_(std::move(names)), parts_(std::move(parts)) {
  if (parts_.empty() || names_.size() != parts_.size())
    throw std::invalid_argument("JointObjective needs one name per condition and at least one condition");
  std::size_t offset = 0;
  for (std::size_t c = 0; c < parts_.size(); ++c) {
    if (!SameSpace(parts_[c]->space(), parts_[0]->space()))
      throw std::invalid_argument("condition '" + names_[c] + "' fits other parameters than '" + names_[0] + "'");
    offsets_.push_back(offset);
    offset += parts_[c]->residual_count();
  }
  // Points every condition has in its log count as evaluated (not yet as asked: fitters.h).
  for (const std::vector<double>& v : parts_[0]->CachedValues())
    if (Cached(v)) cache_.emplace(v, Compose(v));
}

bool JointObjective::Cached(const std::vector<double>& values) const {
  for (const auto& p : parts_)
    if (!p->Cached(values)) return false;
  return true;
}

std::size_t JointObjective::residual_count() const {
  return offsets_.back() + parts_.back()->residual_count();
}

std::size_t JointObjective::simulations() const {
  std::size_t n = 0;
  for (const auto& p : parts_) n += p->simulations();
  return n;
}

Evaluation JointObjective::Compose(const std::vector<double>& values) {
  Evaluation e;
  e.values = values;
  e.ok = true;
  e.from_log = true;
  for (std::size_t c = 0; c < parts_.size(); ++c) {
    const Evaluation& p = parts_[c]->Evaluate(values);
    e.seconds += p.seconds;
    e.from_log = e.from_log && p.from_log;
    if (!p.ok) {
      e.ok = false;
      e.failure = names_[c] + ": " + p.failure;
      e.residuals.clear();
      e.simulated.clear();
      e.cost = 0.0;
      return e;
    }
    e.residuals.insert(e.residuals.end(), p.residuals.begin(), p.residuals.end());
    e.simulated.insert(e.simulated.end(), p.simulated.begin(), p.simulated.end());
    e.cost += p.cost;
  }
  return e;
}

const Evaluation& JointObjective::Evaluate(const std::vector<double>& values) {
  asked_.insert(values);
  if (const auto it = cache_.find(values); it != cache_.end()) return it->second;
  return cache_[values] = Compose(values);
}

std::vector<const Evaluation*> JointObjective::EvaluateMany(const std::vector<std::vector<double>>& points) {
  std::vector<std::vector<double>> fresh;
  for (const std::vector<double>& p : points)
    if (!cache_.count(p)) fresh.push_back(p);
  // A condition whose point failed makes Compose stop before the later conditions, as Evaluate does:
  // only the points every earlier condition passed go to a condition.
  for (const auto& part : parts_) {
    std::vector<std::vector<double>> ask;
    for (const std::vector<double>& p : fresh) {
      bool earlier_ok = true;
      for (const auto& q : parts_) {
        if (q == part) break;
        earlier_ok = earlier_ok && q->Evaluate(p).ok;  // cached by now
      }
      if (earlier_ok) ask.push_back(p);
    }
    (void)part->EvaluateMany(ask);
  }
  std::vector<const Evaluation*> out;
  for (const std::vector<double>& p : points) out.push_back(&Evaluate(p));
  return out;
}

std::optional<Eigen::MatrixXd> JointObjective::PackingScatter(const Evaluation& e) const {
  const auto n = static_cast<Eigen::Index>(residual_count());
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  bool any = false;
  std::size_t sim_offset = 0;
  for (std::size_t c = 0; c < parts_.size(); ++c) {
    const CurveObjective& p = *parts_[c];
    const std::size_t sims = p.residual_count() * p.tablet_count();
    Evaluation part;
    if (e.simulated.size() >= sim_offset + sims)
      part.simulated.assign(e.simulated.begin() + static_cast<std::ptrdiff_t>(sim_offset),
                            e.simulated.begin() + static_cast<std::ptrdiff_t>(sim_offset + sims));
    sim_offset += sims;
    const auto m = static_cast<Eigen::Index>(p.residual_count());
    if (const auto block = p.PackingScatter(part)) {
      S.block(static_cast<Eigen::Index>(offsets_[c]), static_cast<Eigen::Index>(offsets_[c]), m, m) = *block;
      any = true;
    }
  }
  if (!any) return std::nullopt;
  return S;
}

std::vector<bool> JointObjective::AfterPeak() const {
  std::vector<bool> after;
  for (const auto& p : parts_) {
    const std::vector<bool> a = p->AfterPeak();
    after.insert(after.end(), a.begin(), a.end());
  }
  return after;
}

}  // namespace agglofit::calibration
