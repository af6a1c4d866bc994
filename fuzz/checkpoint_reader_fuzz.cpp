// libFuzzer target: the protocol checkpoint reader (protocol/protocol.h ReadProtocolCheckpoint, over
// engine/checkpoint.h LoadCheckpoint). Random bytes would almost never pass the checksum, so the
// input is the payload: its first byte picks the format version (2 to 4), the rest is wrapped in a
// valid header and checksum the way the writer makes them. What is left to refuse is contents
// that disagree with themselves. Its contract: a state whose lengths, indices, enums and numbers
// the step loop can use, or a CheckpointError / ProtocolError naming the file; never a crash.
#include <cstring>

#include "agglofit/engine/checkpoint.h"
#include "agglofit/engine/observables.h"
#include "agglofit/protocol/protocol.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace agglofit;
  if (size < 1) return 0;
  static const std::string path = fuzz::InputPath("checkpoint.ckpt");
  const std::uint32_t version = engine::kOldestReadableCheckpointVersion +
                                data[0] % (engine::kCheckpointVersion - engine::kOldestReadableCheckpointVersion + 1);
  const std::string payload(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::uint64_t length = payload.size(), sum = engine::Fnv1a(payload.data(), payload.size());
  std::string file("AGGLOFIT-CKPT\0\0\0", 16);
  file.append(reinterpret_cast<const char*>(&version), sizeof(version));
  file.append(reinterpret_cast<const char*>(&length), sizeof(length));
  file += payload;
  file.append(reinterpret_cast<const char*>(&sum), sizeof(sum));
  fuzz::WriteInput(path, file.data(), file.size());
  try {
    protocol::ReadProtocolCheckpoint(path);
  } catch (const engine::CheckpointError&) {
  } catch (const protocol::ProtocolError&) {
  }
  return 0;
}
