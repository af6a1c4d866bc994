#include "seated_states.h"

namespace agglofit::protocol {

std::shared_ptr<SeatedStates> NewSeatedStates() { return std::make_shared<SeatedStates>(); }

std::shared_ptr<const SeatedTablet> SeatedStates::Get(const std::string& key, const std::function<SeatedTablet()>& make) {
  // One lock for the making too: seating is a few thousand steps, and two runs that need the same
  // state should not both make it.
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = made_.find(key);
  if (it != made_.end()) return it->second;
  auto made = std::make_shared<const SeatedTablet>(make());
  made_.emplace(key, made);
  return made;
}

}  // namespace agglofit::protocol
