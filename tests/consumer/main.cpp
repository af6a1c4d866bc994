// consumer SCENARIO_JSON CURVE_CSV: a scenario read by the protocol layer and a curve read by the
// calibration layer, through the installed headers and libraries. Prints the scenario's particle
// count and the curve's rows and peak stress in Pa (the file's sigma1_MPa times 1e6).
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agglofit/calibration/curves.h"
#include "agglofit/protocol/scenario.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s SCENARIO_JSON CURVE_CSV\n", argv[0]);
    return 2;
  }
  try {
    std::ifstream in(argv[1]);
    const agglofit::protocol::Scenario sc = agglofit::protocol::ParseScenario(nlohmann::json::parse(in));
    std::vector<std::string> warnings;
    const std::vector<agglofit::calibration::Curve> curves = agglofit::calibration::ReadCurves(argv[2], {}, warnings);
    double peak = 0.0;
    for (double s : curves.at(0).sigma1) peak = s > peak ? s : peak;
    std::printf("particles %zu\nrows %zu\npeak_Pa %.1f\n", sc.sample.particles, curves.at(0).dLD.size(), peak);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 1;
  }
  return 0;
}
