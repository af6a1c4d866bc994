#include "agglofit/calibration/fitters.h"

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

namespace agglofit::calibration {

namespace {

// The budget is counted in distinct points, each when a fit first asks for it in this process
// (Objective::Asked), simulated or reloaded from the log: a resumed fit thus spends its budget, and
// takes its steps, as the uninterrupted one did, with no run for what the log holds. Past the budget
// the objective answers infeasible.
class Budget {
 public:
  Budget(Objective& o, std::size_t max) : objective_(o), max_(max) {}
  const Evaluation* Evaluate(const std::vector<double>& u) {
    std::vector<double> v = objective_.space().Values(Clamp(u));
    if (!objective_.Asked(v)) {
      if (used_ >= max_) return nullptr;
      ++used_;
    }
    const Evaluation& e = objective_.Evaluate(v);
    Count(e);
    return &e;
  }
  // Independent points at once (their runs side by side), answered as Evaluate would one after the
  // other: a point past the budget is null.
  std::vector<const Evaluation*> EvaluateMany(const std::vector<std::vector<double>>& us) {
    std::vector<std::vector<double>> values, admitted;
    for (const std::vector<double>& u : us) {
      values.push_back(objective_.space().Values(Clamp(u)));
      const bool known = objective_.Asked(values.back()) ||
                         std::find(admitted.begin(), admitted.end(), values.back()) != admitted.end();
      if (known || used_ < max_) {
        if (!known) ++used_;
        admitted.push_back(values.back());
      }
    }
    const std::vector<const Evaluation*> got = objective_.EvaluateMany(admitted);
    std::vector<const Evaluation*> out;
    for (const std::vector<double>& v : values) {
      const auto at = std::find(admitted.begin(), admitted.end(), v);
      out.push_back(at == admitted.end() ? nullptr : got[static_cast<std::size_t>(at - admitted.begin())]);
      if (out.back()) Count(*out.back());
    }
    return out;
  }
  bool Exhausted() const { return used_ >= max_; }
  const Evaluation* best() const { return best_; }
  std::size_t infeasible() const { return infeasible_; }
  const std::string& last_failure() const { return last_failure_; }
  // Into the box, and onto a 1e-12 grid: a point reached twice by different round-off (u from a
  // value and back) must hit the cache, not run the simulation again.
  static std::vector<double> Clamp(std::vector<double> u) {
    for (double& x : u) x = std::round(std::clamp(x, 0.0, 1.0) * 1e12) * 1e-12;
    return u;
  }

 private:
  Objective& objective_;
  std::size_t max_, used_ = 0;
  const Evaluation* best_ = nullptr;
  std::size_t infeasible_ = 0;
  std::string last_failure_;

  void Count(const Evaluation& e) {
    if (!e.ok) {
      ++infeasible_;
      last_failure_ = e.failure;
    }
    if (e.ok && (!best_ || e.cost < best_->cost)) best_ = &e;
  }
};

[[noreturn]] void AllInfeasible(const Budget& b, const std::string& termination) {
  throw std::runtime_error("every evaluation was infeasible: " + termination +
                           (b.last_failure().empty() ? "" : "; the last one: " + b.last_failure()));
}

double Penalty(const Objective& o) { return 1e6 * static_cast<double>(o.residual_count()); }

std::vector<std::vector<double>> ToUnits(const ParameterSpace& s, const std::vector<double>& u, const Eigen::MatrixXd& cu);

// Forward-difference Jacobian of the residuals in u at `u` (steps go inwards at an upper bound).
// Returns why it is unavailable (an infeasible step point, the budget, a non-finite slope), or "".
// The n step points are independent: they are evaluated at once (over the farm's ranks).
std::string Jacobian(Budget& b, const std::vector<double>& u, const std::vector<double>& r0, double h,
                     Eigen::MatrixXd& J) {
  const std::size_t n = u.size(), m = r0.size();
  J.resize(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(n));
  std::vector<std::vector<double>> points(n, u);
  std::vector<double> steps(n);
  for (std::size_t k = 0; k < n; ++k) {
    steps[k] = u[k] + h <= 1.0 ? h : -h;
    points[k][k] += steps[k];
  }
  const std::vector<const Evaluation*> at = b.EvaluateMany(points);
  for (std::size_t k = 0; k < n; ++k) {
    const double step = steps[k];
    const Evaluation* e = at[k];
    if (!e) return "no evaluation left in the budget for the slope along parameter " + std::to_string(k);
    if (!e->ok) return "the point of the slope along parameter " + std::to_string(k) + " is infeasible: " + e->failure;
    for (std::size_t i = 0; i < m; ++i) J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = (e->residuals[i] - r0[i]) / step;
  }
  // Never hand a NaN or an infinity to a decomposition (Ceres' dense SVD reads past them).
  if (!J.allFinite()) return "the finite-difference Jacobian is not finite";
  return "";
}

// The covariance in parameter units, or why not (`why`): a non-finite result is no uncertainty.
std::vector<std::vector<double>> FiniteCovariance(const ParameterSpace& s, const std::vector<double>& u,
                                                  const Eigen::MatrixXd& cu, std::string& why) {
  if (!cu.allFinite()) {
    why = "the covariance is not finite";
    return {};
  }
  return ToUnits(s, u, cu);
}

// Covariance in parameter units from a covariance in u: C = D C_u D with D = d value / d u.
std::vector<std::vector<double>> ToUnits(const ParameterSpace& s, const std::vector<double>& u, const Eigen::MatrixXd& cu) {
  const std::size_t n = u.size();
  std::vector<std::vector<double>> c(n, std::vector<double>(n));
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = 0; b < n; ++b)
      c[a][b] = s[a].DerivativeFromUnit(u[a]) * s[b].DerivativeFromUnit(u[b]) *
                cu(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
  return c;
}

// Covariance in u from the Jacobian J and A = (J^T J)^-1. With packing scatter measured: the sandwich
// A J^T S J A, honest about residuals that are correlated along a curve (one packing shifts a whole
// peak). Without: A scaled by the residual variance s^2 = cost / (m - n).
Eigen::MatrixXd CovarianceU(const Objective& o, const Evaluation& best, const Eigen::MatrixXd& J,
                            const Eigen::MatrixXd& A) {
  if (const auto S = o.PackingScatter(best)) return A * J.transpose() * *S * J * A;
  const auto m = J.rows(), n = J.cols();
  return A * (m > n ? best.cost / static_cast<double>(m - n) : 1.0);
}

// A parameter along which no residual changes at the best point is not determined by the data: on
// the plateau of bonds too strong to break inside the window, every larger sigma_c gives the same
// curve bit for bit. The pseudo-inverse gives such a direction zero variance, which would read as
// perfect precision. Its 1-sigma is unavailable instead (NaN, null in fit.json; its covariance row
// and column too), and the others keep theirs: with a zero column the pseudo-inverse is the inverse
// over the determined parameters. "Changes": a column norm above 1e-7 of the largest, i.e. J^T J's
// eigenvalue above 1e-14 of the largest, where Ceres's covariance drops it.
void MarkUndetermined(const ParameterSpace& s, const Eigen::MatrixXd& J, FitResult& r) {
  if (r.covariance.empty()) return;
  const double largest = J.colwise().norm().maxCoeff();
  std::string names;
  for (Eigen::Index k = 0; k < J.cols(); ++k) {
    if (J.col(k).norm() > 1e-7 * largest && largest > 0.0) continue;
    const auto kk = static_cast<std::size_t>(k);
    for (std::size_t a = 0; a < r.covariance.size(); ++a)
      r.covariance[a][kk] = r.covariance[kk][a] = std::numeric_limits<double>::quiet_NaN();
    names += (names.empty() ? "" : ", ") + s[kk].name;
  }
  if (!names.empty())
    r.sigma_unavailable = "not determined by the data: " + names +
                          " (no residual changes along it at the best point, e.g. bonds too strong to break inside the window)";
}

Eigen::MatrixXd NormalInverse(const Eigen::MatrixXd& J) {
  return (J.transpose() * J).completeOrthogonalDecomposition().pseudoInverse();
}

void Summarise(const Objective& o, const Evaluation& best, FitResult& r) {
  r.values = best.values;
  r.cost = best.cost;
  const std::vector<bool> after = o.AfterPeak();
  double pre = 0, post = 0;
  std::size_t npre = 0, npost = 0;
  for (std::size_t i = 0; i < best.residuals.size(); ++i) {
    (after[i] ? post : pre) += best.residuals[i] * best.residuals[i];
    ++(after[i] ? npost : npre);
  }
  r.rms = std::sqrt(best.cost / std::max<std::size_t>(1, best.residuals.size()));
  r.rms_pre_peak = npre ? std::sqrt(pre / npre) : 0.0;
  r.rms_post_peak = npost ? std::sqrt(post / npost) : 0.0;
  // Without a covariance there is no uncertainty to report: NaN (null in fit.json), not a zero that
  // reads as perfect precision; sigma_unavailable says why.
  r.sigma.resize(r.values.size());
  for (std::size_t k = 0; k < r.values.size(); ++k)
    r.sigma[k] = r.covariance.empty() || std::isnan(r.covariance[k][k]) ? std::numeric_limits<double>::quiet_NaN()
                                                                        : std::sqrt(std::max(0.0, r.covariance[k][k]));
  if (r.covariance.empty() && r.sigma_unavailable.empty()) r.sigma_unavailable = "no covariance was computed";
}

nlopt::algorithm LocalAlgorithm(const std::string& name) {
  if (name == "bobyqa") return nlopt::LN_BOBYQA;
  if (name == "sbplx") return nlopt::LN_SBPLX;
  if (name == "cobyla") return nlopt::LN_COBYLA;
  if (name == "neldermead") return nlopt::LN_NELDERMEAD;
  throw std::invalid_argument("unknown NLopt local method '" + name + "'; expected bobyqa, sbplx, cobyla or neldermead");
}

FitResult FitWithNlopt(Objective& o, const FitOptions& opt) {
  const std::size_t n = o.space().size();
  Budget budget(o, opt.max_evaluations);
  FitResult r;
  r.method = "nlopt";
  auto f = [](const std::vector<double>& u, std::vector<double>&, void* data) {
    auto* ctx = static_cast<std::pair<Budget*, Objective*>*>(data);
    const Evaluation* e = ctx->first->Evaluate(u);
    if (!e) throw nlopt::forced_stop();
    return e->ok ? e->cost : Penalty(*ctx->second);
  };
  std::pair<Budget*, Objective*> ctx{&budget, &o};
  std::vector<double> u = opt.start.empty() ? std::vector<double>(n, 0.5) : o.space().Normalised(opt.start);
  double value = 0.0;
  r.termination = "";
  if (opt.global_evaluations > 0) try {
    nlopt::opt global(nlopt::GN_DIRECT_L, static_cast<unsigned>(n));
    global.set_lower_bounds(std::vector<double>(n, 0.0));
    global.set_upper_bounds(std::vector<double>(n, 1.0));
    global.set_min_objective(f, &ctx);
    global.set_maxeval(static_cast<int>(opt.global_evaluations));
    std::vector<double> g = u;
    global.optimize(g, value);
  } catch (const nlopt::forced_stop&) {
    r.termination = "evaluation budget used up in the global stage";
  } catch (const std::exception&) {
    // DIRECT-L reports reaching maxeval as a result code, not an error; any other failure still
    // leaves its best point for the local stage.
  }
  if (budget.best()) u = o.space().Normalised(budget.best()->values);
  if (r.termination.empty()) {
    try {
      nlopt::opt local(LocalAlgorithm(opt.local), static_cast<unsigned>(n));
      local.set_lower_bounds(std::vector<double>(n, 0.0));
      local.set_upper_bounds(std::vector<double>(n, 1.0));
      local.set_min_objective(f, &ctx);
      local.set_xtol_abs(opt.tolerance);
      local.set_initial_step(opt.initial_step);
      local.set_maxeval(static_cast<int>(opt.max_evaluations));
      const nlopt::result res = local.optimize(u, value);
      const std::string name = opt.local + ": ";
      r.termination = res == nlopt::XTOL_REACHED      ? name + "step below the tolerance on u"
                      : res == nlopt::MAXEVAL_REACHED ? name + "evaluation budget reached"
                      : res == nlopt::FTOL_REACHED    ? name + "cost change below the tolerance"
                                                      : name + "stopped with NLopt code " + std::to_string(static_cast<int>(res));
    } catch (const nlopt::forced_stop&) {
      r.termination = "evaluation budget used up in the local stage";
    } catch (const std::exception& e) {
      r.termination = opt.local + " stopped: " + e.what();
    }
  }
  if (!budget.best()) AllInfeasible(budget, r.termination);
  const Evaluation best = *budget.best();
  // The uncertainty from a forward-difference Jacobian at the optimum (n more DEM runs, outside the budget).
  Budget extra(o, n);
  Eigen::MatrixXd J;
  const std::vector<double> ub = o.space().Normalised(best.values);
  r.sigma_unavailable = Jacobian(extra, ub, best.residuals, opt.step, J);
  if (r.sigma_unavailable.empty()) {
    r.covariance = FiniteCovariance(o.space(), ub, CovarianceU(o, best, J, NormalInverse(J)), r.sigma_unavailable);
    MarkUndetermined(o.space(), J, r);
  }
  r.infeasible = budget.infeasible() + extra.infeasible();
  Summarise(o, best, r);
  return r;
}

// Ceres cost: the objective's residuals with a forward-difference Jacobian of step h in u.
//
// With `tolerance` > 0 (Solver::Options::parameter_tolerance of the solve), a trial closer to a point
// this cost has already simulated than Ceres's step tolerance, tol (|x| + tol) at the accepted point
// x, gets that point's residuals instead of a DEM run. At that distance the parameters move the curve
// less than the order of bond breakages does (README, "Calibration"), so a run says nothing new. Two
// cases come up:
//  - the trial within the tolerance of the accepted point: Ceres evaluates a step's candidate before
//    it tests the step against the tolerance, and then stops whatever the candidate costs (Ceres 2.1,
//    TrustRegionMinimizer: ComputeCandidatePointAndEvaluateCost, then ParameterToleranceReached);
//  - the trials after a rejected step: Levenberg-Marquardt's damping starts at 1e-4 of the diagonal and
//    grows 2, 4, 8... times per rejection, so the next few steps differ from the rejected one by
//    parts in a thousand, and each would be a run.
// The distance is a hair tighter than Ceres's test, so a trial Ceres would go on from is simulated.
class SimulatorCost : public ceres::CostFunction {
 public:
  SimulatorCost(Budget& b, Objective& o, double h, double tolerance = 0.0)
      : budget_(b), objective_(o), h_(h), tolerance_(tolerance) {
    set_num_residuals(static_cast<int>(o.residual_count()));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(o.space().size()));
  }
  bool Evaluate(double const* const* p, double* residuals, double** jacobians) const override {
    const std::size_t n = objective_.space().size(), m = objective_.residual_count();
    const std::vector<double> u(p[0], p[0] + n);
    const bool want_slopes = jacobians && jacobians[0];
    if (!want_slopes) {
      if (const Evaluation* known = Resolved(u)) {
        std::copy(known->residuals.begin(), known->residuals.end(), residuals);
        return true;
      }
    }
    const Evaluation* e = budget_.Evaluate(u);
    if (!e || !e->ok) return false;  // infeasible: Ceres shrinks the step
    std::copy(e->residuals.begin(), e->residuals.end(), residuals);
    simulated_.emplace_back(u, e);
    if (want_slopes) {
      Eigen::MatrixXd J;
      if (!Jacobian(budget_, u, e->residuals, h_, J).empty()) return false;
      for (std::size_t i = 0; i < m; ++i)
        for (std::size_t k = 0; k < n; ++k) jacobians[0][i * n + k] = J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k));
      accepted_ = u;
    }
    return true;
  }

 private:
  Budget& budget_;
  Objective& objective_;
  double h_, tolerance_;
  mutable std::vector<double> accepted_;  // the last point whose slopes were taken: Ceres's x
  mutable std::vector<std::pair<std::vector<double>, const Evaluation*>> simulated_;

  // The simulated point nearest u if it lies within 0.99 tol (|x| + tol), else null.
  const Evaluation* Resolved(const std::vector<double>& u) const {
    if (!(tolerance_ > 0.0) || accepted_.empty()) return nullptr;
    double x2 = 0.0;
    for (double x : accepted_) x2 += x * x;
    const double tol = 0.99 * tolerance_, radius = tol * (std::sqrt(x2) + tol);
    const Evaluation* nearest = nullptr;
    double best = radius * radius;
    for (const auto& [v, e] : simulated_) {
      double d2 = 0.0;
      for (std::size_t k = 0; k < u.size(); ++k) d2 += (u[k] - v[k]) * (u[k] - v[k]);
      if (d2 <= best) {
        best = d2;
        nearest = e;
      }
    }
    return nearest;
  }
};

// Ceres reports through glog, and some of its lines ignore its logging_type: when the evaluation
// budget ends inside a Jacobian, "Terminating: Residual and Jacobian evaluation failed." reaches
// stderr as an error, although the fit goes on to its result and FitResult::termination says why
// it stopped. Everything Ceres can report here (its termination, a covariance it cannot compute)
// comes back in the result, so its log is quiet for the duration of one fit; a fatal line still shows.
class QuietCeresLog {
 public:
  QuietCeresLog() : saved_(FLAGS_minloglevel) { FLAGS_minloglevel = std::max(saved_, google::GLOG_FATAL); }
  ~QuietCeresLog() { FLAGS_minloglevel = saved_; }
  QuietCeresLog(const QuietCeresLog&) = delete;
  QuietCeresLog& operator=(const QuietCeresLog&) = delete;

 private:
  int saved_;
};

class StopAtBudget : public ceres::IterationCallback {
 public:
  explicit StopAtBudget(const Budget& b) : budget_(b) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return budget_.Exhausted() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Budget& budget_;
};

FitResult FitWithCeres(Objective& o, const FitOptions& opt) {
  const QuietCeresLog quiet;
  const std::size_t n = o.space().size();
  Budget budget(o, opt.max_evaluations);
  FitResult r;
  r.method = "ceres";
  std::vector<double> u = opt.start.empty() ? std::vector<double>(n, 0.5) : o.space().Normalised(opt.start);
  for (double& x : u) x = std::clamp(x, 0.0, 1.0 - opt.step);  // a start on an upper bound: inside the box
  ceres::Problem::Options popt;
  popt.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(popt);
  SimulatorCost cost(budget, o, opt.step, opt.tolerance);
  problem.AddResidualBlock(&cost, nullptr, u.data());
  for (std::size_t k = 0; k < n; ++k) {
    problem.SetParameterLowerBound(u.data(), static_cast<int>(k), 0.0);
    problem.SetParameterUpperBound(u.data(), static_cast<int>(k), 1.0 - opt.step);  // room for the forward step
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  // Iterations whose trials are answered without a run (SimulatorCost) cost no evaluation; the
  // budget of evaluations stops the fit (StopAtBudget).
  so.max_num_iterations = static_cast<int>(10 * opt.max_evaluations + 10);
  so.parameter_tolerance = opt.tolerance;
  so.function_tolerance = 1e-4;
  so.logging_type = ceres::SILENT;
  // With bounds, Ceres runs a projected Armijo line search along every step before it tests the step
  // against parameter_tolerance. Its default (cubic interpolation, 20 trials) asks for the Jacobian at
  // each trial: n more DEM points per trial, and on this noisy objective the trials of a step already
  // below the tolerance cost two thirds of a default fit. One cost-only trial per step leaves the
  // step's fate to the trust region, which shrinks a rejected step at the price of one point.
  so.line_search_interpolation_type = ceres::BISECTION;
  so.max_num_line_search_step_size_iterations = 1;
  StopAtBudget stop(budget);
  so.callbacks.push_back(&stop);
  so.update_state_every_iteration = true;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  r.termination = "Ceres: " + summary.message + (budget.Exhausted() ? " (evaluation budget reached)" : "");
  if (!budget.best()) AllInfeasible(budget, r.termination);
  const Evaluation best = *budget.best();
  // Covariance at the best point: ceres::Covariance evaluates the Jacobian there (extra DEM runs).
  std::vector<double> ub = o.space().Normalised(best.values);
  std::copy(ub.begin(), ub.end(), u.begin());
  Budget extra(o, n + 1);
  SimulatorCost at_best(extra, o, opt.step);
  ceres::Problem cov_problem(popt);
  cov_problem.AddResidualBlock(&at_best, nullptr, u.data());
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> blocks{{u.data(), u.data()}};
  // Our Jacobian first, checked finite: Ceres then evaluates the same (cached) points.
  Eigen::MatrixXd J;
  r.sigma_unavailable = Jacobian(extra, ub, best.residuals, opt.step, J);
  if (r.sigma_unavailable.empty()) {
    if (covariance.Compute(blocks, &cov_problem)) {
      // (J^T J)^-1 from Ceres.
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> A(n, n);
      covariance.GetCovarianceBlock(u.data(), u.data(), A.data());
      r.covariance = FiniteCovariance(o.space(), ub, CovarianceU(o, best, J, A), r.sigma_unavailable);
      MarkUndetermined(o.space(), J, r);
    } else {
      r.sigma_unavailable = "Ceres could not compute the covariance at the best point";
    }
  }
  r.infeasible = budget.infeasible() + extra.infeasible();
  Summarise(o, best, r);
  return r;
}

}  // namespace

FitResult Fit(Objective& objective, const FitOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t before = objective.simulations();
  FitResult r;
  if (options.method == "nlopt") r = FitWithNlopt(objective, options);
  else if (options.method == "ceres") r = FitWithCeres(objective, options);
  else throw std::invalid_argument("unknown fit method '" + options.method + "'; expected nlopt or ceres");
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.simulations = objective.simulations() - before;
  r.evaluations = objective.evaluations();
  return r;
}

std::optional<Eigen::MatrixXd> ResidualJacobian(Objective& objective, const std::vector<double>& values, double step) {
  const std::size_t n = objective.space().size();
  Budget budget(objective, n + 1);
  const std::vector<double> u = objective.space().Normalised(values);
  const Evaluation* e0 = budget.Evaluate(u);
  if (!e0 || !e0->ok) return std::nullopt;
  Eigen::MatrixXd J;
  if (!Jacobian(budget, u, e0->residuals, step, J).empty()) return std::nullopt;
  return J;
}

nlohmann::json FitResult::ToJson(const ParameterSpace& space) const {
  nlohmann::json j;
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t k = 0; k < values.size(); ++k) {
    j[space[k].name + "_" + space[k].unit] = values[k];
    // An unavailable 1-sigma (NaN) is null, not a number a reader could take for one.
    const nlohmann::json s = std::isfinite(sigma[k]) ? nlohmann::json(sigma[k]) : nlohmann::json(nullptr);
    j[space[k].name + "_" + space[k].unit + "_sigma"] = s;
    params.push_back({{"name", space[k].name}, {"unit", space[k].unit}, {"value", values[k]}, {"sigma", s},
                      {"bounds", {space[k].lo, space[k].hi}}, {"log", space[k].log}, {"scenario_keys", space[k].paths}});
  }
  j["parameters"] = params;
  j["covariance"] = covariance;
  if (!sigma_unavailable.empty()) j["sigma_unavailable"] = sigma_unavailable;
  j["cost"] = cost;
  j["residual_rms"] = rms;
  j["residual_rms_pre_peak"] = rms_pre_peak;
  j["residual_rms_post_peak"] = rms_post_peak;
  j["evaluations"] = evaluations;
  j["simulations"] = simulations;
  j["infeasible"] = infeasible;
  j["wall_seconds"] = seconds;
  j["method"] = method;
  j["termination"] = termination;
  return j;
}

}  // namespace agglofit::calibration
