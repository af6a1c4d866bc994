#include "gap_report.h"

#include <cmath>
#include <iterator>
#include <sstream>

#include "plot.h"
#include "progress_line.h"
#include "report_html.h"

namespace agglofit::app {

namespace {

using calibration::gap::GapResult;

// Both bar charts: clustered histograms of the CSV's columns.
// Labels are effect and region names: underscores are not subscripts (gnuplot's enhanced text).
constexpr const char* kClusteredBars =
    "set termoption noenhanced\nset style data histograms\nset style histogram clustered gap 1\n"
    "set style fill solid 0.8 border -1\nset rmargin 6\n";

void Warn(const std::string& why) {
  if (!why.empty()) StderrProgress().Line("agglofit gap: warning: no PNG: " + why);
}

// One block per condition (gnuplot's index), separated by two blank lines, each named in a comment.
void WriteCurves(engine::OutputFolder& folder, const std::string& sub, const GapResult& r) {
  std::ostringstream csv, plot;
  csv.precision(9);
  bool best = false;
  for (std::size_t c = 0; c < r.curves.size(); ++c) {
    const GapResult::CurvePlot& p = r.curves[c];
    best = best || !p.best.empty();
    csv << (c ? "\n\n" : "") << "# condition " << p.condition << (p.held_out ? " (held out)" : "") << '\n'
        << "dLD,data_mean_MPa,data_sd_MPa,base_MPa,best_MPa\n";
    for (std::size_t k = 0; k < p.dLD.size(); ++k)
      csv << p.dLD[k] << ',' << p.data_mean[k] << ',' << p.data_sd[k] << ',' << p.base[k] << ','
          << (p.best.empty() ? std::string("NaN") : std::to_string(p.best[k])) << '\n';
  }
  folder.Write(sub + "gap_curves.csv", csv.str());
  plot << "set title 'Data (mean +- sd), base fit and the best refit'\nset xlabel 'dL/D [-]'\nset ylabel 'sigma_1 [MPa]'\n"
       << "set key top left\nplot ";
  // One condition: data blue, base fit grey, the effect red. Several: a colour per condition, and the
  // line style says which curve (data solid, base fit dashed, with the effect dotted).
  static constexpr const char* kConditionColours[] = {"#2050a0", "#c03020", "#208040", "#a06010", "#7030a0", "#108090"};
  const bool several = r.curves.size() > 1;
  for (std::size_t c = 0; c < r.curves.size(); ++c) {
    const GapResult::CurvePlot& p = r.curves[c];
    const std::string i = std::to_string(c), name = p.condition + (p.held_out ? " (held out)" : "");
    const std::string colour = kConditionColours[c % std::size(kConditionColours)];
    const std::string data = several ? colour : "#2050a0", base = several ? colour : "#808080",
                      effect = several ? colour : "#c03020";
    plot << (c ? ", " : "") << "'gap_curves.csv' index " << i << " using 1:($2-$3):($2+$3) with filledcurves fc rgb '#c8d8f0' fs transparent solid 0.5 notitle, "
         << "'' index " << i << " using 1:2 with lines lw 2 lc rgb '" << data << "' title '" << name << ": data', "
         << "'' index " << i << " using 1:4 with lines lw 2 dt 2 lc rgb '" << base << "' title '" << name << ": base fit'";
    if (best)
      plot << ", '' index " << i << " using 1:5 with lines lw 2 " << (several ? "dt 3 " : "") << "lc rgb '" << effect << "' title '"
           << name << ": with the effect'";
  }
  plot << "\n";
  Warn(RenderGnuplot(folder, sub + "gap_curves", plot.str()));
}

void WriteRegions(engine::OutputFolder& folder, const std::string& sub, const nlohmann::json& g) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "region,base_share,best_share\n";
  const nlohmann::json& base = g.at("regions").at("base");
  const bool has_best = g.at("regions").contains("best");
  const double base_cost = g.at("base_fit").at("cost");
  for (std::size_t c = 0; c < base.size(); ++c)
    for (std::size_t k = 0; k < base[c].at("regions").size(); ++k) {
      const auto& rb = base[c].at("regions")[k];
      csv << '"' << base[c].at("condition").get<std::string>() << ' ' << rb.at("region").get<std::string>() << "\","
          << rb.at("share").get<double>() << ',';
      // The best refit's share of the base's total, so the bars compare absolute misfit.
      if (has_best) {
        const auto& rx = g.at("regions").at("best")[c].at("regions")[k];
        const double best_cost = g.at("base_fit").at("cost").get<double>() *
                                 std::pow(1.0 - g.at("verdict").at("shrink_fitted").get<double>(), 2.0);
        csv << rx.at("share").get<double>() * best_cost / base_cost;
      } else {
        csv << "NaN";
      }
      csv << '\n';
    }
  folder.Write(sub + "gap_regions.csv", csv.str());
  Warn(RenderGnuplot(folder, sub + "gap_regions",
                     "set title 'Share of the base fit''s weighted squared misfit, by curve region'\n"
                     + std::string(kClusteredBars) +
                     "set ylabel 'share of the base misfit [-]'\nset xtics rotate by -30\nset yrange [0:*]\n"
                     "plot 'gap_regions.csv' using 2:xtic(1) lc rgb '#808080' title 'base fit'" +
                     // Without a verdict the column is all NaN, which gnuplot refuses as a histogram.
                     std::string(has_best ? ", '' using 3 lc rgb '#c03020' title 'with the verdict''s effect'" : "") + "\n"));
}

void WriteRanking(engine::OutputFolder& folder, const std::string& sub, const nlohmann::json& g) {
  std::ostringstream csv;
  csv.precision(6);
  csv << "effect,screen_z,drop_z\n";
  for (const auto& r : g.at("ranking"))
    csv << r.at("effect").get<std::string>() << ',' << std::max(-5.0, r.at("screen").at("z").get<double>()) << ','
        << (r.contains("refit") ? std::to_string(std::max(-5.0, r.at("refit").at("drop_z").get<double>())) : std::string("0")) << '\n';
  folder.Write(sub + "gap_ranking.csv", csv.str());
  Warn(RenderGnuplot(folder, sub + "gap_ranking",
                     "set title 'Candidate effects: explained misfit above packing noise (noise sd)'\n"
                     + std::string(kClusteredBars) +
                     "set ylabel 'z [noise sd]'\nset xtics rotate by -30\nset arrow from graph 0, first 3 to graph 1, first 3 nohead dt 2\n"
                     "plot 'gap_ranking.csv' using 2:xtic(1) lc rgb '#2050a0' title 'screening (signature at the probe)', "
                     "'' using 3 lc rgb '#c03020' title 'refit (drop of the misfit)'\n"));
}

}  // namespace

std::vector<std::string> GapOutputs() {
  std::vector<std::string> names{"gap.json", "gap.md", "report.html"};
  for (const char* plot : {"gap_curves", "gap_regions", "gap_ranking"})
    for (const char* ext : {".csv", ".gp", ".png"}) names.push_back(std::string(plot) + ext);
  return names;
}

void WriteGapOutputs(engine::OutputFolder& folder, const std::string& sub, const GapResult& r) {
  folder.Write(sub + "gap.json", r.json.dump(2) + "\n");
  folder.Write(sub + "gap.md", calibration::gap::GapMarkdown(r.json));
  WriteCurves(folder, sub, r);
  WriteRegions(folder, sub, r.json);
  WriteRanking(folder, sub, r.json);
  // After the PNGs it embeds.
  const std::string dir = sub.empty() ? folder.dir() : folder.dir() + "/" + sub.substr(0, sub.size() - 1);
  folder.Write(sub + "report.html", GapReportHtml(r.json, dir));
}

}  // namespace agglofit::app
