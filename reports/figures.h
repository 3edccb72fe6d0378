#pragma once
// The paper's figures of a campaign, drawn with gnuplot (reports/gnuplot.h) from the database,
// each as NAME.png and NAME.svg:
//   phase_diagram  phi vs mu = tau/p for every state point with a done run, one colour per
//                  mu_s; open symbols arrest, filled flow, asterisks mixed (Fig. 2a)
//   timeseries     gdot(t) (log) and phi(t) of one arrested and one flowing run at the first
//                  mu_s, the ones nearest the flow-arrest bracket (Fig. 1b)
//   arrest_time    mean arrest time vs tau_a/p_a per mu_s (log)
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/store.h"

namespace flowarrest::reports {

// The campaign holds nothing to plot (no state points, no done runs); the message says so.
class ReportDataError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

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
// nothing to plot, GnuplotError when gnuplot is missing or fails.
FiguresSummary write_figures(const db::Store& store, std::int64_t campaign_id,
                             const std::filesystem::path& out_dir);

}  // namespace flowarrest::reports
