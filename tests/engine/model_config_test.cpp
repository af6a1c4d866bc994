// Configuration errors name the JSON path, the value, the unit and what was expected.
#include "agglofit/engine/model_config.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

std::string ErrorOf(const nlohmann::json& j) {
  try {
    ParseEngineConfig(j);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void ExpectMentions(const std::string& msg, std::initializer_list<const char*> parts) {
  EXPECT_FALSE(msg.empty()) << "no error";
  for (const char* p : parts) EXPECT_NE(std::string::npos, msg.find(p)) << "'" << p << "' missing in: " << msg;
}

TEST(EngineConfig, DefaultsAreTable1) {
  const EngineConfig c = ParseEngineConfig(nlohmann::json::object());
  const auto& law = std::get<PaperContactLaw>(c.model.particle_contact);
  const double r_ref = MeanEquivalentRadius(c.material.psd);
  ExpectRelNear(3e4, law.k1_coef * r_ref, 1e-12, "mean k1");
  ExpectRelNear(1.2e5, law.k2_coef * r_ref, 1e-12, "mean k2 = k1 / e^2");
  ExpectRelNear(300.0, law.kc_coef * r_ref, 1e-12, "mean kc");
  EXPECT_EQ(0.5, law.mu);
  EXPECT_EQ(0.1, std::get<PaperContactLaw>(c.model.wall_contact).mu);
  EXPECT_EQ(0.0, std::get<PaperContactLaw>(c.model.wall_contact).kc_coef);
  EXPECT_EQ(3e-6, c.model.dt);
  ExpectRelNear(0.4, c.model.bond.shear_ratio, 1e-15, "1/(2(1+0.25))");
}

TEST(EngineConfig, NegativeRadiusIsRejected) {
  ExpectMentions(ErrorOf({{"material", {{"radius_mean_m", -2e-5}}}}), {"$.material.radius_mean_m", "-2e-05", "m", "> 0"});
}

TEST(EngineConfig, K2BelowK1IsRejected) {
  ExpectMentions(ErrorOf({{"contact", {{"k1_N_m", 3e4}, {"k2_N_m", 2e4}}}}), {"$.contact.k2_N_m", "20000", "N/m", "k2 >= k1"});
}

TEST(EngineConfig, RestitutionOutsideZeroOneIsRejected) {
  ExpectMentions(ErrorOf({{"contact", {{"restitution", 1.5}}}}), {"$.contact.restitution", "1.5", "(0, 1]"});
  ExpectMentions(ErrorOf({{"contact", {{"restitution", 0.0}}}}), {"$.contact.restitution", "(0, 1]"});
}

TEST(EngineConfig, UnknownKeyIsRejected) {
  ExpectMentions(ErrorOf({{"contact", {{"k1", 3e4}}}}), {"$.contact.k1", "unknown key", "k1_N_m"});
  ExpectMentions(ErrorOf({{"time_step", 1e-6}}), {"$.time_step", "unknown key"});
}

TEST(EngineConfig, MissingRequiredFieldIsRejected) {
  ExpectMentions(ErrorOf({{"bond", {{"radius_rule", "fixed"}}}}), {"$.bond.radius_m", "missing", "m"});
}

TEST(EngineConfig, WrongTypeIsRejected) {
  ExpectMentions(ErrorOf({{"time_step_s", "3e-6"}}), {"$.time_step_s", "\"3e-6\"", "expected a number [s]"});
  ExpectMentions(ErrorOf({{"contact", {{"law", "hertz"}}}}), {"$.contact.law", "\"paper\"", "\"linear\""});
}

TEST(EngineConfig, BothK2AndRestitutionIsAmbiguous) {
  ExpectMentions(ErrorOf({{"contact", {{"k2_N_m", 1.2e5}, {"restitution", 0.5}}}}), {"$.contact.k2_N_m", "not both"});
}

}  // namespace
}  // namespace agglofit::testing
