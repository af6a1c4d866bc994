// Reading a JSON file so that what is wrong with it is named: the file, the JSON path, a short
// quote of the offending text.
#include <set>
#include <vector>

#include "agglofit/engine/input_file.h"
#include "agglofit/engine/json_reader.h"
#include "agglofit/engine/model_config.h"

namespace agglofit::engine {

namespace {

// Follows the parser's events through the document, so that an error met while parsing can name
// the JSON path it was met at, and refuses a key given twice in one object (the parser would keep
// the last value silently, and which one the author meant is anyone's guess).
class JsonPathTracker {
 public:
  explicit JsonPathTracker(std::string file) : file_(std::move(file)) {}

  bool Follow(nlohmann::json::parse_event_t event, const nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start: Open(false); break;
      case Event::array_start: Open(true); break;
      case Event::key: {
        Level& top = levels_.back();
        top.key = parsed.get<std::string>();
        top.has_key = true;
        if (!top.keys.insert(top.key).second)
          throw ConfigError(file_ + ": " + Path() + ": duplicate key; each key may appear once in an object");
        break;
      }
      case Event::value: Completed(); break;
      case Event::object_end:
      case Event::array_end:
        levels_.pop_back();
        Completed();
        break;
    }
    return true;
  }

  // "$.a.b[2]": where the parser is.
  std::string Path() const {
    std::string p = "$";
    for (const Level& l : levels_) {
      if (l.is_array) p += "[" + std::to_string(l.index) + "]";
      else if (l.has_key) p += "." + QuoteForMessage(l.key);
    }
    return p;
  }

 private:
  struct Level {
    bool is_array = false;
    std::size_t index = 0;  // arrays: elements completed so far
    bool has_key = false;   // objects: the key of the value being read
    std::string key;
    std::set<std::string> keys;
  };

  void Open(bool is_array) {
    levels_.emplace_back();
    levels_.back().is_array = is_array;
  }

  void Completed() {
    if (!levels_.empty() && levels_.back().is_array) ++levels_.back().index;
  }

  std::string file_;
  std::vector<Level> levels_;
};

// The parser's message with the text it last read quoted shortly (it may be a whole long line).
std::string ShortParseMessage(const std::string& what) {
  const std::string mark = "last read: '";
  const std::size_t at = what.find(mark);
  if (at == std::string::npos) return QuoteForMessage(what, 2 * kQuoteLimit);
  const std::size_t from = at + mark.size();
  std::string_view read(what);
  read = read.substr(from);
  if (!read.empty() && read.back() == '\'') read.remove_suffix(1);
  return what.substr(0, from) + QuoteForMessage(read) + "'";
}

}  // namespace

nlohmann::json ReadJsonFile(const std::string& file) {
  std::ifstream in = OpenInputFile<ConfigError>(file);
  char head[4] = {};
  in.read(head, sizeof head);
  if (const std::string why = EncodingProblem(std::string_view(head, static_cast<std::size_t>(in.gcount())));
      !why.empty())
    throw ConfigError(file + ": " + why);
  in.clear();
  in.seekg(0);
  // A UTF-8 byte-order mark is skipped by the parser, as the curve reader skips it.
  JsonPathTracker tracker(file);
  const nlohmann::json::parser_callback_t depth_limit = JsonDepthLimit(file);  // no deep recursion later
  try {
    return nlohmann::json::parse(in, [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
      return depth_limit(depth, event, parsed) && tracker.Follow(event, parsed);
    });
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(file + ": not valid JSON at " + tracker.Path() + ": " + ShortParseMessage(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // The only range error of the parser: a number beyond the range of a double (1e999).
    throw ConfigError(file + ": " + tracker.Path() + ": " + ShortParseMessage(e.what()) +
                      "; expected a finite number (at most about 1.8e308 in magnitude)");
  }
}

}  // namespace agglofit::engine
