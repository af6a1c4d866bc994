#include "agglofit/calibration/paper_table.h"

#include <cmath>
#include <stdexcept>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/curve_csv.h"
#include "agglofit/engine/model_config.h"
#include "agglofit/protocol/bonded_stage.h"

namespace agglofit::calibration {

std::vector<PaperVariant> ReadPaperVariants(const nlohmann::json& facts) {
  std::vector<PaperVariant> out;
  for (const auto& r : facts.at("variants_153_MPa").at("rows")) {
    PaperVariant v;
    v.name = r.at("variant").get<std::string>();
    v.mode = r.at("mode").get<std::string>();
    const auto sf = r.at("sigma_f_MPa").get<std::vector<double>>();
    v.sigma_f = sf.at(0);
    v.sigma_f_sd = sf.at(1);
    const auto e = r.at("E_b_MPa").get<std::vector<double>>(), s = r.at("sigma_c_MPa").get<std::vector<double>>();
    v.E_b_lo = e.front(), v.E_b_hi = e.back(), v.sigma_c_lo = s.front(), v.sigma_c_hi = s.back();
    out.push_back(v);
  }
  return out;
}

bool ModeAgrees(const std::string& paper, const std::string& ours) {
  if (ours == "semi-brittle") return paper.rfind("semi-brittle", 0) == 0;
  if (ours == "brittle") return paper == "brittle" || paper.find("some brittle") != std::string::npos;
  return paper == ours;
}

Inverse InvertOnGrid(const PaperVariant& v, const std::vector<TablePoint>& grid, double log_step_e, double log_step_s) {
  Inverse inv;
  for (const TablePoint& p : grid)
    if (std::abs(p.sigma_f - v.sigma_f) <= v.sigma_f_sd && ModeAgrees(v.mode, p.mode)) inv.consistent.push_back(p);
  if (inv.consistent.empty()) return inv;
  inv.E_b_lo = inv.E_b_hi = inv.consistent[0].E_b;
  inv.sigma_c_lo = inv.sigma_c_hi = inv.consistent[0].sigma_c;
  for (const TablePoint& p : inv.consistent) {
    inv.E_b_lo = std::min(inv.E_b_lo, p.E_b), inv.E_b_hi = std::max(inv.E_b_hi, p.E_b);
    inv.sigma_c_lo = std::min(inv.sigma_c_lo, p.sigma_c), inv.sigma_c_hi = std::max(inv.sigma_c_hi, p.sigma_c);
  }
  const double fe = std::exp(0.5 * log_step_e), fs = std::exp(0.5 * log_step_s);
  inv.paper_inside = v.E_b() >= inv.E_b_lo / fe && v.E_b() <= inv.E_b_hi * fe && v.sigma_c() >= inv.sigma_c_lo / fs &&
                     v.sigma_c() <= inv.sigma_c_hi * fs;
  return inv;
}

double LogStep(const std::vector<double>& xs) { return xs.size() > 1 ? std::log(xs[1] / xs[0]) : 0.0; }

bool FitsBond(const ParameterSpace& space) {
  return space.Find("E_b") != space.size() && space.Find("sigma_c") != space.size();
}

FittedBond FittedBondOf(const FitRun& run) {
  const std::size_t ie = run.space.Find("E_b"), is = run.space.Find("sigma_c");
  if (!FitsBond(run.space)) throw std::invalid_argument("the fit does not vary both E_b and sigma_c");
  const FitResult& r = run.result;
  return {r.values[ie], r.sigma[ie], r.values[is], r.sigma[is]};
}

PaperTableJob ReadPaperTableJob(const nlohmann::json& config, const std::string& file) {
  PaperTableJob job;
  job.variants = ReadPaperVariants(engine::ReadJsonFile(config.value("facts", std::string("data/paper_facts.json"))));
  if (config.contains("grid")) {
    job.grid_E_b = config["grid"].at("E_b_MPa").get<std::vector<double>>();
    job.grid_sigma_c = config["grid"].at("sigma_c_MPa").get<std::vector<double>>();
  }
  job.tablet_seed = config.value("tablet_seed", std::uint64_t{1});
  const nlohmann::json fits = config.value("fits", nlohmann::json::object());
  for (const auto& [name, f] : fits.items()) {
    TableFit fit;
    fit.curves = f.at("curves").get<std::vector<std::string>>();
    fit.method = f.value("method", fit.method);
    fit.label = f.value("label", fit.label);
    if (f.contains("parameters")) fit.parameters = f["parameters"].get<std::vector<std::string>>();
    // The table's columns are read by name: the fit may vary more than these two, not fewer.
    if (!FitsBond(ParameterSpace::Make(fit.parameters)))
      throw std::invalid_argument(file + ": fits." + name + ".parameters must include E_b and sigma_c (the table's columns)");
    job.fits[name] = std::move(fit);
  }
  return job;
}

std::optional<protocol::ScenarioFallback> TableScenario(const nlohmann::json& config, const std::string& file) {
  if (file.empty()) return std::nullopt;
  nlohmann::json scenario = nlohmann::json::object();
  if (config.contains("scenario"))
    scenario = config["scenario"].is_string() ? engine::ReadJsonFile(config["scenario"].get<std::string>())
                                              : config["scenario"];
  return protocol::ScenarioFallback{std::move(scenario), file + ": $.scenario"};
}

namespace {

// One relaxed tablet, every point one diametral compression on it.
class TabletSimulator {
 public:
  TabletSimulator(const nlohmann::json& scenario, std::uint64_t seed, const std::string& cache)
      : scenario_(scenario), tablet_(PrepareTablet(scenario, seed, cache)) {}
  TablePoint Run(double E_b, double sigma_c) {
    nlohmann::json j = scenario_;
    ParameterSpace::Default().Apply({E_b, sigma_c}, j);
    const protocol::ProtocolResult r = protocol::RunBondedStage(tablet_.state, j);
    const SimulatedCurve c = FromCurveRows(r.diametral.curve, "simulated");
    ++runs_;
    return {E_b, sigma_c, r.diametral.curve[r.diametral.peak_row].sigma1 / 1e6,
            std::string(ToString(ClassifyBreakage(c.curve, c.extras).mode))};
  }
  std::size_t runs() const { return runs_; }

 private:
  nlohmann::json scenario_;
  Tablet tablet_;
  std::size_t runs_ = 0;
};

FitJob VariantFitJob(const PaperTableJob& job, const TableFit& f) {
  FitJob fit;
  fit.scenario = job.scenario;
  fit.curves = f.curves;
  fit.parameters = f.parameters;
  fit.tablet_seeds = {job.tablet_seed};
  fit.cache = job.cache;
  fit.fit.method = f.method;
  return fit;
}

}  // namespace

PaperTable RunPaperTable(const PaperTableJob& job) {
  PaperTable table;
  TabletSimulator sim(job.scenario, job.tablet_seed, job.cache);
  std::vector<TablePoint> forward;
  for (const PaperVariant& v : job.variants) {
    forward.push_back(sim.Run(v.E_b(), v.sigma_c()));
    if (job.on_forward) job.on_forward(v, forward.back());
  }
  const std::size_t cells = job.grid_E_b.size() * job.grid_sigma_c.size();
  for (double e : job.grid_E_b)
    for (double s : job.grid_sigma_c) {
      table.grid.push_back(sim.Run(e, s));
      if (job.on_grid_point) job.on_grid_point(table.grid.size(), cells, table.grid.back());
    }
  if (job.on_grid_done) job.on_grid_done(table.grid);
  for (std::size_t k = 0; k < job.variants.size(); ++k) {
    const PaperVariant& v = job.variants[k];
    PaperTableRow row{v, forward[k], InvertOnGrid(v, table.grid, LogStep(job.grid_E_b), LogStep(job.grid_sigma_c)),
                      std::nullopt, ""};
    if (const auto f = job.fits.find(v.name); f != job.fits.end()) {
      row.fit = job.run_fit(k, v, VariantFitJob(job, f->second));
      row.fit_label = f->second.label;
    }
    table.rows.push_back(std::move(row));
  }
  table.runs = sim.runs();
  return table;
}

}  // namespace agglofit::calibration
