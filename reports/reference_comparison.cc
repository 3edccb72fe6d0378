#include "reports/reference_comparison.h"

#include <cmath>
#include <fmt/format.h>

#include "reports/table_text.h"

namespace flowarrest::reports {

namespace {

bool same_friction(double a, double b) { return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b)); }

const ScalingLaw* scaling_law(const std::string& name) {
  for (const auto& law : kScalingLaws) {
    if (name == law.name) return &law;
  }
  return nullptr;
}

// The measured value of one quantity at one boundary: from the critical table, or from the
// flowing-state fits for a scaling exponent.
void measure(Comparison& c, const CriticalRow& row, const std::vector<FlowScaling>& scalings) {
  if (const ScalingLaw* law = scaling_law(c.reference.quantity)) {
    for (const auto& s : scalings) {
      if (s.mu_s != row.mu_s || s.pressure != row.pressure || s.n != row.n) continue;
      const analysis::PowerLawFit& fit = (s.*law->series).fit;
      c.measured_display = display(fit);
      c.why_not_measured = fit.fit ? "fitted on 2 points, without an error to judge by" : fit.why_not;
      // Two points give an exponent without an error estimate: nothing to judge against.
      if (fit.fit && fit.fit->points >= 3) {
        c.measured = fit.fit->exponent;
        c.measured_error = fit.fit->exponent_error;
      }
    }
    if (c.measured_display.empty()) c.measured_display = c.why_not_measured = "not fitted";
    return;
  }
  const CriticalCell& value = cell(row, c.reference.quantity);
  c.measured_display = c.why_not_measured = display(value);
  if (value.value) {
    c.measured = *value.value;
    c.measured_error = value.error;
  }
}

void judge(Comparison& c) {
  if (!c.measured) return;
  const double bars = *c.measured_error + c.reference.error;
  const double gap = std::abs(*c.measured - c.reference.value);
  c.gap_in_error_bars = bars > 0 ? gap / bars : (gap == 0 ? 0 : INFINITY);
  // Printed decimals are not exact doubles: bars that touch on paper must touch here too.
  constexpr double kRoundOff = 1e-9;
  c.verdict = gap <= bars * (1 + kRoundOff) ? Verdict::kAgrees : Verdict::kDiffers;
}

std::string reference_display(const ReferenceValue& r) {
  return r.error_is_rounding ? fmt::format("{} (± {:g}, its rounding)", r.stated, r.error) : r.stated;
}

std::string verdict_display(const Comparison& c) {
  if (c.verdict == Verdict::kNotMeasured) {
    return c.pressure ? "not measured: " + c.why_not_measured : "not measured: no boundary at this mu_s";
  }
  return fmt::format("{} ({:.2f} of the error bars)", to_string(c.verdict), c.gap_in_error_bars);
}

}  // namespace

std::string to_string(Verdict v) {
  switch (v) {
    case Verdict::kAgrees: return "agrees";
    case Verdict::kDiffers: return "differs";
    case Verdict::kNotMeasured: break;
  }
  return "not measured";
}

std::vector<Comparison> compare_with_reference(const ReferenceSet& reference, const CriticalTable& critical,
                                               const std::vector<FlowScaling>& scalings) {
  std::vector<Comparison> out;
  for (const auto& r : reference.values) {
    bool found = false;
    for (const auto& row : critical.rows) {
      if (!same_friction(row.mu_s, r.mu_s)) continue;
      Comparison c;
      c.reference = r;
      c.pressure = row.pressure;
      c.n = row.n;
      measure(c, row, scalings);
      judge(c);
      out.push_back(c);
      found = true;
    }
    if (!found) {
      Comparison missing;
      missing.reference = r;
      out.push_back(missing);
    }
  }
  return out;
}

std::string render_comparison_markdown(const ReferenceSet& reference, const std::vector<Comparison>& rows) {
  std::string s = "Reference: " + markdown_escape(reference.source) + ".\n\n";
  s += "| quantity | mu_s | p_a | N | reference | flowarrest | verdict |\n|---|---|---|---|---|---|---|\n";
  int measured = 0, agree = 0;
  for (const auto& c : rows) {
    s += fmt::format("| {} | {:g} | {} | {} | {} | {} | {} |\n", c.reference.quantity, c.reference.mu_s,
                     c.pressure ? fmt::format("{:g}", *c.pressure) : "-", c.n ? std::to_string(*c.n) : "-",
                     markdown_escape(reference_display(c.reference)), markdown_escape(c.measured_display),
                     markdown_escape(verdict_display(c)));
    measured += c.verdict != Verdict::kNotMeasured;
    agree += c.verdict == Verdict::kAgrees;
  }
  s += fmt::format("\n{} of {} measured values agree within the error bars ({} of the {} compared not measured). "
                   "Two values agree when their error bars overlap: |difference| <= the sum of the two errors.\n",
                   agree, measured, rows.size() - measured, rows.size());
  return s;
}

std::string render_comparison_csv(const std::vector<Comparison>& rows) {
  std::string s =
      "quantity,mu_s,p_a,N,reference,reference_error,reference_error_is_rounding,measured,measured_error,"
      "difference,gap_in_error_bars,verdict\n";
  for (const auto& c : rows) {
    const auto& r = c.reference;
    s += fmt::format("{},{},{},{},{},{},{},", csv_field(r.quantity), full_precision(r.mu_s),
                     c.pressure ? full_precision(*c.pressure) : "", c.n ? std::to_string(*c.n) : "",
                     full_precision(r.value), full_precision(r.error), r.error_is_rounding ? "true" : "false");
    if (c.measured) {
      s += fmt::format("{},{},{},{},", full_precision(*c.measured), full_precision(*c.measured_error),
                       full_precision(*c.measured - r.value), full_precision(c.gap_in_error_bars));
    } else {
      s += ",,,,";
    }
    s += csv_field(to_string(c.verdict)) + "\n";
  }
  return s;
}

}  // namespace flowarrest::reports
