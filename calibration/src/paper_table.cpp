#include "agglofit/calibration/paper_table.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/engine/input_file.h"
#include "agglofit/engine/model_config.h"
#include "agglofit/protocol/bonded_stage.h"

namespace agglofit::calibration {

namespace {

// Checked access to the facts file, so that a wrong file is named with the JSON path rather than
// reported by the JSON library or a vector's range check without either.
const nlohmann::json& Member(const nlohmann::json& j, const std::string& key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw std::invalid_argument(where + "." + key + ": missing" + (j.is_object() ? "" : " (" + where + " is not an object)"));
  return j.at(key);
}

std::string Text(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const nlohmann::json& v = Member(j, key, where);
  if (!v.is_string())
    throw std::invalid_argument(where + "." + key + ": got " + engine::QuoteForMessage(v.dump()) + "; expected a string");
  return v.get<std::string>();
}

// Exactly two numbers: [mean, sd] or [lo, hi].
std::pair<double, double> Pair(const nlohmann::json& j, const std::string& key, const std::string& where,
                               const std::string& meaning) {
  const nlohmann::json& v = Member(j, key, where);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw std::invalid_argument(where + "." + key + ": got " + engine::QuoteForMessage(v.dump()) + "; expected " + meaning);
  return {v[0].get<double>(), v[1].get<double>()};
}

}  // namespace

std::vector<PaperVariant> ReadPaperVariants(const nlohmann::json& facts, const std::string& file) {
  const std::string root = (file.empty() ? "" : file + ": ") + "$";
  const nlohmann::json& rows = Member(Member(facts, "variants_153_MPa", root), "rows", root + ".variants_153_MPa");
  const std::string where = root + ".variants_153_MPa.rows";
  if (!rows.is_array() || rows.empty()) throw std::invalid_argument(where + ": expected a non-empty array of variants");
  std::vector<PaperVariant> out;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const nlohmann::json& r = rows[k];
    const std::string at = where + "[" + std::to_string(k) + "]";
    PaperVariant v;
    v.name = Text(r, "variant", at);
    v.mode = Text(r, "mode", at);
    std::tie(v.sigma_f, v.sigma_f_sd) = Pair(r, "sigma_f_MPa", at, "[mean, sd] in MPa");
    std::tie(v.E_b_lo, v.E_b_hi) = Pair(r, "E_b_MPa", at, "[lo, hi] in MPa");
    std::tie(v.sigma_c_lo, v.sigma_c_hi) = Pair(r, "sigma_c_MPa", at, "[lo, hi] in MPa");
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

namespace {

std::vector<double> NumberList(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const nlohmann::json& v = Member(j, key, where);
  if (!v.is_array() || v.empty() || !std::all_of(v.begin(), v.end(), [](const nlohmann::json& x) { return x.is_number(); }))
    throw std::invalid_argument(where + "." + key + ": got " + engine::QuoteForMessage(v.dump()) +
                                "; expected a non-empty array of numbers");
  return v.get<std::vector<double>>();
}

std::vector<std::string> TextList(const nlohmann::json& j, const std::string& key, const std::string& where) {
  const nlohmann::json& v = Member(j, key, where);
  if (!v.is_array() || v.empty() || !std::all_of(v.begin(), v.end(), [](const nlohmann::json& x) { return x.is_string(); }))
    throw std::invalid_argument(where + "." + key + ": got " + engine::QuoteForMessage(v.dump()) +
                                "; expected a non-empty array of strings");
  return v.get<std::vector<std::string>>();
}

PaperTableJob ReadCheckedPaperTableJob(const nlohmann::json& config, const std::string& file) {
  PaperTableJob job;
  const std::string root = file + ": $";
  const std::string facts = config.value("facts", std::string("data/paper_facts.json"));
  job.variants = ReadPaperVariants(engine::ReadJsonFile(facts), facts);
  if (config.contains("grid")) {
    job.grid_E_b = NumberList(config["grid"], "E_b_MPa", root + ".grid");
    job.grid_sigma_c = NumberList(config["grid"], "sigma_c_MPa", root + ".grid");
  }
  if (config.contains("tablet_seed") && config.contains("tablet_seeds"))
    throw std::invalid_argument(root + ": give tablet_seed or tablet_seeds, not both");
  if (config.contains("tablet_seeds")) {
    const nlohmann::json& v = config["tablet_seeds"];
    auto is_seed = [](const nlohmann::json& x) { return x.is_number_integer() && x.get<std::int64_t>() >= 0; };
    if (!v.is_array() || v.empty() || !std::all_of(v.begin(), v.end(), is_seed))
      throw std::invalid_argument(root + ".tablet_seeds: got " + engine::QuoteForMessage(v.dump()) +
                                  "; expected a non-empty array of packing seeds (non-negative integers)");
    job.tablet_seeds = v.get<std::vector<std::uint64_t>>();
  } else {
    job.tablet_seeds = {config.value("tablet_seed", std::uint64_t{1})};
  }
  if (config.contains("rule")) {
    const nlohmann::json& r = config["rule"];
    if (!r.is_string()) {
      job.rule = BreakageRuleFromJson(r, root + ".rule");
    } else {
      try {
        job.rule = ReadBreakageRule(r.get<std::string>());
      } catch (const std::exception& e) {  // which config named the file
        throw std::invalid_argument(root + ".rule: " + e.what());
      }
    }
  }
  const nlohmann::json fits = config.value("fits", nlohmann::json::object());
  for (const auto& [name, f] : fits.items()) {
    TableFit fit;
    fit.curves = TextList(f, "curves", root + ".fits." + name);
    fit.method = f.value("method", fit.method);
    fit.label = f.value("label", fit.label);
    if (f.contains("parameters")) fit.parameters = TextList(f, "parameters", root + ".fits." + name);
    // The table's columns are read by name: the fit may vary more than these two, not fewer.
    if (!FitsBond(ParameterSpace::Make(fit.parameters)))
      throw std::invalid_argument(file + ": fits." + name + ".parameters must include E_b and sigma_c (the table's columns)");
    job.fits[name] = std::move(fit);
  }
  return job;
}

}  // namespace

PaperTableJob ReadPaperTableJob(const nlohmann::json& config, const std::string& file) {
  try {
    return ReadCheckedPaperTableJob(config, file);
  } catch (const nlohmann::json::exception& e) {
    // A value of the wrong type where a default is read (config.value): name the file at least.
    throw std::invalid_argument(file + ": " + engine::QuoteForMessage(e.what(), 2 * engine::kQuoteLimit));
  }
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

// The table's relaxed tablets, every point one diametral compression on each.
class TabletSimulator {
 public:
  TabletSimulator(const nlohmann::json& scenario, const std::vector<std::uint64_t>& seeds, const std::string& cache,
                  const BreakageRule& rule)
      : scenario_(scenario), rule_(rule) {
    for (std::uint64_t seed : seeds) tablets_.push_back(PrepareTablet(scenario, seed, cache));
  }
  // Independent points, one run per tablet each, spread over the farm's ranks (each run on all of a
  // rank's threads).
  std::vector<TablePoint> Run(const std::vector<std::pair<double, double>>& points) {
    const farm::Runner run = [&](const std::vector<std::size_t>& mine) {
      std::vector<std::string> out;
      for (std::size_t i : mine) {
        const TablePoint p = RunOne(points[i].first, points[i].second);
        const std::vector<std::uint8_t> b =
            nlohmann::json::to_cbor({{"sigma_f", p.sigma_f}, {"sigma_f_sd", p.sigma_f_sd}, {"mode", p.mode}});
        out.emplace_back(b.begin(), b.end());
      }
      return out;
    };
    const std::vector<std::string> got = farm::Spread(farm::RoundRobin(points.size()), run, "points of the table's sweep");
    std::vector<TablePoint> out;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const nlohmann::json r = nlohmann::json::from_cbor(got[i].begin(), got[i].end());
      out.push_back({points[i].first, points[i].second, r.at("sigma_f").get<double>(), r.at("mode").get<std::string>(),
                     r.at("sigma_f_sd").get<double>()});
    }
    runs_ += points.size() * tablets_.size();
    return out;
  }
  std::size_t runs() const { return runs_; }

 private:
  TablePoint RunOne(double E_b, double sigma_c) const {
    nlohmann::json j = scenario_;
    ParameterSpace::Default().Apply({E_b, sigma_c}, j);
    std::vector<double> peaks;
    std::vector<BreakageClassification> modes;
    for (const Tablet& tablet : tablets_) {
      const protocol::ProtocolResult r = protocol::RunBondedStage(tablet.state, j);
      const SimulatedCurve c = FromCurveRows(r.diametral.curve, "simulated");
      peaks.push_back(r.diametral.curve[r.diametral.peak_row].sigma1 / 1e6);
      modes.push_back(ClassifyBreakage(c.curve, c.extras, rule_));
    }
    double mean = 0.0, ss = 0.0;
    for (double p : peaks) mean += p / static_cast<double>(peaks.size());
    for (double p : peaks) ss += (p - mean) * (p - mean);
    const double sd = peaks.size() > 1 ? std::sqrt(ss / static_cast<double>(peaks.size() - 1)) : 0.0;
    return {E_b, sigma_c, mean, std::string(ToString(CombineClassifications(modes).mode)), sd};
  }

  nlohmann::json scenario_;
  BreakageRule rule_;
  std::vector<Tablet> tablets_;
  std::size_t runs_ = 0;
};

FitJob VariantFitJob(const PaperTableJob& job, const TableFit& f) {
  FitJob fit;
  fit.scenario = job.scenario;
  fit.curves = f.curves;
  fit.parameters = f.parameters;
  fit.tablet_seeds = job.tablet_seeds;
  fit.cache = job.cache;
  fit.fit.method = f.method;
  return fit;
}

// Every fit's curves are read and checked before the tablet is prepared and the grid is run (hours):
// a bad curve file is refused now, not after them.
void CheckFitCurves(const PaperTableJob& job) {
  for (const auto& [name, f] : job.fits) {
    std::vector<Curve> curves;
    std::vector<std::string> warnings;  // the fit itself reports them
    for (const std::string& file : f.curves)
      for (Curve& c : ReadCurves(file, {}, warnings)) curves.push_back(std::move(c));
    (void)Resample(std::move(curves));
  }
}

}  // namespace

PaperTable RunPaperTable(const PaperTableJob& job) {
  CheckFitCurves(job);
  PaperTable table;
  TabletSimulator sim(job.scenario, job.tablet_seeds, job.cache, job.rule);
  // The sweep: the forward points and the grid's, in rounds of one point per rank (progress after
  // each round; one rank: point after point, as ever).
  std::vector<std::pair<double, double>> points;
  for (const PaperVariant& v : job.variants) points.emplace_back(v.E_b(), v.sigma_c());
  for (double e : job.grid_E_b)
    for (double s : job.grid_sigma_c) points.emplace_back(e, s);
  const std::size_t cells = job.grid_E_b.size() * job.grid_sigma_c.size(), K = static_cast<std::size_t>(farm::Size());
  std::vector<TablePoint> forward;
  for (std::size_t first = 0; first < points.size(); first += K) {
    const std::size_t last = std::min(points.size(), first + K);
    const std::vector<TablePoint> round = sim.Run({points.begin() + static_cast<std::ptrdiff_t>(first),
                                                   points.begin() + static_cast<std::ptrdiff_t>(last)});
    for (std::size_t i = first; i < last; ++i) {
      const TablePoint& p = round[i - first];
      if (i < job.variants.size()) {
        forward.push_back(p);
        if (job.on_forward) job.on_forward(job.variants[i], p);
      } else {
        table.grid.push_back(p);
        if (job.on_grid_point) job.on_grid_point(table.grid.size(), cells, p);
      }
    }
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
