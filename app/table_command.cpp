// `agglofit table CONFIG --out DIR`: the paper's six variants (Sec. 4.1.6, Fig. 9) beside ours, forward,
// inverse and fitted (calibration/paper_table.h, which also describes CONFIG), written as report.html,
// table.md, table.csv, table.json and the grid's points as grid.csv.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>

#include "agglofit/calibration/breakage_rule.h"
#include "agglofit/calibration/farm.h"
#include "agglofit/calibration/paper_table.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/protocol/scenario_file.h"
#include "commands.h"
#include "fit_report.h"
#include "outputs.h"
#include "progress_line.h"
#include "report_html.h"

namespace agglofit::app {

namespace {

using namespace agglofit::calibration;

struct TableOptions {
  std::string config, out = "out/table", cache = "out/tablets";
  std::vector<std::string> sets;
};

std::string Fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string GridCsv(const std::vector<TablePoint>& grid) {
  std::ostringstream csv;
  csv << "E_b_MPa,sigma_c_MPa,sigma_f_MPa,mode,sigma_f_sd_MPa\n";
  for (const TablePoint& p : grid)
    csv << p.E_b << ',' << p.sigma_c << ',' << p.sigma_f << ',' << p.mode << ',' << p.sigma_f_sd << '\n';
  return csv.str();
}

nlohmann::json RowJson(const PaperTableRow& r) {
  const PaperVariant& v = r.paper;
  const Inverse& inv = r.inverse;
  nlohmann::json row = {{"variant", v.name},
                        {"paper", {{"E_b_MPa", {v.E_b_lo, v.E_b_hi}}, {"sigma_c_MPa", {v.sigma_c_lo, v.sigma_c_hi}},
                                   {"sigma_f_MPa", {v.sigma_f, v.sigma_f_sd}}, {"mode", v.mode}}},
                        {"forward", {{"E_b_MPa", v.E_b()}, {"sigma_c_MPa", v.sigma_c()},
                                     {"sigma_f_MPa", r.forward.sigma_f}, {"sigma_f_sd_MPa", r.forward.sigma_f_sd},
                                     {"mode", r.forward.mode}}},
                        {"inverse", {{"consistent_cells", inv.consistent.size()}, {"paper_point_inside", inv.paper_inside}}}};
  if (!inv.consistent.empty())
    row["inverse"].update({{"E_b_MPa", {inv.E_b_lo, inv.E_b_hi}}, {"sigma_c_MPa", {inv.sigma_c_lo, inv.sigma_c_hi}}});
  if (r.fit) {
    row["fitted"] = r.fit->json;
    row["fitted"]["label"] = r.fit_label;
  }
  return row;
}

std::string MdHeader() {
  return "| variant | paper E_b [MPa] | paper sigma_c [MPa] | lab sigma_f [MPa] | paper mode | (a) sim sigma_f [MPa] | (a) sim mode "
         "| (b) consistent E_b [MPa] | (b) consistent sigma_c [MPa] | (b) paper point inside | (c) fitted E_b [MPa] | (c) fitted sigma_c [MPa] |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string MdRow(const PaperTableRow& r, std::size_t packings) {
  const PaperVariant& v = r.paper;
  const Inverse& inv = r.inverse;
  std::string fe = "-", fs = "-";
  if (r.fit) {
    const FittedBond b = FittedBondOf(*r.fit);
    fe = Fixed(b.E_b, 0) + " +- " + Fixed(b.E_b_sd, 0) + " (" + r.fit_label + ")";
    fs = Fixed(b.sigma_c, 2) + " +- " + Fixed(b.sigma_c_sd, 2);
  }
  const std::string ie = inv.consistent.empty() ? "none" : Fixed(inv.E_b_lo, 0) + "-" + Fixed(inv.E_b_hi, 0);
  const std::string is = inv.consistent.empty() ? "none" : Fixed(inv.sigma_c_lo, 1) + "-" + Fixed(inv.sigma_c_hi, 1);
  std::ostringstream md;
  md << "| " << v.name << " | " << Fixed(v.E_b_lo, 0) << (v.E_b_hi != v.E_b_lo ? "-" + Fixed(v.E_b_hi, 0) : "") << " | "
     << Fixed(v.sigma_c_lo, 1) << (v.sigma_c_hi != v.sigma_c_lo ? "-" + Fixed(v.sigma_c_hi, 1) : "") << " | "
     << Fixed(v.sigma_f, 2) << " +- " << Fixed(v.sigma_f_sd, 2) << " | " << v.mode << " | " << Fixed(r.forward.sigma_f, 3)
     << (packings > 1 ? " +- " + Fixed(r.forward.sigma_f_sd, 3) : "") << " | " << r.forward.mode << " | " << ie << " | "
     << is << " | " << (inv.paper_inside ? "yes" : "no") << " | " << fe << " | " << fs << " |\n";
  return md.str();
}

std::string CsvHeader() {
  return "variant,paper_E_b_MPa,paper_sigma_c_MPa,lab_sigma_f_MPa,lab_sigma_f_sd_MPa,paper_mode,forward_sigma_f_MPa,"
         "forward_mode,consistent_cells,consistent_E_b_lo_MPa,consistent_E_b_hi_MPa,consistent_sigma_c_lo_MPa,"
         "consistent_sigma_c_hi_MPa,paper_point_inside,fitted_E_b_MPa,fitted_E_b_sd_MPa,fitted_sigma_c_MPa,fitted_sigma_c_sd_MPa,"
         "forward_sigma_f_sd_MPa\n";
}

std::string CsvRow(const PaperTableRow& r) {
  const PaperVariant& v = r.paper;
  const Inverse& inv = r.inverse;
  FittedBond b{NAN, NAN, NAN, NAN};
  if (r.fit) b = FittedBondOf(*r.fit);
  std::ostringstream csv;
  csv << '"' << v.name << "\"," << v.E_b() << ',' << v.sigma_c() << ',' << v.sigma_f << ',' << v.sigma_f_sd << ",\"" << v.mode
      << "\"," << r.forward.sigma_f << ',' << r.forward.mode << ',' << inv.consistent.size() << ','
      << (inv.consistent.empty() ? "" : std::to_string(inv.E_b_lo) + ',' + std::to_string(inv.E_b_hi) + ',' +
                                            std::to_string(inv.sigma_c_lo) + ',' + std::to_string(inv.sigma_c_hi))
      << (inv.consistent.empty() ? ",,," : "") << ',' << (inv.paper_inside ? 1 : 0) << ',' << b.E_b << ',' << b.E_b_sd << ','
      << b.sigma_c << ',' << b.sigma_c_sd << ',' << r.forward.sigma_f_sd << '\n';
  return csv.str();
}

std::string MdFootnote(const PaperTableJob& job, const PaperTable& t, double seconds) {
  std::ostringstream md;
  md << "\n(a) at the middle of the paper's range; (b) on the grid E_b = {";
  for (std::size_t k = 0; k < job.grid_E_b.size(); ++k) md << (k ? ", " : "") << job.grid_E_b[k];
  md << "} MPa x sigma_c = {";
  for (std::size_t k = 0; k < job.grid_sigma_c.size(); ++k) md << (k ? ", " : "") << job.grid_sigma_c[k];
  md << "} MPa: cells with |sigma_f - lab| <= sd and the paper's mode. " << t.runs << " diametral runs on ";
  if (job.tablet_seeds.size() == 1) {
    md << "one tablet (packing seed " << job.tablet_seeds[0] << ")";
  } else {
    md << job.tablet_seeds.size() << " tablets (packing seeds";
    for (std::size_t k = 0; k < job.tablet_seeds.size(); ++k) md << (k ? ", " : " ") << job.tablet_seeds[k];
    md << "; sigma_f is their mean +- sd, the mode their combined call)";
  }
  md << " in " << Fixed(seconds, 0) << " s.\n";
  return md.str();
}

void RunTable(const TableOptions& o) {
  const nlohmann::json config = o.config.empty() ? nlohmann::json::object() : engine::ReadJsonFile(o.config);
  const nlohmann::json base = protocol::LoadScenario("", o.sets, TableScenario(config, o.config)).given;
  PaperTableJob job = ReadPaperTableJob(config, o.config);
  job.scenario = base;
  job.cache = o.cache;
  engine::OutputFolder folder = OpenOutputs(o.out, "table",
                                            {"table.md", "table.csv", "table.json", "grid.csv", "table_scenario.json", "report.html"},
                                            {kEvaluationLog});
  ProgressLine& progress = StderrProgress();
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  job.on_forward = [&](const PaperVariant& v, const TablePoint& p) {
    progress.Line(Printf("forward %-24s E_b %6.1f sigma_c %5.2f -> sigma_f %.3f MPa, %s (%.0f s)", v.name.c_str(),
                         v.E_b(), v.sigma_c(), p.sigma_f, p.mode.c_str(), elapsed()));
  };
  job.on_grid_point = [&](std::size_t done, std::size_t total, const TablePoint& p) {
    progress.Line(Printf("grid %zu/%zu: E_b %6.1f sigma_c %5.2f -> sigma_f %.3f MPa, %s (%.0f s)", done, total, p.E_b,
                         p.sigma_c, p.sigma_f, p.mode.c_str(), elapsed()));
  };
  job.on_grid_done = [&](const std::vector<TablePoint>& grid) { folder.Write("grid.csv", GridCsv(grid)); };
  job.run_fit = [&](std::size_t k, const PaperVariant& v, FitJob fit) {
    // The scenario the fits ran, beside their outputs.
    if (config.contains("scenario")) folder.Write("table_scenario.json", base.dump(2) + "\n");
    progress.Line(Printf("fitting %s to %zu curve file(s) (%.0f s)", v.name.c_str(), fit.curves.size(), elapsed()));
    return RunAndReportFit(std::move(fit), folder, "fit_" + std::to_string(k + 1) + "/");
  };

  progress.Line(Printf("preparing %zu tablet(s) (cached in %s)", job.tablet_seeds.size(), o.cache.c_str()));
  const PaperTable table = RunPaperTable(job);

  nlohmann::json rows = nlohmann::json::array();
  std::string md = MdHeader(), csv = CsvHeader();
  for (const PaperTableRow& r : table.rows) {
    rows.push_back(RowJson(r));
    md += MdRow(r, job.tablet_seeds.size());
    csv += CsvRow(r);
  }
  md += MdFootnote(job, table, elapsed());
  folder.Write("table.md", md);
  folder.Write("table.csv", csv);
  const nlohmann::json table_json = {{"rows", rows}, {"grid", {{"E_b_MPa", job.grid_E_b}, {"sigma_c_MPa", job.grid_sigma_c}}},
                                     {"scenario", base}, {"tablet_seeds", job.tablet_seeds},
                                     {"rule", BreakageRuleToJson(job.rule)}, {"runs", table.runs}, {"ranks", calibration::farm::Size()},
                                     {"wall_seconds", elapsed()}};
  folder.Write("table.json", table_json.dump(2) + "\n");
  folder.Write("report.html", TableReportHtml(table_json, o.out));  // after the PNGs it embeds
  folder.Complete();
  std::printf("%s\noutputs in %s: report.html, table.md, table.csv, table.json, grid.csv, complete.json\n", md.c_str(),
              o.out.c_str());
}

}  // namespace

void RegisterTable(CLI::App& app) {
  auto o = std::make_shared<TableOptions>();
  CLI::App* cmd = app.add_subcommand("table", "the paper's six variants beside ours: forward, inverse and fitted");
  cmd->add_option("config", o->config, "table JSON (scenario, grid, fits; default: all defaults)")->check(CLI::ExistingFile);
  cmd->add_option("--out", o->out, "output folder")->capture_default_str();
  cmd->add_option("--set", o->sets, "scenario override path=value (repeatable)");
  cmd->add_option("--cache", o->cache, "folder of prepared tablets")->capture_default_str();
  AddThreadsOption(cmd);
  cmd->callback([o] { RunTable(*o); });
}

}  // namespace agglofit::app
