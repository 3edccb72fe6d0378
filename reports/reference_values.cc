#include "reports/reference_values.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace flowarrest::reports {

namespace {

using nlohmann::json;

constexpr const char* kQuantities[] = {"mu_c", "phi_c", "Z_c", "ac_c", "phi_J", "Z_J", "mu_c_fit",
                                       "alpha", "beta", "xi"};

// A plain decimal number, as a paper prints it: digits, at most one point, an optional sign.
bool is_decimal(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  bool digit = false, point = false;
  for (; i < s.size(); ++i) {
    if (std::isdigit(static_cast<unsigned char>(s[i]))) {
      digit = true;
    } else if (s[i] == '.' && !point) {
      point = true;
    } else {
      return false;
    }
  }
  return digit;
}

int decimals(const std::string& s) {
  const auto point = s.find('.');
  return point == std::string::npos ? 0 : static_cast<int>(s.size() - point - 1);
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

}  // namespace

ReferenceValue parse_stated(const std::string& stated) {
  static const std::string kPlusMinus[] = {"±", "+-", "+/-"};
  std::string value_text = trimmed(stated), error_text;
  for (const auto& pm : kPlusMinus) {
    if (const auto at = stated.find(pm); at != std::string::npos) {
      value_text = trimmed(stated.substr(0, at));
      error_text = trimmed(stated.substr(at + pm.size()));
      break;
    }
  }
  const bool has_error = !error_text.empty() || value_text != trimmed(stated);
  if (!is_decimal(value_text) || (has_error && !is_decimal(error_text))) {
    throw std::invalid_argument("must be \"V\" or \"V ± E\" with decimal numbers (got \"" + stated + "\")");
  }
  ReferenceValue r;
  r.stated = trimmed(stated);
  r.value = std::stod(value_text);
  if (has_error) {
    r.error = std::stod(error_text);
    if (!(r.error > 0)) throw std::invalid_argument("the error must be positive (got \"" + stated + "\")");
  } else {
    r.error = 0.5 * std::pow(10.0, -decimals(value_text));
    r.error_is_rounding = true;
  }
  return r;
}

ReferenceSet parse_reference_values(const std::string& text, const std::string& name) {
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object()) throw ReferenceError(name + ": not a JSON object");
  const auto fail = [&](const std::string& field, const std::string& why) {
    throw ReferenceError(fmt::format("{}: {}: {}", name, field, why));
  };
  ReferenceSet set;
  if (!doc.contains("source") || !doc["source"].is_string()) fail("source", "a string naming the source is required");
  set.source = doc["source"].get<std::string>();
  if (!doc.contains("values") || !doc["values"].is_array() || doc["values"].empty()) {
    fail("values", "a non-empty array is required");
  }
  for (std::size_t i = 0; i < doc["values"].size(); ++i) {
    const json& v = doc["values"][i];
    const std::string at = fmt::format("values[{}]", i);
    if (!v.is_object()) fail(at, "must be an object");
    for (const auto& [key, ignored] : v.items()) {
      if (key != "quantity" && key != "mu_s" && key != "stated") fail(at + "." + key, "unknown field");
    }
    if (!v.contains("quantity") || !v["quantity"].is_string()) fail(at + ".quantity", "a string is required");
    const std::string quantity = v["quantity"].get<std::string>();
    if (std::find(std::begin(kQuantities), std::end(kQuantities), quantity) == std::end(kQuantities)) {
      fail(at + ".quantity", "unknown quantity \"" + quantity +
                                 "\" (known: mu_c, phi_c, Z_c, ac_c, phi_J, Z_J, mu_c_fit, alpha, beta, xi)");
    }
    if (!v.contains("mu_s") || !v["mu_s"].is_number() || v["mu_s"].get<double>() < 0) {
      fail(at + ".mu_s", "a number >= 0 is required");
    }
    if (!v.contains("stated") || !v["stated"].is_string()) fail(at + ".stated", "a string such as \"0.34 ± 0.01\" is required");
    ReferenceValue r;
    try {
      r = parse_stated(v["stated"].get<std::string>());
    } catch (const std::invalid_argument& e) {
      fail(at + ".stated", e.what());
    }
    r.quantity = quantity;
    r.mu_s = v["mu_s"].get<double>();
    for (const auto& other : set.values) {
      if (other.quantity == r.quantity && other.mu_s == r.mu_s) fail(at, "a second value of " + quantity + " at this mu_s");
    }
    set.values.push_back(r);
  }
  return set;
}

ReferenceSet read_reference_values(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ReferenceError(path + ": cannot read the reference values");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_reference_values(text.str(), path);
}

}  // namespace flowarrest::reports
