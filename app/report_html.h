#pragma once
// report.html: the page a person reads after characterise, table or gap. One self-contained file:
// the verdict first, then the figures (the folder's PNGs embedded as base64 data URIs), the table
// rows and the diagnostics. It is built only from what the command already wrote (its JSON and PNGs),
// so it can be rebuilt and tested without a DEM run. No script, no external file, no network; every
// piece of text is HTML-escaped.
#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace agglofit::app {

// Text as HTML character data or a quoted attribute value (& < > " ' escaped).
std::string HtmlEscape(std::string_view text);
// RFC 4648 base64 with padding.
std::string Base64(std::string_view bytes);

// The pages, from the command's JSON and the PNGs in `dir` (a missing PNG is named on the page).
// characterise.json; table.json (with fit_<k>/fit.png for the fitted rows); gap.json.
std::string CharacteriseReportHtml(const nlohmann::json& characterise, const std::string& dir);
std::string TableReportHtml(const nlohmann::json& table, const std::string& dir);
std::string GapReportHtml(const nlohmann::json& gap, const std::string& dir);

}  // namespace agglofit::app
