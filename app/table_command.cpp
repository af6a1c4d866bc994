// `agglofit table CONFIG --out DIR`: the paper's six variants (Sec. 4.1.6, Fig. 9) beside ours.
//  (a) forward: sigma_f and the breakage mode simulated at the paper's E_b and sigma_c (the middle of
//      a reported range);
//  (b) inverse: the cells of an (E_b, sigma_c) grid whose simulated sigma_f lies within the reported
//      sigma_f +- sd and whose mode matches the reported one; whether the paper's point lies in that
//      region (inside the box the consistent cells span, widened by half a grid step);
//  (c) fitted: where the config lists curves for a variant, E_b and sigma_c fitted to them, with 1-sigma.
// One relaxed tablet serves every run: each point costs one diametral compression.
//
// CONFIG (JSON; every key optional):
//   {"scenario": {...} or "path.json",            the protocol (default: the default scenario)
//    "facts": "data/paper_facts.json",
//    "tablet_seed": 1,
//    "grid": {"E_b_MPa": [...], "sigma_c_MPa": [...]},
//    "fits": {"PS": {"curves": ["a.csv", ...], "method": "ceres", "label": "synthetic twins",
//                    "parameters": ["E_b", "sigma_c", ...] (as fit --parameters; E_b and sigma_c included)}}}
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/protocol/bonded_stage.h"
#include "commands.h"
#include "fit_run.h"
#include "protocol_outputs.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;
using namespace agglofit::protocol;
using namespace agglofit::calibration;

struct TableOptions {
  std::string config, out = "out/table", cache = "out/tablets";
  std::vector<std::string> sets;
};

struct Point {
  double E_b = 0, sigma_c = 0;  // [MPa]
  double sigma_f = 0;           // [MPa]
  std::string mode;
};

struct Variant {
  std::string name, mode;
  double sigma_f = 0, sigma_f_sd = 0;        // [MPa], lab
  double E_b_lo = 0, E_b_hi = 0, sigma_c_lo = 0, sigma_c_hi = 0;  // [MPa], the paper's fit
  double E_b() const { return 0.5 * (E_b_lo + E_b_hi); }
  double sigma_c() const { return 0.5 * (sigma_c_lo + sigma_c_hi); }
};

std::vector<Variant> ReadVariants(const nlohmann::json& facts) {
  std::vector<Variant> out;
  for (const auto& r : facts.at("variants_153_MPa").at("rows")) {
    Variant v;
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

// Whether a simulated mode agrees with the paper's label; "semi-brittle (some brittle)" admits both.
bool ModeAgrees(const std::string& paper, const std::string& ours) {
  if (ours == "semi-brittle") return paper.rfind("semi-brittle", 0) == 0;
  if (ours == "brittle") return paper == "brittle" || paper.find("some brittle") != std::string::npos;
  return paper == ours;
}

class Simulator {
 public:
  Simulator(const nlohmann::json& base, std::uint64_t seed, const std::string& cache)
      : base_(base), tablet_(PrepareTablet(base, seed, cache)) {}
  Point Run(double E_b, double sigma_c) {
    nlohmann::json j = base_;
    ParameterSpace::Default().Apply({E_b, sigma_c}, j);
    const ProtocolResult r = RunBondedStage(tablet_.state, j);
    const SimulatedCurve c = FromCurveRows(r.diametral.curve, "simulated");
    ++runs_;
    return {E_b, sigma_c, r.diametral.curve[r.diametral.peak_row].sigma1 / 1e6,
            std::string(ToString(ClassifyBreakage(c.curve, c.extras).mode))};
  }
  std::size_t runs() const { return runs_; }

 private:
  nlohmann::json base_;
  Tablet tablet_;
  std::size_t runs_ = 0;
};

struct Inverse {
  std::vector<Point> consistent;
  double E_b_lo = 0, E_b_hi = 0, sigma_c_lo = 0, sigma_c_hi = 0;
  bool paper_inside = false;
};

// Half a grid step in log space on each side of the consistent cells' box.
Inverse InvertOnGrid(const Variant& v, const std::vector<Point>& grid, double log_step_e, double log_step_s) {
  Inverse inv;
  for (const Point& p : grid)
    if (std::abs(p.sigma_f - v.sigma_f) <= v.sigma_f_sd && ModeAgrees(v.mode, p.mode)) inv.consistent.push_back(p);
  if (inv.consistent.empty()) return inv;
  inv.E_b_lo = inv.E_b_hi = inv.consistent[0].E_b;
  inv.sigma_c_lo = inv.sigma_c_hi = inv.consistent[0].sigma_c;
  for (const Point& p : inv.consistent) {
    inv.E_b_lo = std::min(inv.E_b_lo, p.E_b), inv.E_b_hi = std::max(inv.E_b_hi, p.E_b);
    inv.sigma_c_lo = std::min(inv.sigma_c_lo, p.sigma_c), inv.sigma_c_hi = std::max(inv.sigma_c_hi, p.sigma_c);
  }
  const double fe = std::exp(0.5 * log_step_e), fs = std::exp(0.5 * log_step_s);
  inv.paper_inside = v.E_b() >= inv.E_b_lo / fe && v.E_b() <= inv.E_b_hi * fe && v.sigma_c() >= inv.sigma_c_lo / fs &&
                     v.sigma_c() <= inv.sigma_c_hi * fs;
  return inv;
}

double LogStep(const std::vector<double>& xs) {
  return xs.size() > 1 ? std::log(xs[1] / xs[0]) : 0.0;
}

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

void RunTable(const TableOptions& o) {
  const nlohmann::json config = o.config.empty() ? nlohmann::json::object() : ReadJsonFile(o.config);
  nlohmann::json base = nlohmann::json::object();
  if (config.contains("scenario"))
    base = config["scenario"].is_string() ? ReadJsonFile(config["scenario"].get<std::string>()) : config["scenario"];
  for (const std::string& s : o.sets) ApplyOverride(base, s);
  ParseScenario(base, (o.config.empty() ? std::string("$") : o.config + ": $.scenario"));
  const std::vector<Variant> variants = ReadVariants(ReadJsonFile(config.value("facts", std::string("data/paper_facts.json"))));
  const auto grid_e = config.contains("grid") ? config["grid"].at("E_b_MPa").get<std::vector<double>>()
                                              : std::vector<double>{25, 50, 100, 200, 400, 800};
  const auto grid_s = config.contains("grid") ? config["grid"].at("sigma_c_MPa").get<std::vector<double>>()
                                              : std::vector<double>{5, 7.5, 11.25, 16.9, 25.3, 38};
  std::filesystem::create_directories(o.out);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  std::fprintf(stderr, "preparing the tablet (cached in %s)\n", o.cache.c_str());
  Simulator sim(base, config.value("tablet_seed", std::uint64_t{1}), o.cache);
  std::vector<Point> forward;
  for (const Variant& v : variants) {
    forward.push_back(sim.Run(v.E_b(), v.sigma_c()));
    std::fprintf(stderr, "forward %-24s E_b %6.1f sigma_c %5.2f -> sigma_f %.3f MPa, %s (%.0f s)\n", v.name.c_str(),
                 v.E_b(), v.sigma_c(), forward.back().sigma_f, forward.back().mode.c_str(), elapsed());
  }
  std::vector<Point> grid;
  std::ostringstream grid_csv;
  grid_csv << "E_b_MPa,sigma_c_MPa,sigma_f_MPa,mode\n";
  for (double e : grid_e)
    for (double s : grid_s) {
      grid.push_back(sim.Run(e, s));
      grid_csv << e << ',' << s << ',' << grid.back().sigma_f << ',' << grid.back().mode << '\n';
      std::fprintf(stderr, "grid %zu/%zu: E_b %6.1f sigma_c %5.2f -> sigma_f %.3f MPa, %s (%.0f s)\n", grid.size(),
                   grid_e.size() * grid_s.size(), e, s, grid.back().sigma_f, grid.back().mode.c_str(), elapsed());
    }
  WriteFileAtomically(o.out + "/grid.csv", grid_csv.str());

  nlohmann::json rows = nlohmann::json::array();
  std::ostringstream md, csv;
  md << "| variant | paper E_b [MPa] | paper sigma_c [MPa] | lab sigma_f [MPa] | paper mode | (a) sim sigma_f [MPa] | (a) sim mode "
        "| (b) consistent E_b [MPa] | (b) consistent sigma_c [MPa] | (b) paper point inside | (c) fitted E_b [MPa] | (c) fitted sigma_c [MPa] |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  csv << "variant,paper_E_b_MPa,paper_sigma_c_MPa,lab_sigma_f_MPa,lab_sigma_f_sd_MPa,paper_mode,forward_sigma_f_MPa,"
         "forward_mode,consistent_cells,consistent_E_b_lo_MPa,consistent_E_b_hi_MPa,consistent_sigma_c_lo_MPa,"
         "consistent_sigma_c_hi_MPa,paper_point_inside,fitted_E_b_MPa,fitted_E_b_sd_MPa,fitted_sigma_c_MPa,fitted_sigma_c_sd_MPa\n";
  const nlohmann::json fits = config.value("fits", nlohmann::json::object());
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const Variant& v = variants[k];
    const Inverse inv = InvertOnGrid(v, grid, LogStep(grid_e), LogStep(grid_s));
    nlohmann::json row = {{"variant", v.name},
                          {"paper", {{"E_b_MPa", {v.E_b_lo, v.E_b_hi}}, {"sigma_c_MPa", {v.sigma_c_lo, v.sigma_c_hi}},
                                     {"sigma_f_MPa", {v.sigma_f, v.sigma_f_sd}}, {"mode", v.mode}}},
                          {"forward", {{"E_b_MPa", v.E_b()}, {"sigma_c_MPa", v.sigma_c()},
                                       {"sigma_f_MPa", forward[k].sigma_f}, {"mode", forward[k].mode}}},
                          {"inverse", {{"consistent_cells", inv.consistent.size()}, {"paper_point_inside", inv.paper_inside}}}};
    if (!inv.consistent.empty())
      row["inverse"].update({{"E_b_MPa", {inv.E_b_lo, inv.E_b_hi}}, {"sigma_c_MPa", {inv.sigma_c_lo, inv.sigma_c_hi}}});
    std::string fe = "-", fs = "-";
    double fit_e = NAN, fit_es = NAN, fit_s = NAN, fit_ss = NAN;
    if (fits.contains(v.name)) {
      const nlohmann::json& f = fits[v.name];
      FitCommandOptions fo;
      fo.curves = f.at("curves").get<std::vector<std::string>>();
      fo.out = o.out + "/fit_" + std::to_string(k + 1);
      fo.cache = o.cache;
      fo.fit.method = f.value("method", std::string("ceres"));
      fo.tablet_seeds = {config.value("tablet_seed", std::uint64_t{1})};
      fo.sets = o.sets;
      if (config.contains("scenario")) {
        fo.config = o.out + "/table_scenario.json";
        WriteFileAtomically(fo.config, base.dump(2) + "\n");
      }
      std::fprintf(stderr, "fitting %s to %zu curve file(s) (%.0f s)\n", v.name.c_str(), fo.curves.size(), elapsed());
      if (f.contains("parameters")) fo.parameters = f["parameters"].get<std::vector<std::string>>();
      const FitOutcome out = RunFit(fo);
      // The table's columns by name: the fit may vary more than these two.
      const ParameterSpace space = ParameterSpace::Make(fo.parameters);
      const std::size_t ie = space.Find("E_b"), is = space.Find("sigma_c");
      if (ie == space.size() || is == space.size())
        throw std::invalid_argument(o.config + ": fits." + v.name + ".parameters must include E_b and sigma_c (the table's columns)");
      fit_e = out.result.values[ie], fit_es = out.result.sigma[ie], fit_s = out.result.values[is], fit_ss = out.result.sigma[is];
      const std::string label = f.value("label", std::string("curves"));
      fe = Fixed(fit_e, 0) + " +- " + Fixed(fit_es, 0) + " (" + label + ")";
      fs = Fixed(fit_s, 2) + " +- " + Fixed(fit_ss, 2);
      row["fitted"] = out.json;
      row["fitted"]["label"] = label;
    }
    const std::string ie = inv.consistent.empty() ? "none" : Fixed(inv.E_b_lo, 0) + "-" + Fixed(inv.E_b_hi, 0);
    const std::string is = inv.consistent.empty() ? "none" : Fixed(inv.sigma_c_lo, 1) + "-" + Fixed(inv.sigma_c_hi, 1);
    md << "| " << v.name << " | " << Fixed(v.E_b_lo, 0) << (v.E_b_hi != v.E_b_lo ? "-" + Fixed(v.E_b_hi, 0) : "") << " | "
       << Fixed(v.sigma_c_lo, 1) << (v.sigma_c_hi != v.sigma_c_lo ? "-" + Fixed(v.sigma_c_hi, 1) : "") << " | "
       << Fixed(v.sigma_f, 2) << " +- " << Fixed(v.sigma_f_sd, 2) << " | " << v.mode << " | " << Fixed(forward[k].sigma_f, 3)
       << " | " << forward[k].mode << " | " << ie << " | " << is << " | " << (inv.paper_inside ? "yes" : "no") << " | " << fe
       << " | " << fs << " |\n";
    csv << '"' << v.name << "\"," << v.E_b() << ',' << v.sigma_c() << ',' << v.sigma_f << ',' << v.sigma_f_sd << ",\"" << v.mode
        << "\"," << forward[k].sigma_f << ',' << forward[k].mode << ',' << inv.consistent.size() << ','
        << (inv.consistent.empty() ? "" : std::to_string(inv.E_b_lo) + ',' + std::to_string(inv.E_b_hi) + ',' +
                                              std::to_string(inv.sigma_c_lo) + ',' + std::to_string(inv.sigma_c_hi))
        << (inv.consistent.empty() ? ",,," : "") << ',' << (inv.paper_inside ? 1 : 0) << ',' << fit_e << ',' << fit_es << ','
        << fit_s << ',' << fit_ss << '\n';
    rows.push_back(row);
  }
  md << "\n(a) at the middle of the paper's range; (b) on the grid E_b = {";
  for (std::size_t k = 0; k < grid_e.size(); ++k) md << (k ? ", " : "") << grid_e[k];
  md << "} MPa x sigma_c = {";
  for (std::size_t k = 0; k < grid_s.size(); ++k) md << (k ? ", " : "") << grid_s[k];
  md << "} MPa: cells with |sigma_f - lab| <= sd and the paper's mode. " << sim.runs() << " diametral runs on one tablet in "
     << Fixed(elapsed(), 0) << " s.\n";
  WriteFileAtomically(o.out + "/table.md", md.str());
  WriteFileAtomically(o.out + "/table.csv", csv.str());
  WriteFileAtomically(o.out + "/table.json",
                      nlohmann::json({{"rows", rows}, {"grid", {{"E_b_MPa", grid_e}, {"sigma_c_MPa", grid_s}}},
                                      {"scenario", base}, {"runs", sim.runs()}, {"wall_seconds", elapsed()}})
                              .dump(2) +
                          "\n");
  std::printf("%s\noutputs in %s: table.md, table.csv, table.json, grid.csv\n", md.str().c_str(), o.out.c_str());
}

}  // namespace

void RegisterTable(CLI::App& app) {
  auto o = std::make_shared<TableOptions>();
  CLI::App* cmd = app.add_subcommand("table", "the paper's six variants beside ours: forward, inverse and fitted");
  cmd->add_option("config", o->config, "table JSON (scenario, grid, fits; default: all defaults)")->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o->cache, "folder of prepared tablets")->capture_default_str();
  cmd->callback([o] { RunTable(*o); });
}

}  // namespace agglofit::app
