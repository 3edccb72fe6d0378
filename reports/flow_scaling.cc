#include "reports/flow_scaling.h"

#include <cmath>
#include <fmt/format.h>

#include "reports/internal/measured.h"
#include "reports/table_text.h"

namespace flowarrest::reports {

using internal::measured;
constexpr auto full = full_precision;

const std::vector<ScalingLaw> kScalingLaws = {
    {"alpha", "mu - mu_c ~ I^alpha", &FlowScaling::alpha},
    {"beta", "phi_c - phi ~ I^beta", &FlowScaling::beta},
    {"xi", "a^c/Z ~ mu^xi", &FlowScaling::xi},
};

namespace {

std::optional<double> bracketed(const CriticalRow& row, const std::string& name) {
  const CriticalCell& c = cell(row, name);
  return c.value;
}

void fit(ScalingSeries& series, const std::string& missing) {
  if (!missing.empty()) {
    series.fit = {.fit = std::nullopt, .why_not = missing};
    return;
  }
  series.fit = analysis::fit_power_law(series.x, series.y);
}

FlowScaling scaling_of(const CriticalRow& row, const std::vector<db::StatePoint>& points, const FitCritical& from) {
  FlowScaling s;
  s.mu_s = row.mu_s;
  s.pressure = row.pressure;
  s.n = row.n;
  const CriticalRow* other = from.table ? find_row(*from.table, row.mu_s, row.pressure, row.n) : nullptr;
  if (other) s.critical_from = from.campaign;
  const CriticalRow& critical = other ? *other : row;
  const auto mu_c = bracketed(critical, "mu_c"), phi_c = bracketed(critical, "phi_c");
  for (const auto& sp : points) {
    if (sp.at.mu_s != row.mu_s || sp.at.pressure != row.pressure || sp.at.n != row.n || sp.outcome != "flow") continue;
    ++s.flowing_points;
    const auto I = measured(sp.measured, "I"), mu = measured(sp.measured, "mu"), phi = measured(sp.measured, "phi");
    const auto ac = measured(sp.measured, "ac"), z = measured(sp.measured, "Z");
    if (I && mu && mu_c) {
      s.alpha.x.push_back(I->mean);
      s.alpha.y.push_back(mu->mean - *mu_c);
      s.alpha.y_error.push_back(mu->error);
    }
    if (I && phi && phi_c) {
      s.beta.x.push_back(I->mean);
      s.beta.y.push_back(*phi_c - phi->mean);
      s.beta.y_error.push_back(phi->error);
    }
    if (mu && ac && z && z->mean > 0) {
      s.xi.x.push_back(mu->mean);
      s.xi.y.push_back(ac->mean / z->mean);
      s.xi.y_error.push_back(std::hypot(ac->error / z->mean, ac->mean * z->error / (z->mean * z->mean)));
    }
  }
  const std::string none = s.flowing_points == 0 ? "no flowing state points" : "";
  fit(s.alpha, !none.empty() ? none : mu_c ? "" : "mu_c not bracketed");
  fit(s.beta, !none.empty() ? none : phi_c ? "" : "phi_c not bracketed");
  fit(s.xi, none);
  return s;
}

}  // namespace

std::vector<db::StatePoint> measured_points(const std::vector<db::StatePoint>& points) {
  std::vector<db::StatePoint> done;
  for (const auto& sp : points) {
    if (sp.done > 0) done.push_back(sp);
  }
  return done;
}

std::vector<FlowScaling> flow_scalings(const std::vector<db::StatePoint>& points, const CriticalTable& critical,
                                       const FitCritical& fit_critical) {
  std::vector<FlowScaling> out;
  for (const auto& row : critical.rows) out.push_back(scaling_of(row, points, fit_critical));
  return out;
}

std::string display(const analysis::PowerLawFit& fit) {
  if (!fit.fit) return "not fitted: " + fit.why_not;
  const auto& f = *fit.fit;
  const std::string value = f.exponent_error > 0 ? with_error(f.exponent, f.exponent_error)
                                                 : fmt::format("{:.3g} (no error estimate)", f.exponent);
  return fmt::format("{} ({} points)", value, f.points);
}

std::string render_flow_scaling_markdown(const std::vector<FlowScaling>& scalings) {
  std::string out = "| mu_s | p_a | N | flowing points |";
  for (const auto& law : kScalingLaws) out += fmt::format(" {}: {} |", law.name, law.law);
  out += " mu_c, phi_c from |\n|---:|---:|---:|---:|";
  for (std::size_t k = 0; k < kScalingLaws.size(); ++k) out += "---|";
  out += "---|\n";
  for (const auto& s : scalings) {
    out += fmt::format("| {:g} | {:g} | {} | {} |", s.mu_s, s.pressure, s.n, s.flowing_points);
    for (const auto& law : kScalingLaws) out += fmt::format(" {} |", markdown_escape(display((s.*law.series).fit)));
    out += fmt::format(" {} |\n", s.critical_from.empty() ? "this campaign"
                                                           : "campaign " + markdown_escape(s.critical_from));
  }
  return out;
}

std::string render_flow_scaling_csv(const std::vector<FlowScaling>& scalings) {
  std::string out = "mu_s,p_a,N,flowing_points";
  for (const auto& law : kScalingLaws) {
    for (const char* suffix : {"", "_err", "_amplitude", "_points", "_why_not"}) out += fmt::format(",{}{}", law.name, suffix);
  }
  out += ",critical_from\n";
  for (const auto& s : scalings) {
    out += fmt::format("{},{},{},{}", full(s.mu_s), full(s.pressure), s.n, s.flowing_points);
    for (const auto& law : kScalingLaws) {
      const auto& fit = (s.*law.series).fit;
      if (fit.fit) {
        out += fmt::format(",{},{},{},{},", full(fit.fit->exponent), full(fit.fit->exponent_error),
                           full(fit.fit->amplitude), fit.fit->points);
      } else {
        out += ",,,,," + csv_field(fit.why_not);
      }
    }
    out += "," + csv_field(s.critical_from) + "\n";
  }
  return out;
}

}  // namespace flowarrest::reports
