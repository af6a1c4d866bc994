// `agglofit synth`: synthetic twin curves at known bond parameters (never measurements);
// `agglofit fit`: E_b and sigma_c (or other parameters) fitted to sigma_1(dL/D) curves;
// `agglofit characterise`: fit, breakage mode, and the place on the paper's mode map.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/calibration/curve_csv.h"
#include "agglofit/calibration/fit_run.h"
#include "agglofit/calibration/mode_map.h"
#include "agglofit/calibration/twins.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/protocol/scenario_file.h"
#include "classification_report.h"
#include "commands.h"
#include "fit_report.h"
#include "map_labels.h"
#include "outputs.h"
#include "plot.h"
#include "progress_line.h"
#include "protocol_outputs.h"
#include "report_html.h"

namespace agglofit::app {

namespace {

using namespace agglofit::engine;
using namespace agglofit::protocol;
using namespace agglofit::calibration;

struct SynthOptions {
  double E_b_MPa = 220.0, sigma_c_MPa = 12.0;
  int replicates = 3;
  std::uint64_t seed = 1;
  bool discard_unseated = false;
  std::string config, out = "out/synth", cache = "out/tablets";
  std::vector<std::string> sets;
};

void RunSynth(const SynthOptions& o) {
  std::vector<std::string> names{"synth.json"};
  for (int r = 1; r <= o.replicates; ++r) names.push_back("replicate_" + std::to_string(r) + ".csv");
  engine::OutputFolder folder = OpenOutputs(o.out, "synth", names);
  TwinJob job;
  job.scenario = LoadScenario(o.config, o.sets).given;
  job.E_b_MPa = o.E_b_MPa, job.sigma_c_MPa = o.sigma_c_MPa;
  job.first_seed = o.seed;
  job.replicates = static_cast<std::size_t>(o.replicates);
  job.discard_unseated = o.discard_unseated;
  job.cache = o.cache;
  job.preparation = StderrPreparation(o.cache);
  // What each simulated tablet measured (porosity, BCN, r_b, seating checks ...), beside the curves.
  nlohmann::json record = {{"E_b_MPa", o.E_b_MPa}, {"sigma_c_MPa", o.sigma_c_MPa}, {"replicates", nlohmann::json::array()}};
  SynthesiseTwins(job, [&](const Twin& twin) {
    const ProtocolResult& res = twin.result;
    const Scenario sc = ParseScenario(res.scenario);
    std::ostringstream s;
    s.precision(9);
    s << "# synthetic twin curve made by agglofit synth: a simulation, not a measurement\n"
      << "# E_b = " << o.E_b_MPa << " MPa, sigma_c = tau_c = " << o.sigma_c_MPa << " MPa, packing seed " << twin.packing_seed
      << ", N = " << sc.sample.particles << ", sigma_z = " << sc.compaction.sigma_z / 1e6 << " MPa\n"
      << "# tablet radius " << res.record.tablet_radius << " m, thickness " << res.record.tablet_thickness << " m\n"
      << "# break_rate_norm and kinetic_energy_ratio: the simulation's Fig. 11c-d columns (a lab curve has neither)\n";
    WriteCurveRows(s, res.diametral.curve, TwinCurveColumns());
    const std::string name = "replicate_" + std::to_string(twin.replicate + 1) + ".csv", path = o.out + "/" + name;
    folder.Write(name, s.str());
    nlohmann::json summary = Summary(res);
    summary.erase("scenario");
    record["replicates"].push_back({{"file", path}, {"packing_seed", twin.packing_seed}, {"summary", std::move(summary)}});
    folder.Write("synth.json", record.dump(2) + "\n");
    const CurveRow& peak = res.diametral.curve[res.diametral.peak_row];
    StderrProgress().Line(Printf("  %s (packing seed %llu): sigma_f %.4f MPa at dL/D %.4f", path.c_str(),
                                 static_cast<unsigned long long>(twin.packing_seed), peak.sigma1 / 1e6, peak.dLD));
  });
  folder.Complete();
}

// The command line's fit options: where the scenario and outputs are, and the library's job.
struct FitCommandOptions {
  std::string config, out = "out/fit";
  std::vector<std::string> sets;
  FitJob job;
};

FitRun RunFit(const FitCommandOptions& o, engine::OutputFolder& folder) {
  FitJob job = o.job;
  job.scenario = LoadScenario(o.config, o.sets).given;
  return NamingScenarioFile(o.config, [&] { return RunAndReportFit(std::move(job), folder); });
}

void RunFitCommand(const FitCommandOptions& o) {
  engine::OutputFolder folder = OpenOutputs(o.out, "fit", FitOutputs(), {kEvaluationLog});
  (void)RunFit(o, folder);
  folder.Complete();
}

struct CharacteriseOptions {
  FitCommandOptions fit;
  std::string name = "material", facts = "data/paper_facts.json";
  std::string rule;  // breakage rule file; empty: the shipped rule
};

std::string MapCsv(const std::vector<MapPoint>& points) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "name,sigma_c_over_E_b,E_b_over_E,ratio_sd,E_b_over_E_sd,mode\n";
  for (const MapPoint& p : points)
    csv << '"' << p.name << "\"," << p.sigma_c_over_E_b << ',' << p.E_b_over_E << ',' << p.sigma_c_over_E_b_sd << ','
        << p.E_b_over_E_sd << ",\"" << p.mode << "\"\n";
  return csv.str();
}

// gnuplot's single-quoted string.
std::string GnuplotQuoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
  return q + "'";
}

// mode_map.png: the paper's three regions (and the transition band between semi-brittle and ductile),
// the paper's variants (the first `variants` rows of mode_map.csv) with their names where they do
// not overlap, and this material.
void WriteMapPlot(engine::OutputFolder& folder, const ModeMap& map, const std::vector<MapPoint>& points, std::size_t variants) {
  // The plot area is fixed in the picture (900 x 600, see plot.h), so that the labels' pixels are known.
  LogLogView view;
  view.x_lo = 0.002, view.x_hi = 1.0, view.y_lo = 0.005, view.y_hi = 3.0;
  view.width_px = (0.97 - 0.10) * 900, view.height_px = (0.91 - 0.10) * 600;
  view.char_width_px = 6.5, view.line_height_px = 13.0, view.marker_px = 7.0;
  std::vector<LabelledPoint> labelled;
  for (std::size_t k = 0; k < variants; ++k) labelled.push_back({points[k].name, points[k].sigma_c_over_E_b, points[k].E_b_over_E});
  // The material's point is an obstacle to the names too (the key names it; its own label is not drawn).
  for (std::size_t k = variants; k < points.size(); ++k)
    labelled.push_back({points[k].name, points[k].sigma_c_over_E_b, points[k].E_b_over_E});
  const std::vector<PlacedLabel> placed = PlaceLabels(labelled, view);

  std::ostringstream s;
  s << "set title 'Mode map at 153 MPa (Horabik et al. 2020, Sec. 4.1.4): the paper''s regions and variants, and this fit'\n"
    << "set lmargin at screen 0.10\nset rmargin at screen 0.97\nset bmargin at screen 0.10\nset tmargin at screen 0.91\n"
    << "set logscale xy\nset format x '%g'\nset format y '%g'\nset xlabel 'sigma_c / E_b [-]' noenhanced\n"
    << "set ylabel 'E_b / E [-]' noenhanced\nset xrange [" << view.x_lo << ":" << view.x_hi << "]\nset yrange [" << view.y_lo
    << ":" << view.y_hi << "]\nset key top right opaque box\n";
  // The regions as read from the paper's facts: brittle (a corner: E_b >= E and sigma_c < 0.01 E_b),
  // semi-brittle, the transition band, ductile.
  const double eb = map.brittle_E_b_over_E_at_least;
  auto rect = [&](int id, double x0, double y0, double x1, double y1, const char* colour) {
    s << "set object " << id << " rect from " << x0 << ", " << y0 << " to " << x1 << ", " << y1 << " fc rgb '" << colour
      << "' fs solid 0.35 noborder behind\n";
  };
  rect(1, view.x_lo, view.y_lo, map.semi_brittle_below, view.y_hi, "#d8e4f4");
  rect(2, map.semi_brittle_below, view.y_lo, map.ductile_above, view.y_hi, "#eeeeee");
  rect(3, map.ductile_above, view.y_lo, view.x_hi, view.y_hi, "#f6e0d0");
  rect(4, view.x_lo, eb, map.brittle_below, view.y_hi, "#b8c8a0");
  const double mid_transition = std::sqrt(map.semi_brittle_below * map.ductile_above);
  s << "set label 101 'brittle' at " << std::sqrt(view.x_lo * map.brittle_below) << ", " << std::sqrt(eb * view.y_hi)
    << " center font ',10'\n"
    << "set label 102 'semi-brittle' at " << std::sqrt(view.x_lo * map.semi_brittle_below) << ", 0.007 center font ',10'\n"
    << "set label 103 'transition' at " << mid_transition << ", 0.03 center rotate by 90 font ',10'\n"
    << "set label 104 'ductile' at " << std::sqrt(map.ductile_above * view.x_hi) << ", 0.007 center font ',10'\n";
  for (std::size_t k = 0; k < variants; ++k)
    s << "set label " << k + 1 << " " << GnuplotQuoted(points[k].name) << " at " << placed[k].x << ", " << placed[k].y
      << " left font ',8' noenhanced front\n";
  // gnuplot skips the header line without counting it: the variants are data points 0 .. n-1.
  const std::string last = std::to_string(variants - 1), ours = std::to_string(variants);
  s << "plot 'mode_map.csv' every ::0::" << last << " using 2:3 with points pt 7 ps 1.5 lc rgb '#2050a0' title 'paper variants', "
    << "'' every ::" << ours << "::" << ours << " using 2:3:4:5 with xyerrorbars pt 5 ps 1.5 lc rgb '#c03020' "
    << "title 'this material (1 sigma)'\n";
  const std::string why = RenderGnuplot(folder, "mode_map", s.str());
  if (!why.empty()) StderrProgress().Line("agglofit characterise: warning: no PNG: " + why);
}

void RunCharacterise(const CharacteriseOptions& o) {
  const nlohmann::json facts = ReadJsonFile(o.facts);
  const ModeMap map = ReadModeMap(facts, o.facts);
  const std::vector<PaperVariant> variants = ReadPaperVariants(facts, o.facts);
  const BreakageRule rule = o.rule.empty() ? BreakageRule{} : ReadBreakageRule(o.rule);
  if (!FitsBond(ParameterSpace::Make(o.fit.job.parameters)))
    throw std::invalid_argument("characterise places E_b and sigma_c on the mode map: --parameters must include both");
  std::vector<std::string> names = FitOutputs();
  names.insert(names.end(), {"characterise.json", "mode_map.csv", "mode_map.gp", "mode_map.png", "report.html"});
  engine::OutputFolder folder = OpenOutputs(o.fit.out, "characterise", names, {kEvaluationLog});
  FitCommandOptions fo = o.fit;
  fo.job.full_curve = true;
  // The data mean is classified after the fit: a mean that cannot be is refused before it.
  fo.job.check_data = [&o, &rule](const CurveSet& d) {
    (void)ClassifyBreakage(Curve{o.name + " (data mean)", d.grid, d.mean}, {}, rule);
  };
  const FitRun f = RunFit(fo, folder);
  const FittedBond bond = FittedBondOf(f);

  const Curve lab{o.name + " (data mean)", f.data.grid, f.data.mean};
  const BreakageClassification lab_mode = ClassifyBreakage(lab, {}, rule);
  const SimulatedCurve fitted = FromCurveRows(f.fitted_curve, o.name + " (fitted DEM)");
  const Curve& sim = fitted.curve;
  const BreakageClassification sim_mode = ClassifyBreakage(sim, fitted.extras, rule);
  PrintClassification(lab, lab_mode, rule);
  PrintClassification(sim, sim_mode, rule);

  std::vector<MapPoint> points = PaperVariantsOnMap(map, variants);
  const MapPoint ours = FitOnMap(map, f, o.name + " (fit)", std::string(ToString(sim_mode.mode)));
  points.push_back(ours);
  folder.Write("mode_map.csv", MapCsv(points));
  WriteMapPlot(folder, map, points, variants.size());

  const double peak = *std::max_element(f.data.mean.begin(), f.data.mean.end());
  const std::string region = MapRegion(map, ours.sigma_c_over_E_b, ours.E_b_over_E);
  const nlohmann::json j = {
      {"name", o.name},
      {"fit", f.json},
      {"mode_of_data", ClassificationToJson(lab, lab_mode)},
      {"mode_of_fitted_curve", ClassificationToJson(sim, sim_mode)},
      {"map", {{"sigma_c_over_E_b", ours.sigma_c_over_E_b}, {"sigma_c_over_E_b_sd", ours.sigma_c_over_E_b_sd},
               {"E_b_over_E", ours.E_b_over_E}, {"E_b_over_E_sd", ours.E_b_over_E_sd},
               {"particle_E_MPa", map.particle_E_MPa}, {"region", region}}},
      {"sigma_f_data_MPa", peak / 1e6}};
  folder.Write("characterise.json", j.dump(2) + "\n");
  folder.Write("report.html", CharacteriseReportHtml(j, o.fit.out));  // after the PNGs it embeds
  std::printf("\n| material | E_b [MPa] | sigma_c [MPa] | sigma_f data [MPa] | mode (data) | mode (fitted DEM) | map region |\n"
              "|---|---|---|---|---|---|---|\n| %s | %.4g +- %.2g | %.4g +- %.2g | %.3f | %s | %s | %s |\n",
              o.name.c_str(), bond.E_b, bond.E_b_sd, bond.sigma_c, bond.sigma_c_sd, peak / 1e6,
              std::string(ToString(lab_mode.mode)).c_str(), std::string(ToString(sim_mode.mode)).c_str(), region.c_str());
  folder.Complete();
  std::printf("outputs in %s: report.html, characterise.json, mode_map.png, mode_map.csv, fit.png, fit.json, fit_curve.csv, "
              "complete.json\n",
              o.fit.out.c_str());
}

}  // namespace

void RegisterSynth(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd = app.add_subcommand("synth", "synthetic twin curves at known E_b, sigma_c (simulations, not measurements)");
  cmd->add_option("--Eb", o->E_b_MPa, "bond Young's modulus [MPa]")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--sigma-c", o->sigma_c_MPa, "bond strength sigma_c = tau_c [MPa]")->required()->check(CLI::PositiveNumber);
  cmd->add_option("--replicates", o->replicates, "replicates, one packing seed each")->check(CLI::Range(1, 100));
  cmd->add_option("--seed", o->seed, "first packing seed");
  cmd->add_flag("--discard-unseated", o->discard_unseated,
                "replace a tablet that slid or rolled between the platens (seating check) by the next seed, as a lab "
                "discards it (at most 4 x replicates seeds)");
  cmd->add_option("--config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o->cache, "folder of prepared tablets")->capture_default_str();
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  AddThreadsOption(cmd);
  cmd->callback([o] { RunSynth(*o); });
}

namespace {

void AddFitOptions(CLI::App* cmd, FitCommandOptions& o) {
  FitJob& job = o.job;
  // The last --out / --cache wins, so a script's defaults can be overridden by its arguments.
  cmd->add_option("--out", o.out, "output folder")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  cmd->add_option("--method", job.fit.method, "ceres or nlopt")->check(CLI::IsMember({"nlopt", "ceres"}))->capture_default_str();
  cmd->add_option("--parameters", job.parameters, "parameters to fit, NAME[:LO:HI[:log|lin]]: E_b, sigma_c (tau_c follows it unless fitted), tau_c, "
                  "bond_radius, <effect>.<parameter>, or any dotted scenario key with bounds")->delimiter(',');
  // Checked as text: a negative count would wrap round to an unlimited budget in the unsigned option.
  cmd->add_option("--max-evaluations", job.fit.max_evaluations, "DEM evaluation budget")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--global-evaluations", job.fit.global_evaluations, "NLopt: evaluations of the global stage")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--plateau-start-evaluations", job.plateau_start_evaluations,
                  "evaluations that lower the bond strengths when the fit's start is on the plateau of unbroken bonds (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--plateau-restart-evaluations", job.plateau_restart_evaluations,
                  "evaluations of the local restart when the fit ends on the plateau of unbroken bonds (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  CLI::Option* seeds =
      cmd->add_option("--tablet-seeds", job.tablet_seeds, "packing seeds of the tablets fitted at once")->delimiter(',');
  cmd->add_option("--tablets", job.tablets,
                  "fit this many tablets at once, packing seeds 1.. (a seed whose compaction fails is replaced); "
                  "default: as many as replicate curves")
      ->check(CLI::Range(1, 1000))
      ->excludes(seeds);
  cmd->add_option("--radius-m", job.tablet_size.radius_m, "tablet radius, for displacement/force curves [m]");
  cmd->add_option("--thickness-m", job.tablet_size.thickness_m, "tablet thickness, for displacement/force curves [m]");
  cmd->add_option("--set", o.sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", job.cache, "folder of prepared tablets")
      ->capture_default_str()
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  AddThreadsOption(cmd);
}

}  // namespace

void RegisterFit(CLI::App& app) {
  auto o = std::make_shared<FitCommandOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "fit bond parameters to sigma_1(dL/D) curves (Ceres or NLopt)");
  cmd->add_option("config", o->config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--curves", o->job.curves, "curve CSV files (dLD,sigma1_MPa or displacement_m,force_N)")
      ->required()->check(CLI::ExistingFile);
  AddFitOptions(cmd, *o);
  cmd->callback([o] { RunFitCommand(*o); });
}

void RegisterCharacterise(CLI::App& app) {
  auto o = std::make_shared<CharacteriseOptions>();
  o->fit.out = "out/characterise";
  CLI::App* cmd = app.add_subcommand(
      "characterise", "fit, classify and place a material on the paper's mode map (sigma_c/E_b, E_b/E)");
  cmd->add_option("curves", o->fit.job.curves, "curve CSV files of one material (replicates)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--config", o->fit.config, "scenario JSON (default: the default scenario)")->check(CLI::ExistingFile);
  cmd->add_option("--name", o->name, "material name for the table row")->capture_default_str();
  cmd->add_option("--facts", o->facts, "the paper's facts (variants for the map)")->check(CLI::ExistingFile)->capture_default_str();
  cmd->add_option("--rule", o->rule, "breakage rule file (agglofit train-rule; default: the shipped rule)")
      ->check(CLI::ExistingFile);
  AddFitOptions(cmd, o->fit);
  cmd->callback([o] { RunCharacterise(*o); });
}

}  // namespace agglofit::app
