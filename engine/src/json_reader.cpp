#include "agglofit/engine/json_reader.h"

#include <cmath>
#include <sstream>

namespace agglofit::engine {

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
    throw ConfigError(path_ + ": expected a JSON object, got " + value_.dump());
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
  if (!v->is_number()) Fail(key, "got " + v->dump() + "; expected a number [" + unit + "] " + range.Describe());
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
  if (!v->is_number_integer()) Fail(key, "got " + v->dump() + "; expected " + expect);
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
  Fail(key, "got " + v->dump() + "; expected one of " + list);
}

JsonReader JsonReader::Object(const std::string& key, bool required) {
  const nlohmann::json* v = Raw(key);
  nlohmann::json* child = resolved_ ? &(*resolved_)[key] : nullptr;
  if (!v) {
    if (required) Fail(key, "missing; expected an object");
    return JsonReader(nlohmann::json::object(), PathOf(key), child);
  }
  if (!v->is_object()) Fail(key, "got " + v->dump() + "; expected an object");
  return JsonReader(*v, PathOf(key), child);
}

void JsonReader::Finish() const {
  if (!value_.is_object()) return;
  for (const auto& [key, v] : value_.items()) {
    if (read_.count(key)) continue;
    std::string known;
    for (const std::string& k : read_) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError(PathOf(key) + ": unknown key (value " + v.dump() + "); known keys here: " + known);
  }
}

}  // namespace agglofit::engine
