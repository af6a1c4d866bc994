#pragma once
// Reading a JSON configuration so that every mistake is found at load time and named: the JSON path,
// the value, the unit and what was expected. Keys that are read are remembered; Finish() rejects the
// rest, so a misspelt key is an error rather than a silently used default. With a `resolved` sink,
// every value the reader hands out (defaults included) is written there under the same key, so the
// parse itself produces the fully resolved configuration.
#include <nlohmann/json.hpp>

#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace agglofit::engine {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The deepest nesting of arrays and objects read. agglofit's documents are a few levels deep; a
// deeper one is refused while it is parsed, before anything recurses over it (a copy, a dump, an
// error message), which at tens of thousands of levels overflows the stack.
inline constexpr int kMaxJsonDepth = 64;
// Parses JSON, refusing nesting deeper than kMaxJsonDepth. Throws ConfigError "<where>: ..." naming
// what is wrong (invalid JSON with nlohmann's position, or the depth limit).
nlohmann::json ParseJson(std::istream& in, const std::string& where);
nlohmann::json ParseJson(const std::string& text, const std::string& where);
// The parser callback that enforces the limit (throws ConfigError "<where>: ..."), for callers that
// handle invalid JSON themselves.
nlohmann::json::parser_callback_t JsonDepthLimit(const std::string& where);

// What an error message quotes of a value: its JSON text (or the text), cut to about 200 characters
// with the full length said, so that a huge value does not make a huge message.
std::string Excerpt(const nlohmann::json& value);
std::string ExcerptText(const std::string& text);

// An admissible interval for a number; open or closed at each end.
struct Range {
  double lo = -1e300, hi = 1e300;
  bool lo_open = false, hi_open = false;
  std::string Describe() const;
  bool Contains(double v) const;
  static Range Positive() { return {0.0, 1e300, true, false}; }
  static Range NonNegative() { return {0.0, 1e300, false, false}; }
};

class JsonReader {
 public:
  JsonReader(const nlohmann::json& value, std::string path, nlohmann::json* resolved = nullptr);

  bool Has(const std::string& key) const;
  // A number in `unit`, inside `range`; `fallback` when absent (nullopt: the key is required).
  double Number(const std::string& key, const std::string& unit, const Range& range,
                std::optional<double> fallback);
  std::int64_t Integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::optional<std::int64_t> fallback);
  std::string Choice(const std::string& key, const std::vector<std::string>& options,
                     std::optional<std::string> fallback);
  // Writes a value into the resolved configuration (for keys read through Raw).
  void Record(const std::string& key, const nlohmann::json& value);
  // A sub-object (an empty one when absent and optional).
  JsonReader Object(const std::string& key, bool required = false);
  // The raw value, for keys whose type depends on their content (marks the key as read).
  const nlohmann::json* Raw(const std::string& key);

  std::string PathOf(const std::string& key) const { return path_ + "." + key; }
  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;
  // Throws on keys that were never read.
  void Finish() const;

 private:
  nlohmann::json value_;
  std::string path_;
  std::set<std::string> read_;
  nlohmann::json* resolved_ = nullptr;  // the resolved object at this reader's path, if wanted
};

}  // namespace agglofit::engine
