#include "analysis/boundary_models.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include "analysis/arrest_time_model.h"
#include "analysis/critical_point.h"
#include "analysis/outcome_model.h"

namespace flowarrest::analysis {
namespace {

using Records = std::vector<db::CriticalValueRecord>;

constexpr const char* kArrestTimeSettings =
    R"json({"model":"log t = log A - beta log(x_c - x) + N(0, sigma^2)","censored":"flows and undecided at their t_max","intervals":"profile likelihood, F(1, n - 3) drop"})json";

std::size_t measured_index(const std::string& name) {
  const auto& names = db::kMeasuredNames;
  return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
}

double measured_mean(const db::BoundaryRunRecord& r, std::size_t index) {
  return index < r.measured.size() ? r.measured[index].mean : kNaN;
}

bool counts_as_arrest(const db::BoundaryRunRecord& r, UndecidedAs undecided) {
  return r.outcome == "arrest" || (r.outcome == "undecided" && undecided == UndecidedAs::kArrest);
}

std::vector<BinaryOutcome> binary_outcomes(const std::vector<const db::BoundaryRunRecord*>& runs, UndecidedAs undecided) {
  std::vector<BinaryOutcome> out;
  for (const auto* r : runs) out.push_back({r->at.stress_ratio, counts_as_arrest(*r, undecided)});
  return out;
}

// Arrested runs with their arrest time; the rest censored at the time they ran to.
std::vector<TimedOutcome> timed_outcomes(const std::vector<const db::BoundaryRunRecord*>& runs) {
  std::vector<TimedOutcome> out;
  for (const auto* r : runs) {
    if (r->outcome == "arrest" && r->t_arrest_tc && *r->t_arrest_tc > 0) {
      out.push_back({r->at.stress_ratio, true, *r->t_arrest_tc});
    } else if (r->outcome != "arrest" && r->duration_tc > 0) {
      out.push_back({r->at.stress_ratio, false, r->duration_tc});
    }
  }
  return out;
}

std::vector<RunObservables> observables(const std::vector<const db::BoundaryRunRecord*>& runs, UndecidedAs undecided) {
  static const std::size_t mu = measured_index("mu"), phi = measured_index("phi"), z = measured_index("Z"),
                           ac = measured_index("ac");
  std::vector<RunObservables> out;
  for (const auto* r : runs) {
    RunObservables o;
    o.x = r->at.stress_ratio;
    o.arrested = counts_as_arrest(*r, undecided);
    o.mu = measured_mean(*r, mu), o.phi = measured_mean(*r, phi), o.Z = measured_mean(*r, z), o.ac = measured_mean(*r, ac);
    out.push_back(o);
  }
  return out;
}

// Builds the records of one boundary and one method.
class RecordBuilder {
 public:
  RecordBuilder(const db::RunCoordinates& at, std::string method, std::string settings, std::string note)
      : at_(at), method_(std::move(method)), settings_(std::move(settings)), note_(std::move(note)) {}

  void add(const std::string& name, double value, const Interval& i68, const Interval& i95) {
    db::CriticalValueRecord r = base(name);
    r.value = value;
    r.error = i68.bounded() ? i68.half_width() : std::numeric_limits<double>::infinity();
    r.low68 = i68.low, r.high68 = i68.high, r.low95 = i95.low, r.high95 = i95.high;
    records_.push_back(std::move(r));
  }
  void add_value(const std::string& name, double value) {
    db::CriticalValueRecord r = base(name);
    r.value = value;
    records_.push_back(std::move(r));
  }
  void add_bound(const std::string& name, const std::string& why) {
    db::CriticalValueRecord r = base(name);
    r.bound = why;
    records_.push_back(std::move(r));
  }
  void add(const std::string& name, const std::optional<MappedValue>& v, const std::string& why_not) {
    if (v) add(name, v->value, v->interval68, v->interval95);
    else add_bound(name, why_not);
  }
  Records take() { return std::move(records_); }

 private:
  db::CriticalValueRecord base(const std::string& name) const {
    db::CriticalValueRecord r;
    r.mu_s = at_.mu_s, r.pressure = at_.pressure, r.n = at_.n;
    r.name = name, r.method = method_, r.note = note_, r.settings = settings_;
    return r;
  }
  db::RunCoordinates at_;
  std::string method_, settings_, note_;
  Records records_;
};

std::string why_not(const ThresholdEstimate& e) {
  switch (e.fit) {
    case ThresholdFit::kOneSided: return e.bound;
    case ThresholdFit::kNoTrend: return "no trend: arrests do not lie below flows";
    case ThresholdFit::kTooFewRuns: return "too few stress ratios";
    default: return "";
  }
}

std::string undecided_note(const std::vector<const db::BoundaryRunRecord*>& runs, const ThresholdEstimate& e,
                           UndecidedAs undecided) {
  const auto count = std::count_if(runs.begin(), runs.end(), [](const auto* r) { return r->outcome == "undecided"; });
  if (count == 0) return "no undecided run";
  const UndecidedAs other = undecided == UndecidedAs::kFlow ? UndecidedAs::kArrest : UndecidedAs::kFlow;
  const ThresholdEstimate alternative = fit_outcome_model(binary_outcomes(runs, other));
  const char* as = undecided == UndecidedAs::kFlow ? "flows" : "arrests";
  const char* other_as = undecided == UndecidedAs::kFlow ? "arrests" : "flows";
  if (!e.has_value() || !alternative.has_value()) {
    return fmt::format("{} undecided counted as {} (as {}: {})", count, as, other_as, to_string(alternative.fit));
  }
  return fmt::format("{} undecided counted as {} (as {}: x_c {:+.3g})", count, as, other_as, alternative.x_c - e.x_c);
}

Records outcome_model_records(const std::vector<const db::BoundaryRunRecord*>& runs, UndecidedAs undecided) {
  const ThresholdEstimate e = fit_outcome_model(binary_outcomes(runs, undecided));
  const std::string settings = fmt::format(
      R"({{"model":"probit","penalty":"firth","intervals":"profile likelihood","undecided":"{}"}})",
      undecided == UndecidedAs::kFlow ? "flow" : "arrest");
  RecordBuilder out(runs.front()->at, "outcome_model", settings,
                    fmt::format("{} runs, {}; {}", runs.size(), to_string(e.fit), undecided_note(runs, e, undecided)));
  if (!e.has_value()) {
    for (const char* name : {"x_c", "width", "mu_c", "phi_c", "Z_c", "ac_c"}) out.add_bound(name, why_not(e));
    return out.take();
  }
  out.add("x_c", e.x_c, e.interval68, e.interval95);
  if (e.fit == ThresholdFit::kEstimated) out.add_value("width", e.width);
  else out.add_bound("width", "separated: no arrest above a flow, no finite width");
  const std::vector<RunObservables> obs = observables(runs, undecided);
  out.add("mu_c", internal_stress_ratio_at(obs, e.x_c, e.interval68, e.interval95), "mu measured at one stress ratio");
  out.add("phi_c", boundary_value_at(obs, e.x_c, Observable::kPhi), "no run on one side");
  out.add("Z_c", boundary_value_at(obs, e.x_c, Observable::kZ), "no run on one side");
  out.add("ac_c", boundary_value_at(obs, e.x_c, Observable::kAc), "no run on one side");
  return out.take();
}

Records arrest_time_records(const std::vector<const db::BoundaryRunRecord*>& runs, UndecidedAs undecided) {
  const std::vector<TimedOutcome> timed = timed_outcomes(runs);
  const DivergenceEstimate d = fit_arrest_time_model(timed);
  RecordBuilder out(runs.front()->at, "arrest_time",
                    kArrestTimeSettings,
                    fmt::format("{} runs: {} arrested, {} censored below x_c", timed.size(), d.arrests, d.censored));
  if (!d.has_value()) {
    const std::string why = d.fit == DivergenceFit::kNoDivergence ? "no divergence: arrest times do not grow towards the flows"
                                                                  : "fewer than five arrests at three stress ratios";
    for (const char* name : {"x_c", "mu_c", "beta", "sigma", "log_A"}) out.add_bound(name, why);
    return out.take();
  }
  out.add("x_c", d.x_c, d.interval68, d.interval95);
  out.add("mu_c", internal_stress_ratio_at(observables(runs, undecided), d.x_c, d.interval68, d.interval95),
          "mu measured at one stress ratio");
  out.add_value("beta", d.beta);
  out.add_value("sigma", d.sigma);
  out.add_value("log_A", d.log_A);
  return out.take();
}

}  // namespace

std::vector<db::CriticalValueRecord> estimate_with_models(const std::vector<db::BoundaryRunRecord>& runs,
                                                          UndecidedAs undecided) {
  std::map<db::Boundary, std::vector<const db::BoundaryRunRecord*>> boundaries;
  for (const auto& r : runs) boundaries[{r.at.mu_s, r.at.pressure, r.at.n}].push_back(&r);
  Records out;
  for (const auto& [boundary, group] : boundaries) {
    for (Records part : {outcome_model_records(group, undecided), arrest_time_records(group, undecided)}) {
      out.insert(out.end(), std::make_move_iterator(part.begin()), std::make_move_iterator(part.end()));
    }
  }
  return out;
}

}  // namespace flowarrest::analysis
