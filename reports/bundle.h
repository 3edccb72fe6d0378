#pragma once
// The report bundle of a campaign: one directory a researcher opens to see the whole campaign.
//   README.md              the campaign's parameters, run counts, both tables and every figure
//                          with its caption (or why it was not drawn)
//   critical.md|csv|tex    the critical-value table (critical_table.h)
//   flow_scaling.md|csv    the flowing states' scaling laws (flow_scaling.h)
//   comparison.md|csv      with a reference: the values against published ones, a verdict each
//                          (reference_comparison.h)
//   figures/NAME.png|svg   the figures (figures.h)
//   index.html             README.md as one self-contained page, the figures inline (html_page.h)
// The bundle is built in a sibling staging directory and then swapped into place, so out_dir
// holds either the previous bundle or the whole new one, never a mixture. A marker file
// (.flowarrest-report) identifies a bundle: an existing out_dir that is neither a bundle nor
// empty is refused (ReportDataError) and left untouched.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/figures.h"
#include "reports/reference_values.h"

namespace flowarrest::reports {

struct BundleSummary {
  std::vector<std::filesystem::path> files;  // every file written, relative to the bundle
  FiguresSummary figures;                    // paths relative to the bundle
};

// database_label names the database in the README (as the user gave it). Throws
// ReportDataError when the campaign has nothing to report, GnuplotError when gnuplot is
// missing or fails, std::filesystem::filesystem_error when out_dir cannot be written. The scaling
// laws' fits take mu_c and phi_c as fit_critical says.
BundleSummary write_bundle(const db::Store& store, std::int64_t campaign_id, const std::string& database_label,
                           const std::filesystem::path& out_dir, const ReferenceSet* reference = nullptr,
                           const FitCritical& fit_critical = {});

}  // namespace flowarrest::reports
