#pragma once
// JsonObjectReader: strict reading of one JSON object of a config file. It remembers the
// dotted path of each field for error messages (ConfigError names the file and the field) and
// refuses fields it was never asked about, so a typo never silently falls back to a default.
#include <algorithm>
#include <array>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>
#include <cmath>
#include <cstdint>
#include <limits>

#include "engine/run_config.h"

namespace flowarrest {

// The whole text of a config file; ConfigError naming it when it cannot be read.
inline std::string read_config_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "cannot open the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Parses config text; malformed JSON (or a number out of range, like 1e999) is a one-line
// ConfigError naming the file.
inline nlohmann::json parse_config_json(const std::string& text, const std::string& file) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    std::string message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    throw ConfigError(file, "", "malformed JSON: " + message);
  }
}

// Reads one JSON object, remembering the path of each field for error messages and refusing
// fields it was never asked about.
class JsonObjectReader {
 public:
  JsonObjectReader(const nlohmann::json& object, std::string file, std::string prefix)
      : object_(object), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (!object_.is_object()) fail("", "must be a JSON object");
  }

  double number(const std::string& key, double fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (!v->is_number()) fail(key, "must be a number");
    const double d = v->get<double>();
    if (!std::isfinite(d)) fail(key, "must be finite");
    return d;
  }
  long integer(const std::string& key, long fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (!v->is_number_integer()) fail(key, "must be an integer");
    return to_long(key, *v);
  }
  // A non-empty array of numbers; a single number is taken as a list of one.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (v->is_number()) {
      if (!std::isfinite(v->get<double>())) fail(key, "must hold only finite numbers");
      return {v->get<double>()};
    }
    if (!v->is_array() || v->empty()) fail(key, "must be a number or a non-empty array of numbers");
    std::vector<double> out;
    for (const auto& x : *v) {
      if (!x.is_number() || !std::isfinite(x.get<double>())) fail(key, "must hold only finite numbers");
      out.push_back(x.get<double>());
    }
    return out;
  }
  std::vector<long> integers(const std::string& key, const std::vector<long>& fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (v->is_number_integer()) return {to_long(key, *v)};
    if (!v->is_array() || v->empty()) fail(key, "must be an integer or a non-empty array of integers");
    std::vector<long> out;
    for (const auto& x : *v) {
      if (!x.is_number_integer()) fail(key, "must hold only integers");
      out.push_back(to_long(key, x));
    }
    return out;
  }
  bool boolean(const std::string& key, bool fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (!v->is_boolean()) fail(key, "must be true or false");
    return v->get<bool>();
  }
  std::string text(const std::string& key, const std::string& fallback) {
    const nlohmann::json* v = find(key);
    if (!v) return fallback;
    if (!v->is_string()) fail(key, "must be a string");
    return v->get<std::string>();
  }
  // One of a closed set of names, mapped to its value.
  template <class T>
  T choice(const std::string& key, const std::string& fallback,
           std::initializer_list<std::pair<const char*, T>> options) {
    return choice_among<T>(key, fallback, options);
  }
  // The same from a table of names whose first entry is the default.
  template <class T, std::size_t N>
  T choice(const std::string& key, const std::array<std::pair<const char*, T>, N>& options) {
    return choice_among<T>(key, options.front().first, options);
  }
  const nlohmann::json* object(const std::string& key) {
    const nlohmann::json* v = find(key);
    if (v && !v->is_object()) fail(key, "must be a JSON object");
    return v;
  }
  const nlohmann::json* array(const std::string& key) {
    const nlohmann::json* v = find(key);
    if (v && (!v->is_array() || v->empty())) fail(key, "must be a non-empty array");
    return v;
  }
  bool has(const std::string& key) const { return object_.contains(key); }
  std::string path(const std::string& key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  const std::string& file() const { return file_; }

  [[noreturn]] void fail(const std::string& key, const std::string& message) const {
    throw ConfigError(file_, key.empty() ? prefix_ : path(key), message);
  }
  void require(bool ok, const std::string& key, const std::string& message) const {
    if (!ok) fail(key, message);
  }
  // Call last: every field must have been read.
  void reject_unknown() const {
    for (const auto& [key, value] : object_.items()) {
      if (!seen_.count(key)) fail(key, "unknown field");
    }
  }
  void ignore(const std::string& key) { seen_.insert(key); }

 private:
  template <class T, class Options>
  T choice_among(const std::string& key, const std::string& fallback, const Options& options) {
    const std::string v = text(key, fallback);
    std::string names;
    for (const auto& [name, value] : options) {
      if (v == name) return value;
      names += (names.empty() ? "\"" : ", \"") + std::string(name) + "\"";
    }
    fail(key, "must be one of " + names + " (got \"" + v + "\")");
  }
  // JSON integers above LONG_MAX arrive as unsigned; converted, they would wrap negative.
  long to_long(const std::string& key, const nlohmann::json& v) const {
    if (v.is_number_unsigned() &&
        v.get<std::uint64_t>() > static_cast<std::uint64_t>(std::numeric_limits<long>::max())) {
      fail(key, "is too large");
    }
    return v.get<long>();
  }

  const nlohmann::json* find(const std::string& key) {
    seen_.insert(key);
    auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  const nlohmann::json& object_;
  std::string file_, prefix_;
  std::set<std::string> seen_;
};

}  // namespace flowarrest
