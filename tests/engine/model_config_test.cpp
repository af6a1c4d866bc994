// Configuration errors name the JSON path, the value, the unit and what was expected.
#include "agglofit/engine/model_config.h"

#include "test_util.h"

namespace agglofit::testing {
namespace {

std::string ConfigErrorOf(const nlohmann::json& j) {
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

TEST(EngineConfig, DefaultsAreEq4WithTable1sMeansAtTheMeanRadius) {
  // Eq. 4: k1 = 5 r* p_y with Table 1's p_y = 300 MPa. Table 1's mean k1 = 3e4 N/m is 5 r p_y at the
  // mean radius r = 20 um (a mean sphere on a wall, r* = r); two mean spheres (r* = 10 um) get 1.5e4.
  // k2 = k1 / e^2 (Eq. 5, e = 0.5); kc = pi k r* (Eq. 8) with k chosen so that kc(20 um) = 300 N/m.
  const EngineConfig c = ParseEngineConfig(nlohmann::json::object());
  const auto& law = std::get<PaperContactLaw>(c.model.particle_contact);
  EXPECT_TRUE(law.scale_with_r_eff);
  ExpectRelNear(3e4, law.Stiffness(20e-6).k1, 1e-12, "k1 of a mean sphere on a wall");
  ExpectRelNear(1.5e4, law.Stiffness(20e-6 * 20e-6 / 40e-6).k1, 1e-12, "k1 of two mean spheres");
  ExpectRelNear(5.0 * 300e6, law.k1_coef, 1e-12, "5 p_y");
  ExpectRelNear(1.2e5, law.Stiffness(20e-6).k2, 1e-12, "k2 = k1 / e^2 at the mean radius");
  ExpectRelNear(300.0, law.Stiffness(20e-6).kc, 1e-12, "kc at the mean radius");
  ExpectRelNear(3e4, law.kt_coef * 20e-6, 1e-12, "kt = k1");
  EXPECT_EQ(0.5, law.mu);
  EXPECT_EQ(0.1, std::get<PaperContactLaw>(c.model.wall_contact).mu);
  EXPECT_EQ(0.0, std::get<PaperContactLaw>(c.model.wall_contact).kc_coef);
  EXPECT_EQ(3e-6, c.model.dt);
  EXPECT_EQ(2.0, c.model.max_overlap_fraction);
  ExpectRelNear(0.4, c.model.bond.shear_ratio, 1e-15, "1/(2(1+0.25))");
}

TEST(EngineConfig, Eq4TakesTheYieldStrengthOrTheTableStiffnessAndRefusesBothInDisagreement) {
  const auto k1_of = [](const nlohmann::json& contact) {
    return std::get<PaperContactLaw>(ParseEngineConfig({{"contact", contact}}).model.particle_contact).k1_coef;
  };
  ExpectRelNear(5.0 * 400e6, k1_of({{"yield_strength_Pa", 400e6}}), 1e-12, "from p_y");
  ExpectRelNear(6e4 / 20e-6, k1_of({{"k1_N_m", 6e4}}), 1e-12, "from Table 1's k1 at the mean radius");
  ExpectRelNear(5.0 * 300e6, k1_of({{"k1_N_m", 3e4}, {"yield_strength_Pa", 300e6}}), 1e-12, "both, in agreement");
  ExpectMentions(ConfigErrorOf({{"contact", {{"k1_N_m", 3e4}, {"yield_strength_Pa", 400e6}}}}),
                 {"$.contact.yield_strength_Pa", "4e+08", "k1_N_m = 40000", "30000"});
  // The resolved configuration holds both, and parses back to the same law.
  nlohmann::json resolved;
  ParseEngineConfig({{"contact", {{"yield_strength_Pa", 400e6}}}}, "$", &resolved);
  ExpectRelNear(5.0 * 400e6, k1_of(resolved["contact"]), 1e-12, "resolved");
}

TEST(EngineConfig, TheEarlierScalingsStayAsOptions) {
  const auto law_of = [](const std::string& scaling) {
    return std::get<PaperContactLaw>(
        ParseEngineConfig({{"contact", {{"stiffness_scaling", scaling}}}}).model.particle_contact);
  };
  // equivalent_radius: k1 = 3e4 N/m at the PSD's mean r* (2.1x Eq. 4 for random pairs).
  const double r_ref = MeanEquivalentRadius({});
  ExpectRelNear(3e4, law_of("equivalent_radius").Stiffness(r_ref).k1, 1e-12, "equivalent_radius");
  const PaperContactLaw uniform = law_of("uniform");
  EXPECT_FALSE(uniform.scale_with_r_eff);
  ExpectRelNear(3e4, uniform.Stiffness(5e-6).k1, 1e-12, "uniform");
}

TEST(EngineConfig, NegativeRadiusIsRejected) {
  ExpectMentions(ConfigErrorOf({{"material", {{"radius_mean_m", -2e-5}}}}), {"$.material.radius_mean_m", "-2e-05", "m", "> 0"});
}

TEST(EngineConfig, K2BelowK1IsRejected) {
  ExpectMentions(ConfigErrorOf({{"contact", {{"k1_N_m", 3e4}, {"k2_N_m", 2e4}}}}), {"$.contact.k2_N_m", "20000", "N/m", "k2 >= k1"});
}

TEST(EngineConfig, RestitutionOutsideZeroOneIsRejected) {
  ExpectMentions(ConfigErrorOf({{"contact", {{"restitution", 1.5}}}}), {"$.contact.restitution", "1.5", "(0, 1]"});
  ExpectMentions(ConfigErrorOf({{"contact", {{"restitution", 0.0}}}}), {"$.contact.restitution", "(0, 1]"});
}

TEST(EngineConfig, UnknownKeyIsRejected) {
  ExpectMentions(ConfigErrorOf({{"contact", {{"k1", 3e4}}}}), {"$.contact.k1", "unknown key", "k1_N_m"});
  ExpectMentions(ConfigErrorOf({{"time_step", 1e-6}}), {"$.time_step", "unknown key"});
}

TEST(EngineConfig, MissingRequiredFieldIsRejected) {
  ExpectMentions(ConfigErrorOf({{"bond", {{"radius_rule", "fixed"}}}}), {"$.bond.radius_m", "missing", "m"});
}

TEST(EngineConfig, WrongTypeIsRejected) {
  ExpectMentions(ConfigErrorOf({{"time_step_s", "3e-6"}}), {"$.time_step_s", "\"3e-6\"", "expected a number [s]"});
  ExpectMentions(ConfigErrorOf({{"contact", {{"law", "hertz"}}}}), {"$.contact.law", "\"paper\"", "\"linear\""});
}

TEST(EngineConfig, BothK2AndRestitutionIsAmbiguous) {
  ExpectMentions(ConfigErrorOf({{"contact", {{"k2_N_m", 1.2e5}, {"restitution", 0.5}}}}), {"$.contact.k2_N_m", "not both"});
}

}  // namespace
}  // namespace agglofit::testing
