#pragma once
// The five stages of the paper's protocol (Sec. 3, Fig. 3), in order.
#include <cstdint>
#include <string>

namespace agglofit::protocol {

enum class Stage : int { kFilling = 0, kCompaction = 1, kUnloading = 2, kRelaxation = 3, kDiametral = 4 };
inline constexpr int kStageCount = 5;
const char* StageName(Stage s);
Stage StageNamed(const std::string& name);  // the inverse of StageName

// A set of stages (e.g. those an effect acts in).
class StageMask {
 public:
  constexpr StageMask() = default;
  constexpr static StageMask Only(Stage s) { return StageMask(1u << static_cast<int>(s)); }
  constexpr bool Has(Stage s) const { return (bits_ >> static_cast<int>(s)) & 1u; }
  constexpr bool Empty() const { return bits_ == 0; }
  // The first stage in the set (kDiametral + 1 as an int when empty).
  constexpr int First() const {
    for (int k = 0; k < kStageCount; ++k)
      if ((bits_ >> k) & 1u) return k;
    return kStageCount;
  }

 private:
  constexpr explicit StageMask(std::uint32_t bits) : bits_(bits) {}
  std::uint32_t bits_ = 0;
};

}  // namespace agglofit::protocol
