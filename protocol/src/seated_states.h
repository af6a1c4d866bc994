#pragma once
// The seated states of one relaxed tablet (diametral.seating_bonds "reference", scenario.h), by the
// settings that shape them: made once, then handed to every run that starts from a copy of the
// checkpoint (protocol.h).
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "agglofit/protocol/protocol.h"

namespace agglofit::protocol {

// What the seating on the reference bonds left, for the runs that start from it.
struct SeatedTablet {
  engine::State state;  // the platens seated, the reference bonds in it
  std::size_t bottom = 0, top = 0;  // the platens' walls
  std::int64_t steps = 0, stops = 0;
  std::int64_t spheres_top = 0, spheres_bottom = 0;
  std::size_t bonds_broken = 0;  // reference bonds
};

class SeatedStates {
 public:
  // The state for `key`, made by `make` the first time; a thread asking while another makes it waits.
  std::shared_ptr<const SeatedTablet> Get(const std::string& key, const std::function<SeatedTablet()>& make);

 private:
  std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const SeatedTablet>> made_;
};

}  // namespace agglofit::protocol
