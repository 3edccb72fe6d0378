#include "reports/figures.h"

#include <fmt/format.h>

#include "reports/flow_scaling.h"
#include "reports/internal/figure_builders.h"

namespace flowarrest::reports {

namespace fs = std::filesystem;

namespace {

using Builder = internal::Figure (*)(const internal::FigureInput&);

struct Entry {
  FigureInfo info;
  Builder build;
};

const Entry kEntries[] = {
    {{"phase_diagram",
     "Every steady state on phi-mu axes, one colour per mu_s: open circles arrested, filled circles flowing, "
     "asterisks mixed (some seeds arrested, some flowed); bars are standard errors (the paper's Fig. 2a)."}, internal::phase_diagram},
    {{"phase_collapse",
     "The same states shifted and normalised by their boundary's mu_c and phi_c (Fig. 2b)."}, internal::phase_collapse},
    {{"flow_rheology",
     "mu - mu_c (a) and phi_c - phi (b) against the inertial number I for the flowing states, with the fitted "
     "power laws I^alpha and I^beta (Fig. 3)."}, internal::flow_rheology},
    {{"contact_structure",
     "Coordination number Z (a) and fabric anisotropy per contact a^c/Z (b, log-log, with the flowing states' "
     "fit mu^xi and a slope-one guide through the arrested states) against mu; (c) and (d) normalised by the "
     "critical values (Fig. 4 and its insets)."}, internal::contact_structure},
    {{"critical_values",
     "Critical values mu_c, phi_c, Z_c and a^c_c against mu_s with their bracketing errors; phi_J and Z_J as "
     "crosses, the arrest-time fit of mu_c as open squares (Fig. 5)."}, internal::critical_values},
    {{"timeseries",
     "Shear rate and packing fraction against time for the arrested and the flowing run nearest the bracket "
     "at the smallest mu_s (Fig. 1b)."}, internal::timeseries},
    {{"arrest_time",
     "Mean arrest time against tau_a/p_a, with the fitted divergence A (mu_c - tau_a/p_a)^-beta and mu_c "
     "dashed."}, internal::arrest_time},
};

}  // namespace

const std::vector<FigureInfo> kFigures = [] {
  std::vector<FigureInfo> infos;
  for (const auto& e : kEntries) infos.push_back(e.info);
  return infos;
}();

std::string campaign_name(const db::Store& store, std::int64_t id) {
  for (const auto& name : store.campaign_names()) {
    if (store.find_campaign(name) == id) return name;
  }
  return std::to_string(id);
}

FiguresSummary write_figures(const db::Store& store, std::int64_t campaign_id, const fs::path& out_dir,
                             const FitCritical& fit_critical) {
  const std::string campaign = campaign_name(store, campaign_id);
  const auto all_points = store.state_points(campaign_id);
  if (all_points.empty()) {
    throw ReportDataError(fmt::format("campaign '{}' has no state points: nothing to plot", campaign));
  }
  internal::FigureInput in{.store = store, .campaign_id = campaign_id, .campaign = campaign, .points = {},
                           .records = {}, .critical = {}, .scalings = {}};
  in.points = measured_points(all_points);
  if (in.points.empty()) throw ReportDataError(fmt::format("campaign '{}' has no done runs: nothing to plot", campaign));
  in.records = store.critical_values(campaign_id);
  in.critical = build_critical_table(in.records);
  in.scalings = flow_scalings(in.points, in.critical, fit_critical);
  fs::create_directories(out_dir);

  FiguresSummary summary;
  for (const auto& [info, build] : kEntries) {
    internal::Figure figure = build(in);
    for (auto& note : figure.notes) summary.notes.push_back(std::move(note));
    if (!figure.plot) {
      summary.skipped.push_back({info.name, figure.why_not});
      continue;
    }
    for (auto& path : render(*figure.plot, out_dir, info.name)) summary.written.push_back(std::move(path));
  }
  return summary;
}

}  // namespace flowarrest::reports
