#include "report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "agglofit/calibration/gap/diagnosis.h"
#include "agglofit/calibration/paper_table.h"

namespace agglofit::app {

using nlohmann::json;

std::string HtmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(std::string_view bytes) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::size_t n = std::min<std::size_t>(3, bytes.size() - i);
    std::uint32_t v = 0;
    for (std::size_t k = 0; k < 3; ++k)
      v = v << 8 | (k < n ? static_cast<unsigned char>(bytes[i + k]) : 0u);
    for (std::size_t k = 0; k < 4; ++k) out += k <= n ? kAlphabet[(v >> (18 - 6 * k)) & 63] : '=';
  }
  return out;
}

namespace {

// The page's text pieces, escaped where they enter it.
std::string E(const std::string& s) { return HtmlEscape(s); }

std::string Num(const json& x, int digits = 4) {
  if (!x.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x.get<double>());
  return buf;
}

std::string Percent(const json& x) {
  if (!x.is_number()) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100.0 * x.get<double>());
  return buf;
}

// "value +- sigma unit"; an unavailable 1-sigma (null) says so.
std::string WithSigma(const json& value, const json& sigma, const std::string& unit) {
  std::string s = Num(value);
  s += " &plusmn; ";
  s += sigma.is_number() ? Num(sigma, 2).c_str() : "(1-sigma unavailable)";
  if (!unit.empty() && unit != "-") s.append(" ").append(E(unit));
  return s;
}

std::string Text(const json& j, const char* key) {
  return j.contains(key) && j.at(key).is_string() ? j.at(key).get<std::string>() : std::string("-");
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "";
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A PNG of the folder embedded in the page, or a note that it was not made.
std::string Figure(const std::string& dir, const std::string& png, const std::string& caption) {
  const std::string bytes = ReadBytes(dir + "/" + png);
  std::ostringstream h;
  h << "<figure>";
  if (bytes.empty())
    h << "<p class=\"missing\">" << E(png) << " was not made (is gnuplot installed? see the command's warnings).</p>";
  else
    h << "<img alt=\"" << E(png) << "\" src=\"data:image/png;base64," << Base64(bytes) << "\">";
  h << "<figcaption>" << E(png) << ": " << E(caption) << "</figcaption></figure>\n";
  return h.str();
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
    "h1{font-size:1.5em}h2{font-size:1.2em;border-bottom:1px solid #ccc;margin-top:2em}"
    ".verdict{background:#eef3fb;border-left:4px solid #2050a0;padding:0.6em 1em;font-size:1.05em}"
    "table{border-collapse:collapse;margin:0.5em 0}td,th{border:1px solid #bbb;padding:0.2em 0.5em;text-align:left}"
    "th{background:#f0f0f0}table{font-size:0.85em}figure{margin:1em 0}img{max-width:100%}.missing{color:#a03020}"
    ".warnings li{color:#a05000}";

std::string Page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + E(title) + "</title><style>" + kStyle +
         "</style></head>\n<body>\n<h1>" + E(title) + "</h1>\n" + body + "</body></html>\n";
}

// A table from a header and rows of already-escaped cells.
std::string HtmlTable(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream h;
  h << "<table><tr>";
  for (const std::string& c : header) h << "<th>" << c << "</th>";
  h << "</tr>\n";
  for (const auto& r : rows) {
    h << "<tr>";
    for (const std::string& c : r) h << "<td>" << c << "</td>";
    h << "</tr>\n";
  }
  h << "</table>\n";
  return h.str();
}

std::string Warnings(const json& fit) {
  if (!fit.contains("warnings") || fit.at("warnings").empty()) return "<p>Warnings: none.</p>\n";
  std::string h = "<p>Warnings:</p><ul class=\"warnings\">";
  for (const json& w : fit.at("warnings")) h += "<li>" + E(w.get<std::string>()) + "</li>";
  return h + "</ul>\n";
}

// fit.json's diagnostics: the parameters with their bounds, the residual by region, the evaluations.
std::string FitDiagnostics(const json& fit) {
  std::vector<std::vector<std::string>> params;
  for (const json& p : fit.at("parameters")) {
    const std::string unit = p.at("unit").get<std::string>();
    params.push_back({E(p.at("name").get<std::string>()), WithSigma(p.at("value"), p.at("sigma"), unit),
                      Num(p.at("bounds").at(0)) + " - " + Num(p.at("bounds").at(1)) + " " + E(unit) +
                          (p.value("log", false) ? " (log)" : "")});
  }
  std::string h = HtmlTable({"parameter", "fitted (1 sigma)", "bounds"}, params);
  if (fit.contains("sigma_unavailable")) h += "<p>1-sigma unavailable: " + E(fit.at("sigma_unavailable").get<std::string>()) + "</p>\n";
  h += HtmlTable({"", "whole curve", "pre-peak", "post-peak"},
                 {{"weighted residual RMS", Num(fit.at("residual_rms")), Num(fit.value("residual_rms_pre_peak", json())),
                   Num(fit.value("residual_rms_post_peak", json()))}});
  std::ostringstream e;
  e << "<p>" << Num(fit.at("evaluations")) << " evaluations (" << Num(fit.value("simulations", json())) << " DEM runs, "
    << Num(fit.value("infeasible", json())) << " infeasible) in " << Num(fit.value("wall_seconds", json()), 3) << " s; method "
    << E(Text(fit, "method")) << "; " << E(Text(fit, "termination")) << "; cost " << Num(fit.value("cost", json()))
    << ". Replicate curves: " << Num(fit.value("replicates", json())) << "; simulated tablets (packing seeds): ";
  std::string sep;
  for (const json& seed : fit.value("tablet_seeds", json::array())) e << std::exchange(sep, ", ") << E(seed.dump());
  e << ".</p>\n";
  return h + e.str() + Warnings(fit);
}

// The fitted value of a parameter by name (E_b, sigma_c), with its 1-sigma.
std::string FittedValue(const json& fit, const std::string& name) {
  for (const json& p : fit.at("parameters"))
    if (p.at("name") == name) return WithSigma(p.at("value"), p.at("sigma"), p.at("unit").get<std::string>());
  return "-";
}

std::string ModeCell(const json& c) {
  std::string s = E(c.at("mode").get<std::string>());
  if (c.contains("conclusive") && !c.at("conclusive").get<bool>()) s += " (inconclusive)";
  return s;
}

std::string ModeDetails(const char* what, const json& c) {
  const json& p = c.at("probability");
  return "<li>" + E(what) + ": " + ModeCell(c) + "; probability brittle " + Num(p.at("brittle"), 2) +
         ", semi-brittle " + Num(p.at("semi_brittle"), 2) + ", ductile " + Num(p.at("ductile"), 2) + "</li>";
}

// A JSON access error as an error that names the file the page is built from.
template <class F>
std::string Building(const char* file, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("report.html: ") + file + " is not as expected: " + e.what());
  }
}

}  // namespace

std::string CharacteriseReportHtml(const json& c, const std::string& dir) {
  return Building("characterise.json", [&] {
    const json& fit = c.at("fit");
    const json& map = c.at("map");
    const std::string name = c.at("name").get<std::string>();
    const std::string mode_data = ModeCell(c.at("mode_of_data")), mode_fit = ModeCell(c.at("mode_of_fitted_curve"));
    const std::string eb = FittedValue(fit, "E_b"), sc = FittedValue(fit, "sigma_c");
    const std::string region = E(map.at("region").get<std::string>());
    std::ostringstream b;
    b << "<p class=\"verdict\" id=\"verdict\">Fitted bond parameters (1 sigma): E_b = " << eb << ", sigma_c = " << sc
      << ". Breakage mode of the data mean: " << mode_data << "; of the fitted DEM curve: " << mode_fit
      << ". On the paper's mode map: " << region << ".</p>\n";
    if (fit.contains("warnings") && !fit.at("warnings").empty())
      b << "<p class=\"missing\">" << fit.at("warnings").size() << " warning(s): see the fit diagnostics below.</p>\n";
    b << "<h2>Curves</h2>\n" << Figure(dir, "fit.png", "the data mean +- sd of the replicates and the fitted DEM curve");
    b << "<h2>Table row</h2>\n"
      << HtmlTable({"material", "E_b", "sigma_c", "sigma_f data [MPa]", "mode (data)", "mode (fitted DEM)", "map region"},
                   {{E(name), eb, sc, Num(c.at("sigma_f_data_MPa")), mode_data, mode_fit, region}});
    b << "<h2>Mode map</h2>\n"
      << Figure(dir, "mode_map.png", "sigma_c/E_b against E_b/E: the paper's regions and six variants, and this fit")
      << "<p>This fit: sigma_c/E_b = " << WithSigma(map.at("sigma_c_over_E_b"), map.at("sigma_c_over_E_b_sd"), "")
      << ", E_b/E = " << WithSigma(map.at("E_b_over_E"), map.at("E_b_over_E_sd"), "") << " (E = " << Num(map.at("particle_E_MPa"))
      << " MPa): " << region << ".</p>\n";
    b << "<h2>Fit diagnostics</h2>\n" << FitDiagnostics(fit) << "<p>Breakage modes:</p><ul>"
      << ModeDetails("data mean", c.at("mode_of_data")) << ModeDetails("fitted DEM curve", c.at("mode_of_fitted_curve"))
      << "</ul>\n";
    return Page("agglofit characterise: " + name, b.str());
  });
}

std::string TableReportHtml(const json& t, const std::string& dir) {
  return Building("table.json", [&] {
    const json& rows = t.at("rows");
    std::size_t forward_match = 0, inside = 0, consistent = 0;
    std::vector<std::vector<std::string>> cells;
    std::string fits;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const json& r = rows[k];
      const json& paper = r.at("paper");
      const json& fw = r.at("forward");
      const json& inv = r.at("inverse");
      const double lab = paper.at("sigma_f_MPa").at(0), sd = paper.at("sigma_f_MPa").at(1);
      const bool mode_ok = calibration::ModeAgrees(paper.at("mode").get<std::string>(), fw.at("mode").get<std::string>());
      const bool sigma_ok = std::abs(fw.at("sigma_f_MPa").get<double>() - lab) <= sd;
      forward_match += mode_ok && sigma_ok;
      inside += inv.at("paper_point_inside").get<bool>();
      consistent += inv.at("consistent_cells").get<std::size_t>() > 0;
      auto range = [](const json& lohi) {
        return Num(lohi.at(0)) + (lohi.at(1) != lohi.at(0) ? " - " + Num(lohi.at(1)) : std::string());
      };
      std::string fe = "-", fs = "-";
      if (r.contains("fitted")) {
        fe = FittedValue(r.at("fitted"), "E_b") + " (" + E(Text(r.at("fitted"), "label")) + ")";
        fs = FittedValue(r.at("fitted"), "sigma_c");
        const std::string sub = "fit_" + std::to_string(k + 1);
        fits += "<h3>" + E(r.at("variant").get<std::string>()) + "</h3>\n" +
                Figure(dir + "/" + sub, "fit.png", "the variant's curves and the fitted DEM curve (" + sub + "/)") +
                FitDiagnostics(r.at("fitted"));
      }
      cells.push_back({E(r.at("variant").get<std::string>()), range(paper.at("E_b_MPa")), range(paper.at("sigma_c_MPa")),
                       Num(lab, 3) + " &plusmn; " + Num(sd, 2), E(paper.at("mode").get<std::string>()),
                       Num(fw.at("sigma_f_MPa"), 3) + (sigma_ok ? "" : " (outside the sd)"),
                       E(fw.at("mode").get<std::string>()) + (mode_ok ? "" : " (disagrees)"),
                       inv.at("consistent_cells").get<std::size_t>() == 0
                           ? std::string("none")
                           : range(inv.at("E_b_MPa")) + " x " + range(inv.at("sigma_c_MPa")),
                       inv.at("paper_point_inside").get<bool>() ? "yes" : "no", fe, fs});
    }
    const std::size_t n = rows.size();
    std::ostringstream b;
    b << "<p class=\"verdict\" id=\"verdict\">" << forward_match << " of " << n
      << " variants match at the paper's bond parameters (the paper's breakage mode and sigma_f within the lab's sd). "
      << inside << " of " << n << " have the paper's point inside the region of grid cells consistent with the lab ("
      << consistent << " of " << n << " have consistent cells at all).</p>\n";
    b << "<h2>The table</h2>\n"
      << HtmlTable({"variant", "paper E_b [MPa]", "paper sigma_c [MPa]", "lab sigma_f [MPa]", "paper mode", "(a) sim sigma_f [MPa]",
                    "(a) sim mode", "(b) consistent E_b x sigma_c [MPa]", "(b) paper point inside", "(c) fitted E_b",
                    "(c) fitted sigma_c"},
                   cells)
      << "<p>(a) forward: simulated at the middle of the paper's range; (b) inverse: the cells of the grid E_b = "
      << E(t.at("grid").at("E_b_MPa").dump()) << " MPa x sigma_c = " << E(t.at("grid").at("sigma_c_MPa").dump())
      << " MPa with |sigma_f - lab| &lt;= sd and the paper's mode; (c) fitted to the configured curves. " << Num(t.at("runs"))
      << " diametral runs in " << Num(t.value("wall_seconds", json()), 3) << " s.</p>\n";
    if (!fits.empty()) b << "<h2>Fits</h2>\n" << fits;
    return Page("agglofit table: the paper's six variants beside ours", b.str());
  });
}

std::string GapReportHtml(const json& g, const std::string& dir) {
  return Building("gap.json", [&] {
    const calibration::gap::GapVerdictText v = calibration::gap::GapVerdict(g);
    std::ostringstream b;
    b << "<p class=\"verdict\" id=\"verdict\"><strong>" << E(v.headline) << "</strong> " << E(v.body) << "</p>\n";
    b << "<h2>Curves</h2>\n" << Figure(dir, "gap_curves.png", "the data (mean +- sd), the base fit and the best refit");
    b << "<h2>Base fit</h2>\n";
    std::vector<std::vector<std::string>> params;
    for (const json& p : g.at("base_fit").at("parameters"))
      params.push_back({E(p.at("name").get<std::string>()), WithSigma(p.at("value"), p.value("sigma", json()), p.at("unit").get<std::string>())});
    b << HtmlTable({"parameter", "fitted (1 sigma)"}, params) << "<p>Weighted RMS misfit " << Num(g.at("base_fit").at("weighted_rms"))
      << " after " << Num(g.at("base_fit").at("evaluations")) << " evaluations (" << E(Text(g.at("base_fit"), "termination"))
      << "); packing noise alone would leave about " << Num(g.at("noise").value("noise_rms_after_base_fit", json())) << " ("
      << E(Text(g.at("noise"), "note")) << ").</p>\n";
    b << "<h2>Misfit by region</h2>\n" << Figure(dir, "gap_regions.png", "the share of the base fit's misfit by curve region");
    for (const char* which : {"base", "best"}) {
      if (!g.at("regions").contains(which)) continue;
      std::vector<std::vector<std::string>> rows;
      for (const json& c : g.at("regions").at(which))
        for (const json& r : c.at("regions"))
          rows.push_back({E(c.at("condition").get<std::string>()),
                          E(r.at("region").get<std::string>()) + (r.value("too_few_points", false) ? " (too few points)" : ""),
                          Num(r.at("dLD_from"), 3) + " - " + Num(r.at("dLD_to"), 3), Num(r.at("points")), Percent(r.at("share")),
                          Num(r.at("rms"), 3), Num(r.at("mean"), 3)});
      b << "<p>" << (std::string(which) == "base" ? "Base fit" : "With the verdict's effect") << ":</p>\n"
        << HtmlTable({"condition", "region", "dL/D", "points", "share", "rms", "mean (+: model above)"}, rows);
    }
    b << "<h2>Ranking of the candidate effects</h2>\n"
      << Figure(dir, "gap_ranking.png", "each candidate's screening and refit evidence, in noise sd");
    std::vector<std::vector<std::string>> ranking;
    for (const json& r : g.at("ranking")) {
      const bool refit = r.contains("refit");
      ranking.push_back({E(r.at("effect").get<std::string>()), Percent(r.at("screen").at("fraction")), Num(r.at("screen").at("z"), 3),
                         refit ? Percent(r.at("refit").at("shrink_fitted")) : "-",
                         refit ? Percent(r.at("refit").value("shrink_held_out", json())) : "-",
                         refit ? Num(r.at("refit").at("drop_z"), 3) : "-", E(r.value("note", std::string()))});
    }
    b << HtmlTable({"effect", "explains beyond E_b, sigma_c", "noise z", "refit: shrink fitted", "shrink held out", "drop z", "note"},
                   ranking);
    const json& h = g.at("held_out");
    b << "<h2>Held out</h2>\n<p>" << E(Text(h, "kind")) << (h.contains("condition") ? " (" + E(Text(h, "condition")) + ")" : "")
      << (h.contains("note") ? ": " + E(Text(h, "note")) : "") << ". Evaluations beyond the base fit: "
      << Num(g.at("evaluations").value("beyond_base", json())) << ".</p>\n";
    return Page("agglofit gap: where the base model misses the curves", b.str());
  });
}

}  // namespace agglofit::app
