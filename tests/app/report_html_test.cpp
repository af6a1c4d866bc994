// report.html (app/report_html.h) from hand-written JSON like the commands write and a tiny PNG
// made by gnuplot: the escaping and base64 pieces against their definitions, and the three pages
// rendered in a real headless browser (Debian's chromium), which must show the verdict and decode
// every embedded image, with no script and nothing fetched from outside the page.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <sys/wait.h>

#include "report_html.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

using app::Base64;
using app::HtmlEscape;
using nlohmann::json;

constexpr const char* kPlusMinus = "\xc2\xb1";  // what the page's &plusmn; reads as

TEST(ReportHtml, Base64MatchesTheRfc4648TestVectors) {
  EXPECT_EQ(Base64(""), "");
  EXPECT_EQ(Base64("f"), "Zg==");
  EXPECT_EQ(Base64("fo"), "Zm8=");
  EXPECT_EQ(Base64("foo"), "Zm9v");
  EXPECT_EQ(Base64("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64(std::string("\xff\x00\xfe", 3)), "/wD+");
}

TEST(ReportHtml, EscapesTheFiveMarkupCharacters) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(HtmlEscape("sigma_c/E_b = 0.04"), "sigma_c/E_b = 0.04");
}

// -- fixtures: the shapes characterise.json, table.json and gap.json have

const char* kName = "PS <script>alert(1)</script> & co";

json FitJson(double eb, const json& eb_sd, double sc, const json& sc_sd) {
  return {{"parameters",
           {{{"name", "E_b"}, {"unit", "MPa"}, {"value", eb}, {"sigma", eb_sd}, {"bounds", {20, 2000}}, {"log", true}},
            {{"name", "sigma_c"}, {"unit", "MPa"}, {"value", sc}, {"sigma", sc_sd}, {"bounds", {2, 60}}, {"log", true}}}},
          {"cost", 1.5}, {"residual_rms", 0.9}, {"residual_rms_pre_peak", 0.7}, {"residual_rms_post_peak", 1.2},
          {"evaluations", 20}, {"simulations", 20}, {"infeasible", 0}, {"wall_seconds", 2354.0}, {"method", "ceres"},
          {"termination", "budget used up"}, {"replicates", 3}, {"tablet_seeds", {1, 2, 3}},
          {"warnings", {"replicate 2 <ends> early & is cut"}}};
}

json Mode(const std::string& source, const std::string& mode) {
  return {{"source", source}, {"mode", mode}, {"conclusive", true},
          {"probability", {{"brittle", 0.1}, {"semi_brittle", 0.8}, {"ductile", 0.1}}}};
}

json CharacteriseJson() {
  return {{"name", kName},
          {"fit", FitJson(309.5, 72.0, 13.8, 1.2)},
          {"mode_of_data", Mode("data mean", "semi-brittle")},
          {"mode_of_fitted_curve", Mode("fitted DEM", "brittle")},
          {"map", {{"sigma_c_over_E_b", 0.0446}, {"sigma_c_over_E_b_sd", 0.01}, {"E_b_over_E", 0.124}, {"E_b_over_E_sd", 0.03},
                   {"particle_E_MPa", 2500}, {"region", "semi-brittle (sigma_c/E_b < 0.1)"}}},
          {"sigma_f_data_MPa", 0.78}};
}

// Two variants: the first matches at the paper's parameters (0.80 within 0.84 +- 0.10, and its
// mode admits semi-brittle), the second does not (0.70 against 0.51 +- 0.06); only the first is fitted.
json TableJson() {
  json fitted = FitJson(240.0, 30.0, 11.0, nullptr);
  fitted["label"] = "synthetic twins";
  json row1 = {{"variant", "PS"},
               {"paper", {{"E_b_MPa", {200, 300}}, {"sigma_c_MPa", {10, 12}}, {"sigma_f_MPa", {0.84, 0.10}},
                          {"mode", "semi-brittle (some brittle)"}}},
               {"forward", {{"E_b_MPa", 250}, {"sigma_c_MPa", 11}, {"sigma_f_MPa", 0.80}, {"mode", "semi-brittle"}}},
               {"inverse", {{"consistent_cells", 2}, {"paper_point_inside", true}, {"E_b_MPa", {200, 400}}, {"sigma_c_MPa", {7.5, 11.25}}}},
               {"fitted", fitted}};
  json row2 = {{"variant", "PS steamed"},
               {"paper", {{"E_b_MPa", {200, 300}}, {"sigma_c_MPa", {7.5, 7.5}}, {"sigma_f_MPa", {0.51, 0.06}}, {"mode", "semi-brittle"}}},
               {"forward", {{"E_b_MPa", 250}, {"sigma_c_MPa", 7.5}, {"sigma_f_MPa", 0.70}, {"mode", "ductile"}}},
               {"inverse", {{"consistent_cells", 0}, {"paper_point_inside", false}}}};
  return {{"rows", {row1, row2}}, {"grid", {{"E_b_MPa", {100, 200, 400}}, {"sigma_c_MPa", {5, 7.5, 11.25}}}}, {"runs", 11},
          {"wall_seconds", 640.0}};
}

json GapJson() {
  json region = {{"region", "post-peak"}, {"dLD_from", 0.01}, {"dLD_to", 0.03}, {"points", 12}, {"share", 0.6},
                 {"rms", 1.1}, {"mean", -0.4}, {"too_few_points", false}};
  return {{"verdict", {{"effect", "machine_compliance"}, {"shrink_fitted", 0.4}, {"shrink_held_out", 0.3}, {"drop_z", 7.5},
                       {"parameters", {{{"name", "machine_compliance.compliance"}, {"unit", "m/N"}, {"value", 2e-7}, {"sigma", 3e-8}}}}}},
          {"base_fit", {{"parameters", {{{"name", "E_b"}, {"unit", "MPa"}, {"value", 250.0}, {"sigma", 20.0}}}},
                        {"weighted_rms", 2.0}, {"cost", 40.0}, {"evaluations", 12}, {"termination", "converged"}}},
          {"noise", {{"noise_rms_after_base_fit", 0.8}, {"note", "packing scatter pooled"}}},
          {"held_out", {{"kind", "condition"}, {"condition", "76 MPa"}}},
          {"regions", {{"base", {{{"condition", "153 MPa"}, {"regions", {region}}}}}}},
          {"ranking", {{{"effect", "machine_compliance"}, {"screen", {{"fraction", 0.5}, {"z", 9.0}}},
                        {"refit", {{"shrink_fitted", 0.4}, {"shrink_held_out", 0.3}, {"drop_z", 7.5}}}},
                       {{"effect", "bond_fatigue"}, {"screen", {{"fraction", 0.05}, {"z", 0.5}}}, {"note", "below <3> sd"}}}},
          {"evaluations", {{"beyond_base", 30}}}};
}

// A 40 x 30 pixel PNG made by gnuplot (a dependency of the project).
void MakePng(const std::string& path) {
  const std::string cmd = "gnuplot -e \"set terminal pngcairo size 40,30; set output '" + path + "'; unset tics; unset key; "
                          "plot x\" 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "gnuplot could not make " << path << " (apt-get install gnuplot-nox)";
}

std::string RunCapture(const std::string& cmd, int& status) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int w = pclose(p);
  status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  return out;
}

// The DOM serialises text with & < > escaped.
std::string UnescapeText(std::string s) {
  for (auto [from, to] : {std::pair{"&lt;", "<"}, std::pair{"&gt;", ">"}, std::pair{"&amp;", "&"}}) {
    for (std::size_t at = 0; (at = s.find(from, at)) != std::string::npos; at += std::string(to).size())
      s.replace(at, std::string(from).size(), to);
  }
  return s;
}

// The test's probe page (not part of any report): it loads each report in a frame and, once all
// have loaded, writes what it finds there as JSON into its own DOM, which chromium dumps.
constexpr const char* kProbe = R"(<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe src="characterise/report.html"></iframe><iframe src="table/report.html"></iframe><iframe src="gap/report.html"></iframe>
<script>
window.onload = function() {
  const pages = Array.from(document.querySelectorAll('iframe')).map(function(f) {
    const d = f.contentDocument;
    const outside = Array.from(d.querySelectorAll('[src],[href]')).map(function(e) {
      return e.getAttribute('src') || e.getAttribute('href'); }).filter(function(u) { return !u.startsWith('data:'); });
    return {title: d.title, verdict: d.getElementById('verdict') ? d.getElementById('verdict').textContent : null,
            text: d.body.textContent, scripts: d.scripts.length, outside: outside,
            images: Array.from(d.images).map(function(i) { return {alt: i.alt, complete: i.complete, width: i.naturalWidth, height: i.naturalHeight}; })};
  });
  document.getElementById('result').textContent = JSON.stringify(pages);
};
</script></body></html>
)";

TEST(ReportHtml, TheThreePagesRenderInChromiumWithTheirVerdictsAndImages) {
  int status = -1;
  (void)RunCapture("command -v chromium", status);
  ASSERT_EQ(status, 0) << "chromium is not installed: apt-get install chromium (scripts/deps.sh installs it)";

  const std::string root = ScratchPath("report_pages");
  std::filesystem::remove_all(root);
  for (const char* sub : {"characterise", "table/fit_1", "gap"}) std::filesystem::create_directories(root + "/" + sub);
  for (const char* png : {"characterise/fit.png", "characterise/mode_map.png", "table/fit_1/fit.png", "gap/gap_curves.png",
                          "gap/gap_regions.png", "gap/gap_ranking.png"})
    ASSERT_NO_FATAL_FAILURE(MakePng(root + "/" + png));
  std::ofstream(root + "/characterise/report.html") << app::CharacteriseReportHtml(CharacteriseJson(), root + "/characterise");
  std::ofstream(root + "/table/report.html") << app::TableReportHtml(TableJson(), root + "/table");
  std::ofstream(root + "/gap/report.html") << app::GapReportHtml(GapJson(), root + "/gap");
  std::ofstream(root + "/probe.html") << kProbe;

  // --allow-file-access-from-files: the probe may read its frames' documents; the virtual time
  // budget lets every frame and image load before the DOM is dumped.
  const std::string dom = RunCapture("timeout 120 chromium --headless --no-sandbox --disable-gpu --allow-file-access-from-files "
                                     "--user-data-dir=" + root + "/profile --virtual-time-budget=10000 --dump-dom file://" +
                                         root + "/probe.html 2>/dev/null",
                                     status);
  ASSERT_EQ(status, 0) << dom;
  const std::string open = "<pre id=\"result\">";
  const std::size_t from = dom.find(open), to = dom.find("</pre>");
  ASSERT_NE(from, std::string::npos) << dom;
  const std::string result = UnescapeText(dom.substr(from + open.size(), to - from - open.size()));
  ASSERT_NE(result, "pending") << "the probe saw no load event";
  const json pages = json::parse(result);
  ASSERT_EQ(pages.size(), 3u);

  const std::size_t expected_images[] = {2, 1, 3};  // the PNGs made above, per page
  for (std::size_t k = 0; k < 3; ++k) {
    const json& p = pages[k];
    SCOPED_TRACE(p.at("title").get<std::string>());
    EXPECT_EQ(p.at("scripts"), 0) << "a report has no script";
    EXPECT_TRUE(p.at("outside").empty()) << "fetched from outside the page: " << p.at("outside").dump();
    ASSERT_EQ(p.at("images").size(), expected_images[k]);
    for (const json& img : p.at("images")) {
      EXPECT_TRUE(img.at("complete").get<bool>()) << img.dump();
      EXPECT_EQ(img.at("width"), 40) << "did not decode: " << img.dump();
      EXPECT_EQ(img.at("height"), 30) << "did not decode: " << img.dump();
    }
    ASSERT_TRUE(p.at("verdict").is_string()) << "no verdict";
    // The verdict comes first: before any figure's caption.
    const std::string text = p.at("text");
    EXPECT_LT(text.find(p.at("verdict").get<std::string>()), text.find(".png:"));
  }

  const std::string pm = kPlusMinus;
  const std::string characterise = pages[0].at("verdict");
  EXPECT_NE(characterise.find("E_b = 309.5 " + pm + " 72 MPa"), std::string::npos) << characterise;
  EXPECT_NE(characterise.find("sigma_c = 13.8 " + pm + " 1.2 MPa"), std::string::npos) << characterise;
  EXPECT_NE(characterise.find("data mean: semi-brittle"), std::string::npos) << characterise;
  EXPECT_NE(characterise.find("fitted DEM curve: brittle"), std::string::npos) << characterise;
  EXPECT_NE(characterise.find("semi-brittle (sigma_c/E_b < 0.1)"), std::string::npos) << characterise;
  // The name's markup is text on the page: the title reads it back verbatim and no script came of it.
  EXPECT_EQ(pages[0].at("title"), std::string("agglofit characterise: ") + kName);
  EXPECT_NE(pages[0].at("text").get<std::string>().find("replicate 2 <ends> early & is cut"), std::string::npos);

  const std::string table = pages[1].at("verdict");
  EXPECT_NE(table.find("1 of 2 variants match at the paper's bond parameters"), std::string::npos) << table;
  EXPECT_NE(table.find("1 of 2 have the paper's point inside"), std::string::npos) << table;
  EXPECT_NE(pages[1].at("text").get<std::string>().find("(1-sigma unavailable)"), std::string::npos)
      << "the fitted row's sigma_c has no 1-sigma (null)";

  const std::string gap = pages[2].at("verdict");
  EXPECT_NE(gap.find("The likely cause: machine_compliance."), std::string::npos) << gap;
  EXPECT_NE(gap.find("shrinks by 40 % on the fitted data and by 30 % on the held-out data"), std::string::npos) << gap;
  EXPECT_NE(pages[2].at("text").get<std::string>().find("below <3> sd"), std::string::npos);
}

TEST(ReportHtml, AMissingPngIsNamedOnThePageInsteadOfAnImage) {
  const std::string dir = ScratchPath("report_no_png");
  std::filesystem::create_directories(dir);
  const std::string html = app::CharacteriseReportHtml(CharacteriseJson(), dir);
  EXPECT_EQ(html.find("<img"), std::string::npos);
  EXPECT_NE(html.find("fit.png was not made"), std::string::npos);
  EXPECT_NE(html.find("mode_map.png was not made"), std::string::npos);
}

TEST(ReportHtml, AJsonOfTheWrongShapeIsAnErrorNamingTheFile) {
  json c = CharacteriseJson();
  c.erase("map");
  try {
    (void)app::CharacteriseReportHtml(c, ScratchPath("report_bad"));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("characterise.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("map"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace agglofit::testing
