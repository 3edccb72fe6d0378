#pragma once
// The paper's figures of a campaign, drawn with gnuplot (reports/gnuplot.h) from the database,
// each as NAME.png and NAME.svg (kFigures lists them with their captions). A figure the data
// cannot draw (no flowing states, unbracketed critical values, a single mu_s for Fig. 5) is
// skipped with the reason; one drawn with part of its data missing says so in its title and
// in a note.
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/flow_scaling.h"

namespace flowarrest::reports {

// The campaign holds nothing to plot (no state points, no done runs); the message says so.
class ReportDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FigureInfo {
  const char* name;     // file stem
  const char* caption;  // one sentence, for the bundle's README
};
// phase_diagram, phase_collapse, flow_rheology, contact_structure, critical_values,
// timeseries, arrest_time, in drawing order.
extern const std::vector<FigureInfo> kFigures;

struct SkippedFigure {
  std::string name;
  std::string reason;
};

struct FiguresSummary {
  std::vector<std::filesystem::path> written;  // in figure order, PNG then SVG
  std::vector<SkippedFigure> skipped;          // figures the data cannot draw, with the reason
  std::vector<std::string> notes;              // figures drawn with part of their data missing
};

// Writes the figures into out_dir (created when missing). The store must be open read-only
// (the time series are read with Store::query). Throws ReportDataError when the campaign has
// nothing to plot, GnuplotError when gnuplot is missing or fails. The scaling laws' fits take
// mu_c and phi_c as fit_critical says.
FiguresSummary write_figures(const db::Store& store, std::int64_t campaign_id,
                             const std::filesystem::path& out_dir, const FitCritical& fit_critical = {});

// The campaign's name, for titles (its id when it has none).
std::string campaign_name(const db::Store& store, std::int64_t campaign_id);

}  // namespace flowarrest::reports
