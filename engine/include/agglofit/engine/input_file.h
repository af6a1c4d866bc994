#pragma once
// The rules every reader of an input file (scenario JSON, curve CSV, the paper's facts) shares, so
// that a bad file is refused the same way whatever reads it: only a regular file is opened (a FIFO
// would block the reader for ever and a directory reads as an empty file), a file that cannot be
// opened says why, and a value quoted in a message is short and printable (a 50 MB line or binary
// bytes would otherwise be echoed whole).
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>

namespace agglofit::engine {

// Why `path` cannot be read as an input file ("" if it can): missing or unreadable (the system's
// reason), or not a regular file (what it is instead).
std::string InputFileProblem(const std::string& path);

// The file opened for reading; otherwise throws Error("<path>: <why>").
template <class Error>
std::ifstream OpenInputFile(const std::string& path) {
  if (const std::string why = InputFileProblem(path); !why.empty()) throw Error(path + ": " + why);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open: " + std::strerror(errno));
  return in;
}

// At most this many characters of a value are quoted in a message.
inline constexpr std::size_t kQuoteLimit = 200;

// `text` for a message: bytes that are not printable ASCII escaped as \xNN (\t, \r, \n by name),
// cut after `limit` characters with the number of bytes left out.
std::string QuoteForMessage(std::string_view text, std::size_t limit = kQuoteLimit);

// The UTF-8 byte-order mark, which an editor may put at the start of a text file.
inline constexpr std::string_view kUtf8Bom = "\xEF\xBB\xBF";

// What is wrong with the first bytes of a text file that must be UTF-8 or ASCII ("" if nothing):
// a UTF-16 or UTF-32 byte-order mark, named so that the fix (save as UTF-8) is plain.
std::string EncodingProblem(std::string_view first_bytes);

}  // namespace agglofit::engine
