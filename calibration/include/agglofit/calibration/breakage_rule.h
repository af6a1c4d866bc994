#pragma once
// The breakage-mode rule as a file, and its brittleness thresholds set on exemplar curves.
//
// The shipped thresholds (BreakageRule) were set on Fig. 11 curves of one tablet size and compact.
// How steeply a simulated tablet falls after its peak depends on both (README: "Can a re-tuned rule
// tell the two exemplars apart"): on tablets of another size the line between brittle and
// semi-brittle moves. CentreBrittleness puts it back between exemplars of the size in use: for each of
// the four brittleness features it sets the threshold at the midpoint of the two classes' means and
// the scale at their pooled standard deviation, so a curve one pooled sd to the brittle side of the
// midpoint gets a term of +1. The failure (ductile) terms are left as they are.
//
// A rule file is a JSON object of BreakageRule's fields by name (any subset; the rest keep their
// defaults), plus an optional "training" object that the reader ignores (where the thresholds came
// from). Written by `agglofit train-rule`, read by `classify --rule`, `characterise --rule` and the
// table's "rule".
#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "agglofit/calibration/breakage_mode.h"

namespace agglofit::calibration {

nlohmann::json BreakageRuleToJson(const BreakageRule& rule);
// Throws invalid_argument naming `file` and the key for an unknown key or a value that is not a
// number (a scale must also be positive).
BreakageRule BreakageRuleFromJson(const nlohmann::json& j, const std::string& file);
BreakageRule ReadBreakageRule(const std::string& path);

// How one brittleness feature separates the exemplars: d' = (mean_brittle - mean_semi) / pooled sd.
struct FeatureSeparation {
  std::string name;  // as in ClassificationToJson: steepest_drop, fall_rate, peak_roundness, kinetic_energy_jump
  std::size_t brittle_curves = 0, semi_brittle_curves = 0;  // curves where the feature is measured
  double brittle_mean = 0, semi_brittle_mean = 0, pooled_sd = 0, d_prime = 0;
  // Whether the exemplars differ in the rule's direction (brittle: steeper drop and fall, larger energy
  // jump, less rounded peak). A feature that does not votes for the wrong class once centred.
  bool in_rule_direction = false;
};

struct CentredRule {
  BreakageRule rule;
  std::vector<FeatureSeparation> features;
};

// Throws invalid_argument when a feature is measured on fewer than two curves of a class, or its
// classes have no spread (a threshold needs a scale).
CentredRule CentreBrittleness(const std::vector<BreakageFeatures>& brittle,
                              const std::vector<BreakageFeatures>& semi_brittle, const BreakageRule& base = {});

}  // namespace agglofit::calibration
