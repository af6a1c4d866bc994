#pragma once
// The cell-level rules of the curve CSV files, shared by the curve reader and the reader of the
// simulation columns, so that both skip the same rows and report a bad cell the same way.
#include <fstream>
#include <optional>
#include <string>
#include <vector>

namespace agglofit::calibration::detail {

// The file opened for reading (a regular file only), past a UTF-8 byte-order mark; CurveError
// naming the file otherwise (or for a UTF-16/32 file).
std::ifstream OpenCsvFile(const std::string& path);
// Comma-separated cells, each trimmed of blanks; a trailing comma gives a last empty cell.
std::vector<std::string> SplitCsv(const std::string& line);
// Blank lines, '#' comments and lines of separators only carry no data.
bool SkippedRow(const std::string& line);
// "file:line: column 'name'", the prefix of every cell error.
std::string Where(const std::string& path, std::size_t line, const std::string& column);
// The whole text as a number (no trailing characters; a subnormal such as 1e-320 is a number), or
// nothing; may be infinite.
std::optional<double> WholeNumber(const std::string& text);
// The whole cell as a finite number, else CurveError naming `where`.
double ParseNumber(const std::string& text, const std::string& where);

}  // namespace agglofit::calibration::detail
