#pragma once
// The transient after a shear reversal (docs/protocol-paths.md): each run of a campaign whose
// runs start from their parents' final states, followed against the shear strain since its
// start along its own shear direction. The stress ratio and the fabric's shear component are
// signed along that direction too, so a reversed run starts negative (its parent's direction)
// and a reversed flow ends positive. Read from the database's time series (schema 8 on).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/gnuplot.h"

namespace flowarrest::reports {

struct TransientPoint {
  double time_tc = 0;
  double strain = 0;        // since the run's start, along its applied shear
  double stress_ratio = 0;  // -s_xy / p along the applied shear
  double shear_fabric = 0;  // -A_xy along the applied shear
  double phi = 0;
};

struct TransientRun {
  double mu_s = 0, stress_ratio = 0;  // the run's applied tau_a/p_a, signed
  std::int64_t seed = 0;
  std::string outcome;
  std::vector<TransientPoint> points;
  // How far the packing still shears the old way after the stress reverses (its own and the
  // cell's inertia): minus the least strain along the new direction, 0 if it never goes back.
  double backward_strain() const;
  // The strain from the flow's turning point (the least strain before it) to where the
  // fabric's shear component first turns to the new direction (crosses zero upwards,
  // interpolated), if it does.
  std::optional<double> fabric_reversal_strain() const;
};

// The campaign's done runs with a signed strain in their time series, by (mu_s, tau_a/p_a, seed).
std::vector<TransientRun> read_transients(const db::Store& store, std::int64_t campaign_id);

struct TransientRow {
  double mu_s = 0, stress_ratio = 0;
  int runs = 0, arrested = 0, flowing = 0, reversed = 0;  // reversed: fabric turned over
  double backward_strain = 0;                                 // mean over the runs
  std::optional<double> reversal_strain, reversal_strain_sd;  // over the runs whose fabric turned
  double final_stress_ratio = 0, final_shear_fabric = 0;      // mean of the runs' last samples
};

std::vector<TransientRow> build_transient_table(const std::vector<TransientRun>& runs);
std::string render_transient_markdown(const std::vector<TransientRow>& rows);
std::string render_transient_csv(const std::vector<TransientRow>& rows);
// Three panels against the strain: the stress ratio, the fabric's shear component and phi,
// a colour a (mu_s, tau_a/p_a), a line a seed. Empty runs give a plot with a note.
Plot transient_plot(const std::vector<TransientRun>& runs, const std::string& title);

}  // namespace flowarrest::reports
