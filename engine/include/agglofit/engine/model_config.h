#pragma once
// The engine configuration (JSON): material (PSD, density and its scale), contact law, bond law,
// time step, neighbour settings and checks. Every default is Table 1 of the paper or SPEC.md.
//
// {
//   "material": {"radius_mean_m": 20e-6, "radius_sd_m": 7.5e-6, "radius_min_m": 5e-6,
//                "radius_max_m": 36e-6, "solid_density_kg_m3": 1540, "density_scale": 1e6},
//   "contact": {"law": "paper", "k1_N_m": 3e4, "restitution": 0.5 | "k2_N_m": 1.2e5, "kc_N_m": 300,
//               "kt": "k1" | "k2" | <N/m>, "stiffness_scaling": "eq4" | "equivalent_radius" | "uniform",
//               "yield_strength_Pa": 300e6 (eq4; = k1_N_m / (5 r_mean)),
//               "adhesion_energy_density_Pa": 4.77e6 (eq4; = kc_N_m / (pi r_mean)),
//               "reference_equivalent_radius_m": (equivalent_radius only), "friction": 0.5,
//               "wall_friction": 0.1, "rolling_friction": 0.01}
//            | {"law": "linear", "kn_N_m", "kt_N_m", "gamma_n_per_s", "gamma_t_per_s", "friction", "wall_friction"},
//   "bond": {"E_b_Pa": 220e6, "sigma_c_Pa": 12e6, "tau_c_Pa": sigma_c, "poisson_ratio": 0.25 | "shear_ratio",
//            "radius_rule": "mean_overlap" | "fixed" | "local", "radius_m": (fixed only),
//            "seed": 1 (of the per-bond draws of effects),
//            "contact_radius_factor": 1 (pairs closer than this x (ri + rj) bond; EDEM's contact radius)},
//   "time_step_s": 3e-6, "gravity_m_s2": 9.81 (along -z, divided by density_scale),
//   "viscous_drag_kg_s": 0, "neighbour": {"skin_m": 4e-6, "rebuild_every": 0, "reorder_every_builds": 20},
//   "checks": {"max_overlap_fraction": 2.0}
// }
#include <nlohmann/json.hpp>

#include <string>

#include "agglofit/engine/json_reader.h"
#include "agglofit/engine/model.h"
#include "agglofit/engine/psd.h"

namespace agglofit::engine {

struct Material {
  TruncatedNormalPsd psd;
  double solid_density = 1540.0;  // [kg/m^3], Table 1
  double density_scale = 1e6;     // Sec. 3: density x 1e6, gravity / 1e6
  double Density() const { return solid_density * density_scale; }
};

struct EngineConfig {
  Material material;
  Model model;
};

// The shortest time step accepted [s]: 3,000 times below the paper's 3e-6 s. A step of 1e-300 s
// would never move a wall and run every stage to its step limit.
inline constexpr double kMinTimeStep = 1e-9;

// Parses and validates; throws ConfigError naming the JSON path, the value, the unit and the
// expectation. `path` prefixes every reported path (e.g. "$.engine"). With `resolved`, the full
// configuration with every default filled in is written there.
EngineConfig ParseEngineConfig(const nlohmann::json& j, const std::string& path = "$",
                               nlohmann::json* resolved = nullptr);
// Reads a JSON file (a regular file only; a UTF-8 byte-order mark is skipped, UTF-16/32 refused).
// Errors name the file and the JSON path: a syntax error, a number beyond the double range (1e999),
// a key given twice in one object; quoted text is cut short and non-printable bytes escaped.
nlohmann::json ReadJsonFile(const std::string& file);

}  // namespace agglofit::engine
