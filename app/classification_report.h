#pragma once
// A breakage-mode classification as JSON and as a readable table (classify, characterise).
#include <nlohmann/json.hpp>

#include "agglofit/calibration/breakage_mode.h"

namespace agglofit::app {

nlohmann::json ClassificationToJson(const calibration::Curve& curve, const calibration::BreakageClassification& c);
void PrintClassification(const calibration::Curve& curve, const calibration::BreakageClassification& c,
                         const calibration::BreakageRule& rule = {});

}  // namespace agglofit::app
