#include "reports/estimates_table.h"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

#include "reports/critical_table.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

const std::vector<std::string> kEstimators = {"bracket", "outcome_model", "arrest_time"};

std::string parse_estimator(const std::string& name) {
  for (const auto& e : kEstimators) {
    if (e == name) return e;
  }
  throw std::invalid_argument("--estimate: must be bracket, outcome_model or arrest_time (got \"" + name + "\")");
}

namespace {

const std::vector<std::string> kQuantities = {"x_c", "mu_c", "phi_c", "Z_c", "ac_c"};

using Key = std::tuple<double, double, std::int64_t>;
using ByName = std::map<std::pair<std::string, std::string>, const db::CriticalValueRecord*>;  // (method, name)

Estimate estimate_of(const db::CriticalValueRecord& r) {
  Estimate e;
  e.present = true;
  e.value = r.value;
  e.error = r.value ? r.error : 0;
  e.low95 = r.low95, e.high95 = r.high95;
  e.bound = r.value ? "" : r.bound;
  return e;
}

// The bracket's x_c: the midpoint of the bracketing stress ratios, half their gap its error.
Estimate bracket_x_c(const ByName& records) {
  Estimate e;
  const auto low = records.find({"bracket", "bracket_low"}), high = records.find({"bracket", "bracket_high"});
  const bool have_low = low != records.end() && low->second->value, have_high = high != records.end() && high->second->value;
  if (!have_low && !have_high) return e;
  e.present = true;
  if (have_low && have_high) {
    const double a = *low->second->value, b = *high->second->value;
    e.value = (a + b) / 2, e.error = std::fabs(b - a) / 2, e.low95 = std::min(a, b), e.high95 = std::max(a, b);
  } else {
    e.bound = have_low ? fmt::format("> {:g}", *low->second->value) : fmt::format("< {:g}", *high->second->value);
  }
  return e;
}

std::string shown(const Estimate& e) {
  if (!e.present) return "-";
  if (!e.value) return e.bound.empty() ? "unbracketed" : e.bound;
  if (!std::isfinite(e.error)) return fmt::format("{:.4g}", *e.value);
  return with_error(*e.value, e.error);
}

std::string end(const std::optional<double>& v) {
  if (!v) return "?";
  if (std::isinf(*v)) return *v > 0 ? "+inf" : "-inf";
  return fmt::format("{:.4g}", *v);
}

std::string interval(const Estimate& e) {
  if (!e.present || !e.value || !e.low95 || !e.high95) return "";
  return fmt::format("[{}, {}]", end(e.low95), end(e.high95));
}


}  // namespace

std::string estimate_text(const Estimate& e) { return shown(e); }
std::string interval_text(const Estimate& e) { return interval(e); }

EstimatesTable build_estimates_table(const std::vector<db::CriticalValueRecord>& records) {
  std::map<Key, ByName> by_boundary;
  for (const auto& r : records) by_boundary[{r.mu_s, r.pressure, r.n}][{r.method, r.name}] = &r;
  EstimatesTable table;
  for (const auto& [key, named] : by_boundary) {
    for (const auto& quantity : kQuantities) {
      EstimatesRow row;
      std::tie(row.mu_s, row.pressure, row.n) = key;
      row.quantity = quantity;
      for (const auto& method : kEstimators) {
        const auto it = named.find({method, quantity});
        if (method == "bracket" && quantity == "x_c") row.estimates.push_back(bracket_x_c(named));
        else row.estimates.push_back(it == named.end() ? Estimate{} : estimate_of(*it->second));
      }
      table.rows.push_back(std::move(row));
    }
    for (const char* method : {"outcome_model", "arrest_time"}) {
      const auto it = named.find({method, "x_c"});
      if (it == named.end() || it->second->note.empty()) continue;
      table.notes.push_back(fmt::format("mu_s = {:g}, p_a = {:g}, N = {}, {}: {}", std::get<0>(key), std::get<1>(key),
                                        std::get<2>(key), method, it->second->note));
    }
  }
  return table;
}

std::string render_estimates_markdown(const EstimatesTable& table) {
  std::string out =
      "| mu_s | p_a | N | quantity | bracket | outcome model | 95% | arrest-time model | 95% |\n"
      "|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : table.rows) {
    const auto& e = row.estimates;
    out += fmt::format("| {:g} | {:g} | {} | {} | {} | {} | {} | {} | {} |\n", row.mu_s, row.pressure, row.n, row.quantity,
                       markdown_escape(shown(e[0])), markdown_escape(shown(e[1])), interval(e[1]),
                       markdown_escape(shown(e[2])), interval(e[2]));
  }
  if (!table.notes.empty()) {
    out += "\n";
    for (const auto& note : table.notes) out += "- " + markdown_escape(note) + "\n";
  }
  return out;
}

std::string render_estimates_csv(const EstimatesTable& table) {
  std::string out = "mu_s,p_a,N,quantity";
  for (const auto& method : kEstimators) {
    out += fmt::format(",{0},{0}_err,{0}_low95,{0}_high95,{0}_bound", method);
  }
  out += "\n";
  for (const auto& row : table.rows) {
    out += fmt::format("{},{},{},{}", full_precision(row.mu_s), full_precision(row.pressure), row.n, row.quantity);
    for (const auto& e : row.estimates) {
      out += fmt::format(",{},{},{},{},{}", full_precision_or_empty(e.value), e.value ? full_precision(e.error) : std::string(),
                         full_precision_or_empty(e.low95), full_precision_or_empty(e.high95), csv_field(e.bound));
    }
    out += "\n";
  }
  return out;
}

}  // namespace flowarrest::reports
