// libFuzzer target: the curve CSV reader (calibration/curves.h) and the resampling a fit does next,
// on any bytes. Its contract: curves, or a CurveError naming the file and line; never a crash, an
// undefined operation or another exception.
#include "agglofit/calibration/curves.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agglofit::calibration;
  static const std::string path = agglofit::fuzz::InputPath("curve.csv");
  agglofit::fuzz::WriteInput(path, reinterpret_cast<const char*>(data), size);
  std::vector<std::string> warnings;
  try {
    // A tablet size, so displacement/force files convert (Eq. 1) as well as dLD/sigma files.
    std::vector<Curve> curves = ReadCurves(path, TabletSize{0.5e-3, 0.5e-3}, warnings);
    if (!curves.empty()) Resample(std::move(curves), 20);
  } catch (const CurveError&) {
  }
  return 0;
}
