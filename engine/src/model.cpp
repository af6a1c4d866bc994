#include "agglofit/engine/model.h"

namespace agglofit::engine {

ContactLaw WithoutAdhesion(const ContactLaw& law) {
  ContactLaw out = law;
  if (auto* paper = std::get_if<PaperContactLaw>(&out)) paper->kc_coef = 0.0;
  return out;
}

ContactLaw ForWalls(const ContactLaw& law, double wall_friction) {
  ContactLaw out = WithoutAdhesion(law);
  std::visit([&](auto& l) { l.mu = wall_friction; }, out);
  return out;
}

}  // namespace agglofit::engine
