// libFuzzer target: the scenario reader (protocol/scenario_file.h) on any bytes as the scenario
// file. Its contract: a validated scenario, or a ConfigError naming the file and the JSON path;
// never a crash (deep nesting included), an undefined operation or another exception.
#include "agglofit/protocol/scenario_file.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = agglofit::fuzz::InputPath("scenario.json");
  agglofit::fuzz::WriteInput(path, reinterpret_cast<const char*>(data), size);
  try {
    agglofit::protocol::LoadScenario(path, {});
  } catch (const agglofit::engine::ConfigError&) {
  }
  return 0;
}
