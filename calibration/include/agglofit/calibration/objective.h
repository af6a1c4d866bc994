#pragma once
// The engine as an objective function of the bond parameters.
//
// One evaluation forms bonds on each prepared tablet (a relaxation checkpoint: one per compaction
// pressure, N and packing seed) and runs only the diametral stage, stopped once dL/D has passed the
// window that the data covers. Residuals, one per grid point:
//   r_k = (mean over tablets of sigma_sim(x_k) - mean_k) / w_k,  w_k = max(sd_k, floor_fraction x max(mean)),
// so a single replicate (sd = 0) is weighted by the floor. The simulated side is an ensemble mean
// like the data: the mean of curves whose peaks sit at different strains is rounder and lower than
// any one of them, and matching it with single curves pulls the fit towards ductile parameters. A simulation that fails (unstable, no
// contact) is an infeasible point: recorded, returned as such, and the fit goes on.
// Evaluations are cached by their exact parameter vector and appended to a JSON-lines log; a new
// objective with the same fingerprint (scenario, data, parameter space) reloads the log, so an
// interrupted fit resumes without rerunning finished evaluations.
#include <nlohmann/json.hpp>

#include <Eigen/Dense>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/calibration/parameter_space.h"
#include "agglofit/protocol/protocol.h"

namespace agglofit::calibration {

struct Evaluation {
  std::vector<double> values;      // [unit of each parameter]
  bool ok = false;
  std::string failure;             // why not ok
  std::vector<double> residuals;   // weighted, per grid point (ensemble mean of the tablets)
  std::vector<double> simulated;   // sigma_1 [Pa] at the grid, tablet after tablet (concatenated)
  double cost = 0.0;               // sum of squared residuals
  double seconds = 0.0;             // wall time of the evaluation (of its batch, in EvaluateMany)
  bool from_log = false;
  int failed_rank = -1;             // the rank whose run failed (farm.h), for the report; not logged
};

struct ObjectiveOptions {
  double floor_fraction = 0.02;    // weight floor, a fraction of the peak of the mean curve
  double window_margin = 0.002;    // run to dL/D = end of the data + this
  std::string log_path;            // JSON lines; empty: no log
  std::function<void(const Evaluation&, std::size_t)> on_evaluation;  // progress (evaluation, count)
  // A log line of this fit that is not reloaded ("<log>:<line>: skipped, evaluated again: <why>").
  std::function<void(const std::string&)> on_log_line_skipped;
};

// A relaxed tablet to run the diametral stage on.
struct Tablet {
  std::string checkpoint;          // its relaxation checkpoint
  protocol::ProtocolCheckpoint state;
};

// Runs the protocol up to relaxation for the scenario and seed, or reuses the checkpoint that an
// earlier call left in cache_dir (keyed by the settings the first four stages use). An entry is
// prepared once: a process or thread that asks for it while another prepares it waits for the
// entry's lock (cache_dir/tablet_<key>/.lock), then reuses the tablet. `progress` hears "preparing
// <entry>" before a tablet is made and "waiting for pid N ..." while another preparer holds it.
// Over several ranks (farm.h) rank 0 alone reads and writes cache_dir: the checkpoint another rank
// made reaches it, and every rank, as bytes.
Tablet PrepareTablet(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache_dir,
                     const protocol::ProtocolOptions::Progress& progress = {});

// The first `count` packings from seed `first_seed` on whose stages 1-4 complete. A seed whose
// compaction or relaxation fails (a runaway overlap of a small sphere at high pressure) is reported
// through on_skip and replaced by the next one, up to `count` spare seeds; beyond that, ProtocolError.
// The seeds of a round are spread over the ranks (those in the cache stay on rank 0).
// `interrupted` is asked on the calling thread about every 50 ms (also while the tablets are prepared
// one per thread, which report no progress); once it says true, every preparation stops within its
// next 32 steps and PrepareTablets throws protocol::Interrupted. A stopped entry keeps no tablet:
// the cache holds only whole files (the next call prepares it again).
std::vector<Tablet> PrepareTablets(const nlohmann::json& scenario, std::uint64_t first_seed, std::size_t count,
                                   const std::string& cache_dir,
                                   const std::function<void(std::uint64_t seed, const std::string& why)>& on_skip = {},
                                   const protocol::ProtocolOptions::Progress& progress = {},
                                   const std::function<bool()>& interrupted = {});

// A tablet of a cache folder as bytes, to carry it to another cache (how the tablets a rank prepared
// in its scratch folder under a farm::Local reach rank 0's cache): its entry's folder name, its
// relaxation checkpoint and its key (tablet.json).
struct CachedTablet {
  std::string entry, checkpoint, key;
};
// The entries of cache_dir that hold a prepared tablet, by name; none if the folder is missing.
std::vector<std::string> CachedTabletEntries(const std::string& cache_dir);
CachedTablet ReadCachedTablet(const std::string& cache_dir, const std::string& entry);
// Files the tablet into cache_dir under its entry's lock, unless the entry holds one already.
void FileTablet(const std::string& cache_dir, const CachedTablet& tablet);

// How many of `runs` independent runs (tablets, or tablets at several points) go one per thread, each
// single-threaded; the rest then run one after the other on all threads. All of them when they share
// the threads evenly or are at least twice as many; otherwise the largest multiple of the thread
// count (three on two threads: two side by side, then the third on both). A tablet's particles split
// over the threads less well than whole tablets do: a 5,000-particle diametral run takes 1.36x less
// time on two threads than on one, not 2x. The engine's results do not depend on the thread count
// (tests/engine/determinism_test.cpp), so only the time changes.
// PrepareTablets reports no progress for the tablets it prepares one per thread (the lines would
// interleave).
std::size_t RunsOnePerThread(std::size_t runs);

// What a fitter needs of an objective: weighted residuals at parameter values (cached, so a point
// asked twice runs once), and what the packing scatter alone does to them.
class Objective {
 public:
  virtual ~Objective() = default;
  virtual const Evaluation& Evaluate(const std::vector<double>& values) = 0;
  // Independent points at once (a Jacobian's steps): the same evaluations, in the same order, as
  // Evaluate point after point, but their runs may go side by side (over the farm's ranks).
  virtual std::vector<const Evaluation*> EvaluateMany(const std::vector<std::vector<double>>& points);
  virtual bool Cached(const std::vector<double>& values) const = 0;
  // Whether Evaluate or EvaluateMany was asked for the point in this process. A point reloaded from
  // the log is cached but not asked until it is (a fit's budget counts it then: fitters.h).
  virtual bool Asked(const std::vector<double>& values) const = 0;
  virtual std::size_t asked() const = 0;  // distinct points asked for in this process
  virtual std::size_t residual_count() const = 0;
  virtual std::size_t simulations() const = 0;  // DEM runs of this job (all ranks')
  virtual std::size_t evaluations() const = 0;  // distinct points, log included
  virtual const ParameterSpace& space() const = 0;
  // The covariance of the weighted residuals that packing scatter alone causes, at an evaluation
  // (weighted units); empty when no scatter can be measured (one curve on one tablet).
  virtual std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation& e) const = 0;
  // Per residual: whether its grid point lies after the data's peak (the pre/post-peak split).
  virtual std::vector<bool> AfterPeak() const = 0;
};

class CurveObjective final : public Objective {
 public:
  CurveObjective(nlohmann::json scenario, std::vector<Tablet> tablets, CurveSet data, ParameterSpace space,
                 ObjectiveOptions options = {});

  // The T tablet runs of an evaluation (of every new point, in EvaluateMany) are spread over the
  // ranks, tablet t of point p as run p T + t on rank (p T + t) mod K; the log is rank 0's.
  const Evaluation& Evaluate(const std::vector<double>& values) override;
  std::vector<const Evaluation*> EvaluateMany(const std::vector<std::vector<double>>& points) override;
  bool Cached(const std::vector<double>& values) const override { return cache_.count(values) > 0; }
  bool Asked(const std::vector<double>& values) const override { return asked_.count(values) > 0; }
  std::size_t asked() const override { return asked_.size(); }
  std::size_t residual_count() const override { return data_.grid.size(); }
  std::size_t tablet_count() const { return tablets_.size(); }
  std::size_t simulations() const override { return simulations_; }
  std::size_t evaluations() const override { return cache_.size(); }
  const ParameterSpace& space() const override { return space_; }
  // The curve-to-curve covariance of the packings, data replicates and simulated tablets pooled (they
  // sample the same distribution of packings), times 1/R + 1/T: the residual is a difference of two
  // means. Empty when neither side has two curves.
  std::optional<Eigen::MatrixXd> PackingScatter(const Evaluation& e) const override;
  std::vector<bool> AfterPeak() const override;
  // Every point evaluated so far (log included), in the cache's order.
  std::vector<std::vector<double>> CachedValues() const;
  const CurveSet& data() const { return data_; }
  const std::vector<double>& weights() const { return weights_; }
  // The ensemble mean of the simulated tablets at the grid, from an evaluation.
  std::vector<double> SimulatedMean(const Evaluation& e) const;
  // The simulated curve (full resolution) of the first tablet at the given values.
  std::vector<protocol::CurveRow> Curve(const std::vector<double>& values);

 private:
  protocol::ProtocolResult Simulate(const std::vector<double>& values, std::size_t tablet, double max_dLD) const;
  // One tablet's curve over the data window, interpolated at the grid points (safe to run concurrently).
  std::vector<double> SimulateOnGrid(const std::vector<double>& values, std::size_t tablet) const;
  void LoadLog();
  std::optional<Evaluation> FromLogLine(const nlohmann::json& line, const std::string& where) const;
  void CheckFinite(const Evaluation& e, const std::vector<double>& mean) const;
  // The evaluation at `values` from its tablets' curves on the grid (or their failures, "" if none).
  Evaluation Assemble(const std::vector<double>& values, std::vector<std::vector<double>> on_grid,
                      const std::vector<std::string>& failures, const std::vector<int>& ranks) const;
  void AppendLog(const Evaluation& e) const;

  nlohmann::json scenario_;
  std::vector<Tablet> tablets_;
  CurveSet data_;
  ParameterSpace space_;
  ObjectiveOptions options_;
  std::vector<double> weights_;
  std::string fingerprint_;
  std::map<std::vector<double>, Evaluation> cache_;
  std::set<std::vector<double>> asked_;
  std::size_t simulations_ = 0;
};

}  // namespace agglofit::calibration
