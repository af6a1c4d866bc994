// `agglofit classify`: the breakage mode (brittle, semi-brittle, ductile) of sigma_1(dL/D) curves, lab or
// simulated, with the probabilities and the features the rule used; given several curves, also the mode
// of the material they come from (the mean of their probabilities).
#include <array>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "agglofit/calibration/breakage_mode.h"
#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/engine/file_publish.h"
#include "classification_report.h"
#include "commands.h"

namespace agglofit::app {

using namespace agglofit::calibration;

namespace {

struct ClassifyOptions {
  std::vector<std::string> curves;
  bool json = false;
  double radius_m = 0.0, thickness_m = 0.0;
  std::string rule;  // a rule file (breakage_rule.h); empty: the shipped rule
};

struct TrainRuleOptions {
  std::vector<std::string> brittle, semi_brittle;
  double radius_m = 0.0, thickness_m = 0.0;
  std::string base, out;
};

nlohmann::json Optional(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json Probabilities(double brittle, double semi_brittle, double ductile) {
  return {{"brittle", brittle}, {"semi_brittle", semi_brittle}, {"ductile", ductile}};
}

}  // namespace

nlohmann::json ClassificationToJson(const Curve& curve, const BreakageClassification& c) {
  const BreakageFeatures& f = c.features;
  return {{"source", curve.source},
          {"mode", std::string(ToString(c.mode))},
          {"conclusive", c.conclusive},
          {"probability", Probabilities(c.p_brittle, c.p_semi_brittle, c.p_ductile)},
          {"failure_margin", c.failure_margin},
          {"brittleness_margin", c.brittleness_margin},
          {"features",
           {{"peak_MPa", f.peak_Pa / 1e6},
            {"peak_dLD", f.peak_dLD},
            {"record_end_dLD", f.record_end_dLD},
            {"peak_at_end", f.peak_at_end},
            {"drop_after_peak", f.drop_after_peak},
            {"steepest_drop", f.steepest_drop},
            {"fall_rate", Optional(f.fall_rate)},
            {"plateau_length", f.plateau_length},
            {"peak_roundness", f.peak_roundness},
            {"secant_to_tangent", f.secant_to_tangent},
            {"energy_ratio", f.energy_ratio},
            {"break_rate_peak", Optional(f.break_rate_peak)},
            {"break_rate_sharpness", Optional(f.break_rate_sharpness)},
            {"kinetic_energy_jump", Optional(f.kinetic_energy_jump)}}}};
}

namespace {

void PrintRow(const char* name, const std::optional<double>& v, const char* meaning) {
  if (v) std::printf("  %-22s %9.4f   %s\n", name, *v, meaning);
  else std::printf("  %-22s %9s   %s\n", name, "-", meaning);
}

}  // namespace

void PrintClassification(const Curve& curve, const BreakageClassification& c, const BreakageRule& rule) {
  const BreakageFeatures& f = c.features;
  std::printf("%s: %s", curve.source.c_str(), std::string(ToString(c.mode)).c_str());
  if (!c.conclusive)
    std::printf(" (inconclusive: the record ends still rising, before dL/D %g)", rule.conclusive_record);
  std::printf("\n");
  std::printf("  P(brittle) %.3f   P(semi-brittle) %.3f   P(ductile) %.3f   margins: failure %+.2f, "
              "brittleness %+.2f\n",
              c.p_brittle, c.p_semi_brittle, c.p_ductile, c.failure_margin, c.brittleness_margin);
  PrintRow("peak [MPa]", f.peak_Pa / 1e6, "smoothed peak sigma_1");
  PrintRow("peak dL/D", f.peak_dLD, f.peak_at_end ? "at the end of the record (still rising)" : "");
  PrintRow("record end dL/D", f.record_end_dLD, "");
  PrintRow("drop after peak", f.drop_after_peak, "fraction of the peak lost in 0.005 of dL/D after it");
  PrintRow("steepest drop", f.steepest_drop, "largest loss in 0.005 of dL/D, fraction of the peak");
  PrintRow("fall rate 90-60 %", f.fall_rate, "fraction of the peak per 0.005 of dL/D");
  PrintRow("plateau length", f.plateau_length, "dL/D width with sigma_1 >= 90 % of the peak");
  PrintRow("peak roundness", f.peak_roundness, "1 = linear rise to a sharp peak");
  PrintRow("secant / tangent", f.secant_to_tangent, "secant modulus at the peak / steepest tangent");
  PrintRow("energy ratio", f.energy_ratio, "post-peak / pre-peak area");
  PrintRow("break rate peak", f.break_rate_peak, "smoothed Delta N / Delta L0 * D / N0 (Fig. 11c)");
  PrintRow("break rate sharpness", f.break_rate_sharpness, "peak / mean while bonds break");
  PrintRow("kinetic energy jump", f.kinetic_energy_jump, "extra ln-growth of E_k after the peak (Fig. 11d)");
}

namespace {

// Every file is read (and refused if it cannot be) before any curve is classified.
std::vector<std::pair<Curve, SimulationExtras>> ReadInputs(const std::vector<std::string>& paths, const TabletSize& size,
                                                           const char* command) {
  std::vector<std::pair<Curve, SimulationExtras>> inputs;
  for (const std::string& path : paths) {
    std::vector<std::string> warnings;
    std::vector<Curve> curves = ReadCurves(path, size, warnings);
    for (const std::string& w : warnings) std::fprintf(stderr, "agglofit %s: warning: %s\n", command, w.c_str());
    // Per-row simulation columns belong to a single curve; a replicate file gets the shape features only.
    const SimulationExtras extras = curves.size() == 1 ? ReadSimulationExtras(path) : SimulationExtras{};
    for (Curve& curve : curves) inputs.emplace_back(std::move(curve), extras);
  }
  return inputs;
}

void RunClassify(const ClassifyOptions& o) {
  const BreakageRule rule = o.rule.empty() ? BreakageRule{} : ReadBreakageRule(o.rule);
  const std::vector<std::pair<Curve, SimulationExtras>> inputs =
      ReadInputs(o.curves, {o.radius_m, o.thickness_m}, "classify");
  nlohmann::json all = nlohmann::json::array();
  std::vector<BreakageClassification> each;
  std::vector<std::string> unclassifiable;
  for (const auto& [curve, extras] : inputs) {
    try {
      each.push_back(ClassifyBreakage(curve, extras, rule));
    } catch (const CurveError& e) {
      // A single curve is refused with the reason; one of several is reported and left out of the
      // material's call (its NaN would make every combined probability NaN).
      if (inputs.size() == 1) throw;
      unclassifiable.push_back(e.what());
      if (o.json) all.push_back({{"source", curve.source}, {"unclassifiable", e.what()}});
      else std::printf("%s\n", e.what());
      continue;
    }
    if (o.json) all.push_back(ClassificationToJson(curve, each.back()));
    else PrintClassification(curve, each.back(), rule);
  }
  if (each.empty()) throw CurveError("none of the " + std::to_string(unclassifiable.size()) + " curves can be classified");
  for (const std::string& u : unclassifiable)
    std::fprintf(stderr, "agglofit classify: warning: left out of the combined call: %s\n", u.c_str());
  if (inputs.size() == 1) {
    if (o.json) std::printf("%s\n", all[0].dump(2).c_str());
    return;
  }
  // Several tablets of one material: the material's call is the mean of their probabilities.
  const EnsembleClassification e = CombineClassifications(each);
  if (o.json) {
    const nlohmann::json combined = {
        {"mode", std::string(ToString(e.mode))},
        {"curves", e.curves},
        {"unclassifiable", unclassifiable.size()},
        {"probability", Probabilities(e.p_brittle, e.p_semi_brittle, e.p_ductile)}};
    std::printf("%s\n", nlohmann::json{{"curves", all}, {"combined", combined}}.dump(2).c_str());
  } else {
    const std::string left_out =
        unclassifiable.empty() ? "" : ", " + std::to_string(unclassifiable.size()) + " unclassifiable left out";
    std::printf("all %zu curves (mean of their probabilities%s): %s\n  P(brittle) %.3f   P(semi-brittle) %.3f   "
                "P(ductile) %.3f\n",
                e.curves, left_out.c_str(), std::string(ToString(e.mode)).c_str(), e.p_brittle, e.p_semi_brittle,
                e.p_ductile);
  }
}

std::vector<BreakageFeatures> Features(const std::vector<std::pair<Curve, SimulationExtras>>& inputs,
                                       const BreakageRule& rule) {
  std::vector<BreakageFeatures> out;
  for (const auto& [curve, extras] : inputs) out.push_back(MeasureBreakageFeatures(curve, extras, rule));
  return out;
}

// The share of curves the rule puts on their exemplar's side (brittle or semi-brittle, among the
// failed): the training separation, an optimistic figure (the curves set the thresholds).
double ShareOnTheirSide(const std::vector<BreakageFeatures>& curves, const BreakageRule& rule, bool brittle) {
  std::size_t right = 0;
  for (const BreakageFeatures& f : curves) right += (ClassifyBreakage(f, rule).brittleness_margin > 0.0) == brittle;
  return curves.empty() ? 0.0 : static_cast<double>(right) / static_cast<double>(curves.size());
}

void RunTrainRule(const TrainRuleOptions& o) {
  const BreakageRule base = o.base.empty() ? BreakageRule{} : ReadBreakageRule(o.base);
  const TabletSize size{o.radius_m, o.thickness_m};
  const std::vector<BreakageFeatures> brittle = Features(ReadInputs(o.brittle, size, "train-rule"), base),
                                      semi = Features(ReadInputs(o.semi_brittle, size, "train-rule"), base);
  const CentredRule c = CentreBrittleness(brittle, semi, base);
  std::printf("%-20s %8s %8s %8s %8s %8s %8s\n", "feature", "brittle", "semi", "pooled", "d'", "old thr", "new thr");
  // Each feature's threshold before and after, in CentreBrittleness's order of the features.
  const std::array<std::pair<double, double>, 4> thresholds{{{base.brittle_drop, c.rule.brittle_drop},
                                                      {base.brittle_fall_rate, c.rule.brittle_fall_rate},
                                                      {base.brittle_roundness, c.rule.brittle_roundness},
                                                      {base.brittle_energy_jump, c.rule.brittle_energy_jump}}};
  nlohmann::json features = nlohmann::json::array();
  for (std::size_t k = 0; k < c.features.size(); ++k) {
    const FeatureSeparation& f = c.features[k];
    std::printf("%-20s %8.3f %8.3f %8.3f %+8.2f %8.3f %8.3f%s\n", f.name.c_str(), f.brittle_mean, f.semi_brittle_mean,
                f.pooled_sd, f.d_prime, thresholds[k].first, thresholds[k].second,
                f.in_rule_direction ? "" : "   (against the rule's direction: votes for the wrong class)");
    features.push_back({{"name", f.name}, {"brittle_curves", f.brittle_curves}, {"semi_brittle_curves", f.semi_brittle_curves},
                        {"brittle_mean", f.brittle_mean}, {"semi_brittle_mean", f.semi_brittle_mean},
                        {"pooled_sd", f.pooled_sd}, {"d_prime", f.d_prime}, {"in_rule_direction", f.in_rule_direction}});
  }
  const double b_old = ShareOnTheirSide(brittle, base, true), s_old = ShareOnTheirSide(semi, base, false),
               b_new = ShareOnTheirSide(brittle, c.rule, true), s_new = ShareOnTheirSide(semi, c.rule, false);
  std::printf("curves on their exemplar's side (training curves, so optimistic): brittle %.0f %% -> %.0f %%, "
              "semi-brittle %.0f %% -> %.0f %%\n",
              100 * b_old, 100 * b_new, 100 * s_old, 100 * s_new);
  nlohmann::json j = BreakageRuleToJson(c.rule);
  j["training"] = {{"brittle", o.brittle}, {"semi_brittle", o.semi_brittle}, {"base", o.base.empty() ? "shipped" : o.base},
                   {"features", features},
                   {"on_their_side", {{"brittle", b_new}, {"semi_brittle", s_new}}}};
  engine::PublishFile(o.out, j.dump(2) + "\n");
  std::printf("rule written to %s (use it with classify --rule, characterise --rule, or the table's \"rule\")\n",
              o.out.c_str());
}

}  // namespace

void RegisterTrainRule(CLI::App& app) {
  auto o = std::make_shared<TrainRuleOptions>();
  CLI::App* cmd = app.add_subcommand(
      "train-rule", "set the breakage rule's brittle / semi-brittle thresholds between exemplar curves (breakage_rule.h)");
  cmd->add_option("--brittle", o->brittle, "curve CSV files of brittle exemplars (at least 2 curves)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--semi-brittle", o->semi_brittle, "curve CSV files of semi-brittle exemplars (at least 2 curves)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--rule", o->base, "rule file to start from (default: the shipped rule)")->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "rule file to write")->required();
  cmd->add_option("--radius-m", o->radius_m, "tablet radius, for displacement/force curves [m]");
  cmd->add_option("--thickness-m", o->thickness_m, "tablet thickness, for displacement/force curves [m]");
  cmd->callback([o] { RunTrainRule(*o); });
}

void RegisterClassify(CLI::App& app) {
  auto o = std::make_shared<ClassifyOptions>();
  CLI::App* cmd =
      app.add_subcommand("classify", "breakage mode (brittle, semi-brittle, ductile) of sigma_1(dL/D) curves");
  cmd->add_option("curves", o->curves,
                  "curve CSV files (dLD,sigma1_MPa or displacement_m,force_N; optionally the break_rate_norm, "
                  "kinetic_energy_ratio columns of agglofit simulate); several: the tablets of one material, "
                  "also classified together")
      ->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", o->json, "print a JSON object instead of a table");
  cmd->add_option("--rule", o->rule, "breakage rule file (agglofit train-rule; default: the shipped rule)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--radius-m", o->radius_m, "tablet radius, for displacement/force curves [m]");
  cmd->add_option("--thickness-m", o->thickness_m, "tablet thickness, for displacement/force curves [m]");
  cmd->callback([o] { RunClassify(*o); });
}

}  // namespace agglofit::app
