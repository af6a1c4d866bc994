#include "agglofit/engine/json_reader.h"

#include <cmath>
#include <sstream>
#include <utility>

namespace agglofit::engine {

namespace {

constexpr std::size_t kExcerptChars = 200;

}  // namespace

// Throws once an array or object opens kMaxJsonDepth containers deep (nlohmann's parser itself is
// iterative; the callback sees the depth before the container is opened).
nlohmann::json::parser_callback_t JsonDepthLimit(const std::string& where) {
  return [where](int depth, nlohmann::json::parse_event_t event, nlohmann::json&) {
    if ((event == nlohmann::json::parse_event_t::object_start || event == nlohmann::json::parse_event_t::array_start) &&
        depth >= kMaxJsonDepth)
      throw ConfigError(where + ": arrays and objects nested deeper than " + std::to_string(kMaxJsonDepth) +
                        " levels; expected a document at most " + std::to_string(kMaxJsonDepth) + " levels deep");
    return true;
  };
}

namespace {

template <class Input>
nlohmann::json ParseWithLimit(Input&& in, const std::string& where) {
  try {
    return nlohmann::json::parse(std::forward<Input>(in), JsonDepthLimit(where));
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(where + ": not valid JSON: " + ExcerptText(e.what()));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond the double range (406), e.g. 1e400.
    throw ConfigError(where + ": not a readable JSON document: " + ExcerptText(e.what()));
  }
}

}  // namespace

nlohmann::json ParseJson(std::istream& in, const std::string& where) { return ParseWithLimit(in, where); }
nlohmann::json ParseJson(const std::string& text, const std::string& where) { return ParseWithLimit(text, where); }

std::string ExcerptText(const std::string& text) {
  if (text.size() <= kExcerptChars) return text;
  return text.substr(0, kExcerptChars) + "... (" + std::to_string(text.size()) + " characters in all)";
}

std::string Excerpt(const nlohmann::json& value) {
  // Long strings are cut before the dump, so a 50 MB string is not copied whole to quote 200 characters.
  if (value.is_string() && value.get_ref<const std::string&>().size() > kExcerptChars) {
    const std::string& s = value.get_ref<const std::string&>();
    return nlohmann::json(s.substr(0, kExcerptChars)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
           "... (a string of " + std::to_string(s.size()) + " characters)";
  }
  return ExcerptText(value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

std::string Range::Describe() const {
  std::ostringstream s;
  const bool has_lo = lo > -1e299, has_hi = hi < 1e299;
  if (has_lo && has_hi) s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  else if (has_lo) s << (lo_open ? "> " : ">= ") << lo;
  else if (has_hi) s << (hi_open ? "< " : "<= ") << hi;
  else s << "a finite number";
  return s.str();
}

bool Range::Contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_open ? !(v > lo) : !(v >= lo)) return false;
  if (hi_open ? !(v < hi) : !(v <= hi)) return false;
  return true;
}

JsonReader::JsonReader(const nlohmann::json& value, std::string path, nlohmann::json* resolved)
    : value_(value), path_(std::move(path)), resolved_(resolved) {
  if (!value_.is_object() && !value_.is_null())
    throw ConfigError(path_ + ": expected a JSON object, got " + Excerpt(value_));
  if (resolved_ && !resolved_->is_object()) *resolved_ = nlohmann::json::object();
}

void JsonReader::Record(const std::string& key, const nlohmann::json& value) {
  if (resolved_) (*resolved_)[key] = value;
}

bool JsonReader::Has(const std::string& key) const { return value_.is_object() && value_.contains(key); }

void JsonReader::Fail(const std::string& key, const std::string& what) const {
  throw ConfigError(PathOf(key) + ": " + what);
}

const nlohmann::json* JsonReader::Raw(const std::string& key) {
  read_.insert(key);
  if (!Has(key)) return nullptr;
  const nlohmann::json* v = &value_.at(key);
  if (!v->is_object()) Record(key, *v);
  return v;
}

double JsonReader::Number(const std::string& key, const std::string& unit, const Range& range,
                          std::optional<double> fallback) {
  const nlohmann::json* v = Raw(key);
  if (!v) {
    if (!fallback) Fail(key, "missing; expected a number [" + unit + "] " + range.Describe());
    Record(key, *fallback);
    return *fallback;
  }
  if (!v->is_number()) Fail(key, "got " + Excerpt(*v) + "; expected a number [" + unit + "] " + range.Describe());
  const double x = v->get<double>();
  if (!range.Contains(x)) {
    std::ostringstream s;
    s << "got " << x << " " << unit << "; expected " << range.Describe() << " " << unit;
    Fail(key, s.str());
  }
  return x;
}

std::int64_t JsonReader::Integer(const std::string& key, std::int64_t lo, std::int64_t hi,
                                 std::optional<std::int64_t> fallback) {
  const nlohmann::json* v = Raw(key);
  const std::string expect = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!v) {
    if (!fallback) Fail(key, "missing; expected " + expect);
    Record(key, *fallback);
    return *fallback;
  }
  if (!v->is_number_integer()) Fail(key, "got " + Excerpt(*v) + "; expected " + expect);
  const auto x = v->get<std::int64_t>();
  if (x < lo || x > hi) Fail(key, "got " + std::to_string(x) + "; expected " + expect);
  return x;
}

std::string JsonReader::Choice(const std::string& key, const std::vector<std::string>& options,
                               std::optional<std::string> fallback) {
  std::string list;
  for (const std::string& o : options) list += (list.empty() ? "" : ", ") + ("\"" + o + "\"");
  const nlohmann::json* v = Raw(key);
  if (!v) {
    if (!fallback) Fail(key, "missing; expected one of " + list);
    Record(key, *fallback);
    return *fallback;
  }
  if (v->is_string())
    for (const std::string& o : options)
      if (v->get<std::string>() == o) return o;
  Fail(key, "got " + Excerpt(*v) + "; expected one of " + list);
}

JsonReader JsonReader::Object(const std::string& key, bool required) {
  const nlohmann::json* v = Raw(key);
  nlohmann::json* child = resolved_ ? &(*resolved_)[key] : nullptr;
  if (!v) {
    if (required) Fail(key, "missing; expected an object");
    return JsonReader(nlohmann::json::object(), PathOf(key), child);
  }
  if (!v->is_object()) Fail(key, "got " + Excerpt(*v) + "; expected an object");
  return JsonReader(*v, PathOf(key), child);
}

void JsonReader::Finish() const {
  if (!value_.is_object()) return;
  for (const auto& [key, v] : value_.items()) {
    if (read_.count(key)) continue;
    std::string known;
    for (const std::string& k : read_) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(ExcerptText(PathOf(key)) + ": unknown key (value " + Excerpt(v) + "); known keys here: " + known);
  }
}

}  // namespace agglofit::engine
