// agglofit._core: the library calls behind the command line's verbs (app/*.cpp), for Python.
// Dicts and lists go in and out as JSON documents; curves come out as NumPy arrays named like the
// columns of the CSV files (units in the names). agglofit's error types become Python exception
// classes with the same messages. Progress goes to an optional Python callback; every report first
// checks for Ctrl-C (PyErr_CheckSignals), so a long run stops with KeyboardInterrupt at its next one.
// Tablets prepared one per thread report nothing: the calling thread checks for Ctrl-C every 50 ms
// meanwhile and stops them all (PrepareTablets' `interrupted`).
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <omp.h>

#include <algorithm>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/fit_run.h"
#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/calibration/mode_map.h"
#include "agglofit/calibration/paper_table.h"
#include "agglofit/calibration/twins.h"
#include "agglofit/engine/checkpoint.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/engine/lammps_data.h"
#include "agglofit/engine/model_config.h"
#include "agglofit/engine/time_step_guard.h"
#include "agglofit/protocol/bonded_stage.h"
#include "agglofit/protocol/protocol.h"
#include "agglofit/protocol/scenario_file.h"
#include "protocol_outputs.h"

namespace py = pybind11;
using namespace py::literals;

namespace agglofit::python {

namespace {

using namespace agglofit::protocol;
using namespace agglofit::calibration;

// -- JSON documents through Python's json module (the library's readers then check them by path).
nlohmann::json ToJson(const py::handle& obj) {
  const std::string text = py::module_::import("json").attr("dumps")(obj).cast<std::string>();
  return nlohmann::json::parse(text);
}

py::object FromJson(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// -- progress and Ctrl-C
// The reports of one library call. An exception raised here (KeyboardInterrupt, or whatever the
// callback raised) is kept: the library may catch it on its way out (a fitter that stops, a failed
// point that becomes infeasible), so every later report raises it again and Run() raises it at the end.
class Reporter {
 public:
  explicit Reporter(py::object callback) : callback_(std::move(callback)), thread_(std::this_thread::get_id()) {}

  // `event` builds the dict handed to the callback. Reports from other threads (tablets prepared one
  // per OpenMP thread) are dropped: only the calling thread holds the interpreter. So are those from
  // inside a parallel region, which no exception may leave.
  template <class Event>
  void Report(Event&& event) {
    if (std::this_thread::get_id() != thread_ || omp_in_parallel()) return;
    if (error_) throw *error_;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (!callback_.is_none()) callback_(event());
    } catch (py::error_already_set& e) {
      error_ = std::make_shared<py::error_already_set>(e);
      throw;
    }
  }

  // Whether the call should stop: Ctrl-C (or an exception a report raised) since it began. The library
  // asks on the calling thread, also inside a parallel region (tablets prepared one per thread), so
  // nothing is raised here: the library stops, and Run() raises the KeyboardInterrupt.
  bool Interrupted() {
    if (std::this_thread::get_id() != thread_) return false;
    if (!error_ && PyErr_CheckSignals() != 0) error_ = std::make_shared<py::error_already_set>();
    return error_ != nullptr;
  }

  // Runs a library call; the first exception a report raised wins over what the library made of it.
  template <class Call>
  auto Run(Call&& call) -> decltype(call()) {
    try {
      if constexpr (std::is_void_v<decltype(call())>) {
        call();
        if (error_) throw *error_;
      } else {
        auto result = call();
        if (error_) throw *error_;
        return result;
      }
    } catch (py::error_already_set&) {
      throw;
    } catch (...) {
      if (error_) throw *error_;
      throw;
    }
  }

  ProtocolOptions::Progress StageProgress() {
    return [this](const ProgressInfo& p) {
      Report([&] {
        return py::dict("event"_a = "stage", "stage"_a = p.stage, "steps"_a = p.stage_steps,
                        "quantity"_a = p.quantity, "fraction"_a = p.fraction,
                        "steps_per_second"_a = p.steps_per_second, "eta_seconds"_a = p.eta_seconds);
      });
    };
  }

  void Message(const std::string& kind, const std::string& text) {
    Report([&] { return py::dict("event"_a = kind, "message"_a = text); });
  }

 private:
  py::object callback_;
  std::thread::id thread_;
  std::shared_ptr<py::error_already_set> error_;
};

PreparationProgress Preparation(Reporter& r) {
  PreparationProgress p;
  p.one_per_thread = [&r](std::size_t n, std::size_t side) {
    r.Message("message", "preparing " + std::to_string(n) + " tablets, " +
                             (side == n ? std::string("one per thread") : std::to_string(side) + " of them one per thread"));
  };
  p.seed_replaced = [&r](std::uint64_t seed, const std::string& why) {
    r.Message("warning", "packing seed " + std::to_string(seed) + " replaced: " + why);
  };
  p.stage = r.StageProgress();
  p.interrupted = [&r] { return r.Interrupted(); };
  return p;
}

// -- scenarios: a dict, a JSON file, or None (the default scenario), then "path=value" overrides.
LoadedScenario Load(const py::object& scenario, const std::vector<std::string>& sets) {
  if (scenario.is_none()) return LoadScenario("", sets);
  if (py::isinstance<py::str>(scenario) || py::hasattr(scenario, "__fspath__"))
    return LoadScenario(py::str(py::module_::import("os").attr("fspath")(scenario)).cast<std::string>(), sets);
  return LoadScenario("", sets, ScenarioFallback{ToJson(scenario), "$"});
}

// -- arrays
template <class T>
py::array_t<T> Array(const std::vector<T>& v) {
  return py::array_t<T>(static_cast<py::ssize_t>(v.size()), v.data());
}

template <class Row, class Field>
py::array_t<double> Column(const std::vector<Row>& rows, Field field, double unit = 1.0) {
  std::vector<double> v;
  v.reserve(rows.size());
  // Divided, as the summary's scalars are (sigma_f_MPa = sigma1 / 1e6): x * 1e-6 can differ by an ulp.
  for (const Row& r : rows) v.push_back(static_cast<double>(field(r)) / unit);
  return Array(v);
}

template <class Row, class Field>
py::array_t<std::int64_t> Counts(const std::vector<Row>& rows, Field field) {
  std::vector<std::int64_t> v;
  v.reserve(rows.size());
  for (const Row& r : rows) v.push_back(static_cast<std::int64_t>(field(r)));
  return Array(v);
}

// The diametral stage's rows, one array per column of simulate's curve.csv (the same names).
py::dict CurveArrays(const std::vector<CurveRow>& c) {
  py::dict d;
  d["dLD"] = Column(c, [](const CurveRow& r) { return r.dLD; });
  d["sigma1_MPa"] = Column(c, [](const CurveRow& r) { return r.sigma1; }, 1e6);
  d["force_top_N"] = Column(c, [](const CurveRow& r) { return r.force_top; });
  d["force_bottom_N"] = Column(c, [](const CurveRow& r) { return r.force_bottom; });
  d["bonds_intact"] = Counts(c, [](const CurveRow& r) { return r.bonds_intact; });
  d["bonds_broken"] = Counts(c, [](const CurveRow& r) { return r.bonds_broken; });
  d["tension_breaks"] = Counts(c, [](const CurveRow& r) { return r.tension_breaks; });
  d["shear_breaks"] = Counts(c, [](const CurveRow& r) { return r.shear_breaks; });
  d["break_rate_norm"] = Column(c, [](const CurveRow& r) { return r.break_rate; });
  d["kinetic_energy_J"] = Column(c, [](const CurveRow& r) { return r.kinetic_energy; });
  d["kinetic_energy_ratio"] = Column(c, [](const CurveRow& r) { return r.kinetic_energy_ratio; });
  d["mean_abs_fn_N"] = Column(c, [](const CurveRow& r) { return r.mean_abs_fn; });
  d["CN"] = Column(c, [](const CurveRow& r) { return r.coordination; });
  d["BCN"] = Column(c, [](const CurveRow& r) { return r.bond_coordination; });
  d["step"] = Counts(c, [](const CurveRow& r) { return r.step; });
  d["time_s"] = Column(c, [](const CurveRow& r) { return r.time; });
  return d;
}

// compaction.csv's columns (the stage as its name).
py::dict CompactionArrays(const std::vector<CompactionRow>& c) {
  py::list stages;
  for (const CompactionRow& r : c) stages.append(StageName(r.stage));
  py::dict d;
  d["stage"] = stages;
  d["step"] = Counts(c, [](const CompactionRow& r) { return r.step; });
  d["time_s"] = Column(c, [](const CompactionRow& r) { return r.time; });
  d["piston_z_m"] = Column(c, [](const CompactionRow& r) { return r.piston_z; });
  d["sigma_z_MPa"] = Column(c, [](const CompactionRow& r) { return r.sigma_z; }, 1e6);
  d["porosity"] = Column(c, [](const CompactionRow& r) { return r.porosity; });
  d["contacts_per_particle"] = Column(c, [](const CompactionRow& r) { return r.coordination; });
  return d;
}

py::dict ProfileArrays(const std::vector<ProfilePoint>& p) {
  py::dict d;
  d["y_over_D"] = Column(p, [](const ProfilePoint& x) { return x.y_over_D; });
  d["sigma_x_MPa"] = Column(p, [](const ProfilePoint& x) { return x.sigma_x; }, 1e6);
  d["sigma_x_over_max"] = Column(p, [](const ProfilePoint& x) { return x.normalised; });
  return d;
}

// A protocol run as simulate reports it: summary.json's values, the record, and the arrays.
py::dict ResultDict(const ProtocolResult& r) {
  py::dict d = FromJson(app::Summary(r));
  d["record"] = FromJson(r.record.ToJson());
  d["peak_row"] = r.diametral.peak_row;
  d["curve"] = CurveArrays(r.diametral.curve);
  d["compaction"] = CompactionArrays(r.record.compaction);
  d["profile"] = ProfileArrays(r.diametral.profile);
  return d;
}

// -- run_scenario: simulate's library calls (the whole protocol, or the stages after a checkpoint).
py::dict RunScenario(const py::object& scenario, const std::vector<std::string>& sets, const std::string& from,
                     const std::string& checkpoint_dir, const std::string& last_stage, double progress_seconds,
                     const py::object& progress) {
  Reporter reporter(progress);
  std::optional<ProtocolCheckpoint> start;
  if (!from.empty()) start = ReadProtocolCheckpoint(from);
  LoadedScenario loaded;
  if (scenario.is_none() && start) loaded = LoadScenario("", sets, ScenarioFallback{start->scenario, from + " (its scenario): $"});
  else loaded = Load(scenario, sets);
  ProtocolOptions opt;
  opt.checkpoint_dir = checkpoint_dir;
  opt.last_stage = StageNamed(last_stage);
  opt.progress_seconds = progress_seconds;
  opt.progress = reporter.StageProgress();
  opt.on_stage_end = [&reporter](Stage s, const Simulation&, const ProtocolRecord& rec) {
    const StageRecord& done = rec.stages.back();
    reporter.Report([&] {
      return py::dict("event"_a = "stage_end", "stage"_a = StageName(s), "steps"_a = done.steps,
                      "wall_seconds"_a = done.wall_seconds, "stop"_a = done.stop);
    });
  };
  const std::string file = py::isinstance<py::str>(scenario) ? scenario.cast<std::string>() : "";
  const ProtocolResult r = reporter.Run([&] {
    return NamingScenarioFile(file, [&] {
      if (start && start->record.completed == static_cast<int>(Stage::kDiametral)) {
        CheckResumable(start->scenario, start->record.completed, loaded.parsed.resolved);
        return RunBondedStage(std::move(*start), loaded.parsed.resolved, opt);
      }
      return RunProtocol(loaded.parsed, opt, std::move(start));
    });
  });
  return ResultDict(r);
}

// -- synthesise: synth's library call (twins at known bond parameters).
py::list Synthesise(double E_b_MPa, double sigma_c_MPa, const py::object& scenario,
                    const std::vector<std::string>& sets, std::size_t replicates, std::uint64_t first_seed,
                    const std::string& cache, const py::object& progress) {
  Reporter reporter(progress);
  TwinJob job;
  job.scenario = Load(scenario, sets).given;
  job.E_b_MPa = E_b_MPa, job.sigma_c_MPa = sigma_c_MPa;
  job.first_seed = first_seed;
  job.replicates = replicates;
  job.cache = cache;
  job.preparation = Preparation(reporter);
  py::list twins;
  reporter.Run([&] {
    SynthesiseTwins(job, [&](const Twin& t) {
      py::dict d = ResultDict(t.result);
      d["replicate"] = t.replicate;
      d["packing_seed"] = t.packing_seed;
      twins.append(d);
      reporter.Report([&] {
        return py::dict("event"_a = "twin", "replicate"_a = t.replicate, "packing_seed"_a = t.packing_seed);
      });
    });
  });
  return twins;
}

// -- fit and characterise: RunFitJob (fit.json's values, the data and the fit on the grid).
struct FitArgs {
  std::vector<std::string> curves;
  py::object scenario = py::none();
  std::vector<std::string> sets;
  std::string method = FitOptions{}.method;
  std::vector<std::string> parameters{"E_b", "sigma_c"};
  std::size_t max_evaluations = FitOptions{}.max_evaluations, global_evaluations = FitOptions{}.global_evaluations;
  std::size_t tablets = 0, grid_points = 60;
  std::vector<std::uint64_t> tablet_seeds;
  double radius_m = 0.0, thickness_m = 0.0;
  std::string cache = "out/tablets", log_path;
  bool full_curve = false;
};

FitJob MakeFitJob(const FitArgs& a, Reporter& reporter) {
  FitJob job;
  job.scenario = Load(a.scenario, a.sets).given;
  job.curves = a.curves;
  job.tablet_size = {a.radius_m, a.thickness_m};
  job.grid_points = a.grid_points;
  job.parameters = a.parameters;
  job.tablet_seeds = a.tablet_seeds;
  job.tablets = a.tablets;
  job.cache = a.cache;
  job.log_path = a.log_path;
  job.fit.method = a.method;
  job.fit.max_evaluations = a.max_evaluations;
  job.fit.global_evaluations = a.global_evaluations;
  job.full_curve = a.full_curve;
  job.progress.preparation = Preparation(reporter);
  job.progress.warning = [&reporter](const std::string& w) { reporter.Message("warning", w); };
  job.progress.tablet_ready = [&reporter](std::uint64_t seed, const std::string& ckpt) {
    reporter.Message("message", "tablet of packing seed " + std::to_string(seed) + " ready: " + ckpt);
  };
  job.progress.resumed = [&reporter](std::size_t n, const std::string& log) {
    reporter.Message("message", std::to_string(n) + " evaluations reloaded from " + log);
  };
  job.progress.evaluation = [&reporter](const Evaluation& e, std::size_t count, const ParameterSpace& space) {
    reporter.Report([&] {
      py::dict values;
      for (std::size_t k = 0; k < space.size() && k < e.values.size(); ++k) values[space[k].name.c_str()] = e.values[k];
      return py::dict("event"_a = "evaluation", "count"_a = count, "values"_a = values, "ok"_a = e.ok,
                      "cost"_a = e.cost, "seconds"_a = e.seconds, "failure"_a = e.failure);
    });
  };
  return job;
}

py::dict FitDict(const FitRun& f) {
  py::dict d = FromJson(f.json);
  const auto mpa = [](const std::vector<double>& pa) {
    std::vector<double> v(pa.size());
    std::transform(pa.begin(), pa.end(), v.begin(), [](double x) { return x * 1e-6; });
    return Array(v);
  };
  // fit_curve.csv's columns.
  d["grid"] = py::dict("dLD"_a = Array(f.data.grid), "data_mean_MPa"_a = mpa(f.data.mean),
                       "data_sd_MPa"_a = mpa(f.data.sd), "weight_MPa"_a = mpa(f.weights),
                       "fit_MPa"_a = mpa(f.fitted_mean));
  if (!f.fitted_curve.empty()) d["fitted_curve"] = CurveArrays(f.fitted_curve);
  return d;
}

py::dict RunFit(const FitArgs& a, const py::object& progress) {
  Reporter reporter(progress);
  const FitJob job = MakeFitJob(a, reporter);
  const std::string file = py::isinstance<py::str>(a.scenario) ? a.scenario.cast<std::string>() : "";
  return FitDict(reporter.Run([&] { return NamingScenarioFile(file, [&] { return RunFitJob(job); }); }));
}

// -- classify
py::dict Probabilities(double b, double s, double d) {
  return py::dict("brittle"_a = b, "semi_brittle"_a = s, "ductile"_a = d);
}

py::object Optional(const std::optional<double>& v) { return v ? py::object(py::float_(*v)) : py::object(py::none()); }

py::dict ClassificationDict(const Curve& curve, const BreakageClassification& c) {
  const BreakageFeatures& f = c.features;
  py::dict features("peak_MPa"_a = f.peak_Pa / 1e6, "peak_dLD"_a = f.peak_dLD, "record_end_dLD"_a = f.record_end_dLD,
                    "peak_at_end"_a = f.peak_at_end, "drop_after_peak"_a = f.drop_after_peak,
                    "steepest_drop"_a = f.steepest_drop, "fall_rate"_a = Optional(f.fall_rate),
                    "plateau_length"_a = f.plateau_length, "peak_roundness"_a = f.peak_roundness,
                    "secant_to_tangent"_a = f.secant_to_tangent, "energy_ratio"_a = f.energy_ratio,
                    "break_rate_peak"_a = Optional(f.break_rate_peak),
                    "break_rate_sharpness"_a = Optional(f.break_rate_sharpness),
                    "kinetic_energy_jump"_a = Optional(f.kinetic_energy_jump));
  return py::dict("source"_a = curve.source, "mode"_a = std::string(ToString(c.mode)), "conclusive"_a = c.conclusive,
                  "probability"_a = Probabilities(c.p_brittle, c.p_semi_brittle, c.p_ductile),
                  "failure_margin"_a = c.failure_margin, "brittleness_margin"_a = c.brittleness_margin,
                  "features"_a = features);
}

std::vector<double> Doubles(const py::handle& h) { return h.cast<std::vector<double>>(); }

// One curve given as arrays (a dict with dLD and sigma1_MPa, optionally break_rate_norm and
// kinetic_energy_ratio, e.g. run_scenario's "curve"): the classifier's input.
std::pair<Curve, SimulationExtras> CurveFromArrays(const py::dict& d, const std::string& source) {
  for (const char* key : {"dLD", "sigma1_MPa"})
    if (!d.contains(key)) throw CurveError(source + ": no '" + key + "' array (expected dLD and sigma1_MPa)");
  Curve c{source, Doubles(d["dLD"]), Doubles(d["sigma1_MPa"])};
  if (c.dLD.size() != c.sigma1.size())
    throw CurveError(source + ": dLD has " + std::to_string(c.dLD.size()) + " values, sigma1_MPa " +
                     std::to_string(c.sigma1.size()));
  for (double& s : c.sigma1) s *= 1e6;
  SimulationExtras extras;
  if (d.contains("break_rate_norm")) extras.break_rate_norm = Doubles(d["break_rate_norm"]);
  if (d.contains("kinetic_energy_ratio")) extras.kinetic_energy_ratio = Doubles(d["kinetic_energy_ratio"]);
  return {std::move(c), std::move(extras)};
}

// classify's library calls: each file's curves (a replicate file gives several), or arrays; with
// several curves also the material's call, the mean of their probabilities.
// A breakage rule given as None (the shipped rule), a rule file's path, or a dict of its fields.
BreakageRule RuleOf(const py::object& rule) {
  if (rule.is_none()) return BreakageRule{};
  if (py::isinstance<py::dict>(rule)) return BreakageRuleFromJson(ToJson(rule), "rule");
  return ReadBreakageRule(py::str(py::module_::import("os").attr("fspath")(rule)).cast<std::string>());
}

py::dict Classify(const py::list& curves, double radius_m, double thickness_m, const py::object& rule_given) {
  const BreakageRule rule = RuleOf(rule_given);
  std::vector<std::pair<Curve, SimulationExtras>> inputs;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const py::handle item = curves[k];
    if (py::isinstance<py::dict>(item)) {
      inputs.push_back(CurveFromArrays(item.cast<py::dict>(), "curves[" + std::to_string(k) + "]"));
      continue;
    }
    const std::string path = py::str(py::module_::import("os").attr("fspath")(item)).cast<std::string>();
    std::vector<std::string> warnings;
    std::vector<Curve> read = ReadCurves(path, {radius_m, thickness_m}, warnings);
    const SimulationExtras extras = read.size() == 1 ? ReadSimulationExtras(path) : SimulationExtras{};
    for (Curve& c : read) inputs.emplace_back(std::move(c), extras);
  }
  if (inputs.empty()) throw std::invalid_argument("classify: no curves given");
  py::list each;
  std::vector<BreakageClassification> calls;
  for (const auto& [curve, extras] : inputs) {
    calls.push_back(ClassifyBreakage(curve, extras, rule));
    each.append(ClassificationDict(curve, calls.back()));
  }
  py::dict out("curves"_a = each);
  if (calls.size() > 1) {
    const EnsembleClassification e = CombineClassifications(calls);
    out["combined"] = py::dict("mode"_a = std::string(ToString(e.mode)), "curves"_a = e.curves,
                               "probability"_a = Probabilities(e.p_brittle, e.p_semi_brittle, e.p_ductile));
  }
  return out;
}

// characterise's library calls: the fit (with the fitted curve), the modes of the data mean and of
// the fitted curve, and the place on the paper's mode map.
py::dict Characterise(FitArgs a, const std::string& name, const std::string& facts_path, const py::object& rule_given,
                      const py::object& progress) {
  const BreakageRule rule = RuleOf(rule_given);
  const nlohmann::json facts = engine::ReadJsonFile(facts_path);
  const ModeMap map = ReadModeMap(facts, facts_path);
  const std::vector<PaperVariant> variants = ReadPaperVariants(facts, facts_path);
  if (!FitsBond(ParameterSpace::Make(a.parameters)))
    throw std::invalid_argument("characterise places E_b and sigma_c on the mode map: parameters must include both");
  a.full_curve = true;
  Reporter reporter(progress);
  FitJob job = MakeFitJob(a, reporter);
  job.check_data = [&name, &rule](const CurveSet& d) {
    (void)ClassifyBreakage(Curve{name + " (data mean)", d.grid, d.mean}, {}, rule);
  };
  const std::string file = py::isinstance<py::str>(a.scenario) ? a.scenario.cast<std::string>() : "";
  const FitRun f = reporter.Run([&] { return NamingScenarioFile(file, [&] { return RunFitJob(job); }); });
  const Curve lab{name + " (data mean)", f.data.grid, f.data.mean};
  const BreakageClassification lab_mode = ClassifyBreakage(lab, {}, rule);
  const SimulatedCurve fitted = FromCurveRows(f.fitted_curve, name + " (fitted DEM)");
  const BreakageClassification sim_mode = ClassifyBreakage(fitted.curve, fitted.extras, rule);
  const MapPoint ours = FitOnMap(map, f, name + " (fit)", std::string(ToString(sim_mode.mode)));
  py::dict d("name"_a = name, "fit"_a = FitDict(f), "mode_of_data"_a = ClassificationDict(lab, lab_mode),
             "mode_of_fitted_curve"_a = ClassificationDict(fitted.curve, sim_mode));
  d["map"] = py::dict("sigma_c_over_E_b"_a = ours.sigma_c_over_E_b, "sigma_c_over_E_b_sd"_a = ours.sigma_c_over_E_b_sd,
                      "E_b_over_E"_a = ours.E_b_over_E, "E_b_over_E_sd"_a = ours.E_b_over_E_sd,
                      "particle_E_MPa"_a = map.particle_E_MPa,
                      "region"_a = MapRegion(map, ours.sigma_c_over_E_b, ours.E_b_over_E));
  d["sigma_f_data_MPa"] = *std::max_element(f.data.mean.begin(), f.data.mean.end()) / 1e6;
  return d;
}

// -- gap: RunGap (gap.json as a dict).
py::dict Gap(const std::vector<std::string>& curves, const py::object& scenario, const std::vector<std::string>& sets,
             const std::string& conditions, const gap::GapJob& options, const py::object& progress) {
  Reporter reporter(progress);
  gap::GapJob job = options;
  job.scenario = Load(scenario, sets).given;
  if (!conditions.empty()) {
    const gap::ConditionsFile f = gap::ReadConditions(conditions, curves);
    job.conditions = f.conditions;
    if (job.held_out.empty()) job.held_out = f.held_out;
  } else {
    job.conditions = {gap::Condition{"all", nlohmann::json::object(), curves}};
  }
  job.progress = [&reporter](const std::string& line) { reporter.Message("message", line); };
  const gap::GapResult r = reporter.Run([&] { return gap::RunGap(job); });
  return FromJson(r.json);
}

}  // namespace

}  // namespace agglofit::python

PYBIND11_MODULE(_core, m) {
  using namespace agglofit;
  using namespace agglofit::python;
  m.doc() = "agglofit: bonded-particle DEM of tablets and its calibration (the library behind the command line)";

  // agglofit.Error and one subclass per error type of the library, each with its message.
  static py::exception<std::runtime_error> error(m, "Error", PyExc_RuntimeError);
  static py::exception<engine::ConfigError> config_error(m, "ConfigError", error.ptr());
  static py::exception<engine::TimeStepError> time_step_error(m, "TimeStepError", error.ptr());
  static py::exception<engine::CheckpointError> checkpoint_error(m, "CheckpointError", error.ptr());
  static py::exception<engine::DataFileError> data_file_error(m, "DataFileError", error.ptr());
  static py::exception<protocol::ProtocolError> protocol_error(m, "ProtocolError", error.ptr());
  static py::exception<calibration::CurveError> curve_error(m, "CurveError", error.ptr());
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const engine::ConfigError& e) {
      config_error(e.what());
    } catch (const engine::TimeStepError& e) {
      time_step_error(e.what());
    } catch (const engine::CheckpointError& e) {
      checkpoint_error(e.what());
    } catch (const engine::DataFileError& e) {
      data_file_error(e.what());
    } catch (const protocol::ProtocolError& e) {
      protocol_error(e.what());
    } catch (const calibration::CurveError& e) {
      curve_error(e.what());
    } catch (const py::builtin_exception&) {
      throw;  // pybind11's own (a cast that fails): its translator makes the right Python error
    } catch (const std::runtime_error& e) {
      error(e.what());  // the library's other failures (e.g. a fit whose every point was infeasible)
    }
  });

  m.def("run_scenario", &RunScenario, "scenario"_a = py::none(), "set"_a = std::vector<std::string>{},
        "from_checkpoint"_a = "", "checkpoint_dir"_a = "", "last_stage"_a = "diametral", "progress_seconds"_a = 0.5,
        "progress"_a = py::none());
  m.def("synthesise", &Synthesise, "E_b_MPa"_a, "sigma_c_MPa"_a, "scenario"_a = py::none(),
        "set"_a = std::vector<std::string>{}, "replicates"_a = 3, "first_seed"_a = 1, "cache"_a = "out/tablets",
        "progress"_a = py::none());
  m.def("classify", &Classify, "curves"_a, "radius_m"_a = 0.0, "thickness_m"_a = 0.0, "rule"_a = py::none());

  py::class_<FitArgs>(m, "FitArgs")
      .def(py::init<>())
      .def_readwrite("curves", &FitArgs::curves)
      .def_readwrite("scenario", &FitArgs::scenario)
      .def_readwrite("set", &FitArgs::sets)
      .def_readwrite("method", &FitArgs::method)
      .def_readwrite("parameters", &FitArgs::parameters)
      .def_readwrite("max_evaluations", &FitArgs::max_evaluations)
      .def_readwrite("global_evaluations", &FitArgs::global_evaluations)
      .def_readwrite("tablets", &FitArgs::tablets)
      .def_readwrite("tablet_seeds", &FitArgs::tablet_seeds)
      .def_readwrite("grid_points", &FitArgs::grid_points)
      .def_readwrite("radius_m", &FitArgs::radius_m)
      .def_readwrite("thickness_m", &FitArgs::thickness_m)
      .def_readwrite("cache", &FitArgs::cache)
      .def_readwrite("log_path", &FitArgs::log_path)
      .def_readwrite("full_curve", &FitArgs::full_curve);
  m.def("fit", &RunFit, "args"_a, "progress"_a = py::none());
  m.def("characterise", &Characterise, "args"_a, "name"_a, "facts"_a, "rule"_a = py::none(), "progress"_a = py::none());

  py::class_<calibration::gap::GapJob>(m, "GapOptions")
      .def(py::init<>())
      .def_readwrite("held_out", &calibration::gap::GapJob::held_out)
      .def_readwrite("effects", &calibration::gap::GapJob::candidates)
      .def_readwrite("grid_points", &calibration::gap::GapJob::grid_points)
      .def_readwrite("base_evaluations", &calibration::gap::GapJob::base_evaluations)
      .def_readwrite("refit_candidates", &calibration::gap::GapJob::refit_candidates)
      .def_readwrite("refit_evaluations", &calibration::gap::GapJob::refit_evaluations)
      .def_readwrite("tablet_seeds", &calibration::gap::GapJob::tablet_seeds)
      .def_readwrite("cache", &calibration::gap::GapJob::cache)
      .def_readwrite("log_path", &calibration::gap::GapJob::log_path);
  m.def("gap", &Gap, "curves"_a, "scenario"_a, "set"_a, "conditions"_a, "options"_a, "progress"_a = py::none());
}
