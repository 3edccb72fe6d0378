#pragma once
// A campaign's critical values and flowing-state exponents held against published ones
// (reference_values.h), with a verdict per value.
//
// Verdict: the two agree when their error bars overlap, |measured - reference| <= measured
// error + reference error; the ratio |difference| / (sum of the errors) is shown, so that 0.4
// and 0.98 are not read alike. A reference printed without an error counts its rounding (half
// its last digit). A value the campaign did not bracket (or fit), or a mu_s it does not hold,
// is "not measured", with the reason: never a verdict on a bound.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "reports/critical_table.h"
#include "reports/flow_scaling.h"
#include "reports/reference_values.h"

namespace flowarrest::reports {

enum class Verdict { kAgrees, kDiffers, kNotMeasured };
std::string to_string(Verdict v);  // "agrees", "differs", "not measured"

struct Comparison {
  ReferenceValue reference;
  // The campaign's boundary the value comes from; empty when it holds none at this mu_s.
  std::optional<double> pressure;
  std::optional<std::int64_t> n;
  std::optional<double> measured, measured_error;
  std::string measured_display;  // as the critical or scaling table shows it
  std::string why_not_measured;  // when not measured: the bound or the reason
  Verdict verdict = Verdict::kNotMeasured;
  double gap_in_error_bars = 0;  // |difference| / (measured error + reference error)
};

// One comparison per reference value and boundary of that mu_s (several when the campaign
// holds several p_a or N), in the reference's order.
std::vector<Comparison> compare_with_reference(const ReferenceSet& reference, const CriticalTable& critical,
                                               const std::vector<FlowScaling>& scalings);

// Markdown: the source, the table, then "K of M measured values agree".
std::string render_comparison_markdown(const ReferenceSet& reference, const std::vector<Comparison>& rows);
// quantity,mu_s,p_a,N,reference,reference_error,reference_error_is_rounding,measured,measured_error,
// difference,gap_in_error_bars,verdict (measured fields empty when not measured).
std::string render_comparison_csv(const std::vector<Comparison>& rows);

}  // namespace flowarrest::reports
