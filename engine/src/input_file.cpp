#include "agglofit/engine/input_file.h"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>

namespace agglofit::engine {

namespace {

std::string KindOf(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

}  // namespace

std::string InputFileProblem(const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0) return std::string("cannot open: ") + std::strerror(errno);
  if (!S_ISREG(st.st_mode)) return "is " + KindOf(st.st_mode) + "; expected a regular file";
  return "";
}

std::string QuoteForMessage(std::string_view text, std::size_t limit) {
  std::string out;
  const std::size_t shown = std::min(text.size(), limit);
  for (std::size_t k = 0; k < shown; ++k) {
    const unsigned char c = static_cast<unsigned char>(text[k]);
    if (c == '\t') out += "\\t";
    else if (c == '\r') out += "\\r";
    else if (c == '\n') out += "\\n";
    else if (c == '\\') out += "\\\\";
    else if (c >= 0x20 && c < 0x7f) out += static_cast<char>(c);
    else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02X", c);
      out += hex;
    }
  }
  if (shown < text.size()) out += "... (" + std::to_string(text.size() - shown) + " more bytes)";
  return out;
}

std::string EncodingProblem(std::string_view b) {
  auto starts = [&](std::string_view m) { return b.substr(0, m.size()) == m; };
  using namespace std::string_view_literals;
  // UTF-32 LE begins like UTF-16 LE: test it first.
  if (starts("\xFF\xFE\x00\x00"sv)) return "is UTF-32 (little-endian byte-order mark); expected UTF-8 or ASCII text";
  if (starts("\x00\x00\xFE\xFF"sv)) return "is UTF-32 (big-endian byte-order mark); expected UTF-8 or ASCII text";
  if (starts("\xFF\xFE"sv)) return "is UTF-16 (little-endian byte-order mark); expected UTF-8 or ASCII text";
  if (starts("\xFE\xFF"sv)) return "is UTF-16 (big-endian byte-order mark); expected UTF-8 or ASCII text";
  return "";
}

}  // namespace agglofit::engine
