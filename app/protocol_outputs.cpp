#include "protocol_outputs.h"

#include <sstream>

#include "agglofit/calibration/curve_csv.h"
#include "agglofit/protocol/scenario.h"
#include "die_branches.h"
#include "plot.h"

namespace agglofit::app {

using namespace agglofit::engine;
using namespace agglofit::protocol;

namespace {

std::ostringstream Csv() {
  std::ostringstream s;
  s.precision(9);
  return s;
}

}  // namespace

std::string CompactionCsv(const ProtocolRecord& rec) {
  std::ostringstream s = Csv();
  s << "stage,step,time_s,piston_z_m,sigma_z_MPa,porosity,contacts_per_particle\n";
  for (const CompactionRow& r : rec.compaction)
    s << StageName(r.stage) << ',' << r.step << ',' << r.time << ',' << r.piston_z << ',' << r.sigma_z / 1e6 << ','
      << r.porosity << ',' << r.coordination << '\n';
  return s.str();
}

std::string CurveCsv(const DiametralResult& d) {
  std::ostringstream s = Csv();
  calibration::WriteCurveRows(s, d.curve, calibration::SimulatedCurveColumns());
  return s.str();
}

std::string ProfileCsv(const DiametralResult& d) {
  std::ostringstream s = Csv();
  s << "y_over_D,sigma_x_MPa,sigma_x_over_max\n";
  for (const ProfilePoint& p : d.profile) s << p.y_over_D << ',' << p.sigma_x / 1e6 << ',' << p.normalised << '\n';
  return s.str();
}

nlohmann::json Summary(const ProtocolResult& r) {
  const ProtocolRecord& rec = r.record;
  const DiametralResult& d = r.diametral;
  nlohmann::json j;
  const bool have_curve = !d.curve.empty();
  j["sigma_f_MPa"] = have_curve ? d.curve[d.peak_row].sigma1 / 1e6 : 0.0;
  j["dLD_at_peak"] = have_curve ? d.curve[d.peak_row].dLD : 0.0;
  j["sigma_z_reached_MPa"] = rec.sigma_z_reached / 1e6;
  j["porosity_in_die"] = rec.porosity_in_die;
  j["porosity_in_die_occupied"] = rec.porosity_in_die_occupied;
  j["contacts_in_die"] = rec.contacts_in_die;
  j["contacts_deeper_than_smaller_radius_in_die"] = rec.deep_contacts_in_die;
  j["max_overlap_over_smaller_radius_in_die"] = rec.max_overlap_over_radius_in_die;
  j["porosity_after_unloading"] = rec.porosity_unloaded;
  j["CN_in_die"] = rec.coordination_in_die;
  j["CN_relaxed"] = rec.coordination_relaxed;
  j["BCN_initial"] = d.bond_coordination_initial;
  j["BCN_interior"] = d.bond_coordination_interior;
  j["interior_particles"] = d.interior_particles;
  j["rb_um"] = d.formation.radius * 1e6;
  j["bond_area_um2"] = kPi * d.formation.radius * d.formation.radius * 1e12;
  j["mean_delta_n0_um"] = d.formation.mean_overlap * 1e6;
  j["mean_delta_n0_over_r"] = d.mean_overlap_over_r;
  j["mean_radius_um"] = rec.mean_radius * 1e6;
  j["tablet_radius_m"] = rec.tablet_radius;
  j["tablet_thickness_m"] = rec.tablet_thickness;
  j["tablet_thickness_over_diameter"] = rec.tablet_radius > 0 ? rec.tablet_thickness / (2.0 * rec.tablet_radius) : 0.0;
  j["tablet_diameter_over_mean_particle_diameter"] = rec.mean_radius > 0 ? rec.tablet_radius / rec.mean_radius : 0.0;
  j["die_diameter_m"] = 2.0 * rec.die_radius;
  j["particles"] = r.scenario.at("sample").at("particles");
  j["bonds_initial"] = d.formation.bonds;
  j["bonds_broken"] = d.bonds_broken;
  j["tension_vs_shear_breaks"] = {{"tension", d.tension_breaks}, {"shear", d.shear_breaks}};
  j["loading_time_step_s"] = d.loading_step_factor * r.scenario.at("engine").at("time_step_s").get<double>();
  const BondForceStatistics& bf = d.bond_forces_at_peak;
  j["bond_shear_to_tension_force_ratio_at_peak"] = bf.ShearToTension();
  j["bond_forces_at_peak"] = {{"intact", bf.intact}, {"in_tension", bf.in_tension}, {"in_compression", bf.in_compression},
                              {"mean_shear_N", bf.mean_shear}, {"mean_shear_in_tension_N", bf.mean_shear_in_tension},
                              {"mean_shear_in_compression_N", bf.mean_shear_in_compression},
                              {"mean_tension_N", bf.mean_tension}, {"mean_compression_N", bf.mean_compression},
                              {"shear_to_tension_of_bonds_in_tension", bf.ShearToTensionOfTensionBonds()}};
  j["seating"] = {{"steps", d.seating_steps}, {"platen_travel_over_D", d.seating_travel_over_D},
                  {"bonds_broken", d.seating_bonds_broken},
                  {"most_spheres_on_each_platen", {d.seating_spheres_bottom, d.seating_spheres_top}},
                  {"times_stopped", d.seating_stops},
                  {"seated_forces_over_preload",
                   {d.seating_preload > 0.0 ? d.seated_force_bottom / d.seating_preload : 0.0,
                    d.seating_preload > 0.0 ? d.seated_force_top / d.seating_preload : 0.0}},
                  {"force_imbalance_before_peak", d.seating_check.force_imbalance},
                  {"pre_peak_drop_over_peak", d.seating_check.pre_peak_drop},
                  {"load_lost_before_peak", d.seating_check.load_lost},
                  {"passed", d.seating_check.Passed()}};
  if (r.scenario.at("diametral").value("seating_bonds", "test") == "reference")
    j["seating"]["on_reference_bonds"] = {{"steps", d.seating_reference_steps},
                                          {"bonds_broken", d.seating_reference_bonds_broken},
                                          {"reused", d.seating_reused}};
  j["diametral_stop"] = d.stop;
  j["curve_rows"] = d.curve.size();
  nlohmann::json stages = nlohmann::json::array();
  double total = 0.0;
  std::int64_t steps = 0;
  for (const StageRecord& s : rec.stages) {
    nlohmann::json threads = nlohmann::json::object();
    for (const auto& [team, team_steps] : s.steps_on_threads) threads[std::to_string(team)] = team_steps;
    stages.push_back({{"stage", s.name}, {"steps", s.steps}, {"wall_seconds", s.wall_seconds}, {"stop", s.stop},
                      {"steps_on_threads", threads}});
    total += s.wall_seconds;
    steps += s.steps;
  }
  j["stages"] = stages;
  j["steps_total"] = steps;
  j["wall_seconds_total"] = total;
  j["scenario"] = r.scenario;
  return j;
}

std::string WritePlots(engine::OutputFolder& folder, const ProtocolResult& r) {
  std::string problems;
  auto note = [&](const std::string& why) {
    if (!why.empty()) problems += (problems.empty() ? "" : "; ") + why;
  };
  const DiametralResult& d = r.diametral;
  std::ostringstream sigma;
  sigma.precision(6);
  const double sf = d.curve.empty() ? 0.0 : d.curve[d.peak_row].sigma1 / 1e6;
  const double at = d.curve.empty() ? 0.0 : d.curve[d.peak_row].dLD;
  sigma << "set title 'Diametral compression: tension stress sigma_1 = P/(pi R t)'\n"
        << "set xlabel 'dL/D [-]'\nset ylabel 'sigma_1 [MPa]'\nset key top right\n"
        << "set label 1 sprintf('sigma_f = %.3f MPa at dL/D = %.4f', " << sf << ", " << at << ") at " << at
        << ", " << sf << " offset 1,0.5\n"
        << "plot 'curve.csv' using 1:2 with lines lw 2 title 'agglofit', '+' using (" << at << "):(" << sf
        << ") every ::0::0 with points pt 7 ps 1.5 title 'peak'\n";
  note(RenderGnuplot(folder, "sigma1", sigma.str()));
  // The three branches of the die curve in their own colours; the log axis in powers of ten.
  const CompactionSpec& spec = ParseScenario(r.scenario).compaction;
  const std::vector<CompactionRow>& rows = r.record.compaction;
  const DieBranches b = SplitDieBranches(rows, spec.approach_speed, spec.piston_speed);
  std::ostringstream comp;
  comp << "set title 'Compaction in the die and unloading'\nset xlabel 'porosity [-]'\nset ylabel 'sigma_z [MPa]'\n"
       << "set logscale y\nset format y '10^{%L}'\nset key top right\nplot ";
  std::string sep;
  auto branch = [&](std::size_t from, std::size_t to, const char* colour, const char* title) {
    comp << sep << (sep.empty() ? "'compaction.csv'" : "''") << " every ::" << from << "::" << to
         << " using 6:($5 > 0 ? $5 : 1/0) with lines lw 2 lc rgb '" << colour << "' title '" << title << "'";
    sep = ", ";
  };
  if (b.approach_end > 0) branch(0, b.approach_end, "#909090", "approach (fast piston)");
  branch(b.approach_end, b.compaction_end, "#2050a0", "compaction");
  if (b.compaction_end + 1 < rows.size()) branch(b.compaction_end, rows.size() - 1, "#c03020", "unloading");
  comp << "\n";
  note(RenderGnuplot(folder, "compaction", comp.str()));
  return problems;
}

}  // namespace agglofit::app
