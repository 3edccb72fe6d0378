#pragma once
// What every figure builder shares: its input (the campaign's state points and critical
// values), its result (a plot, or why not), and the common pieces of gnuplot text.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "db/store.h"
#include "reports/critical_table.h"
#include "reports/flow_scaling.h"
#include "reports/gnuplot.h"
#include "reports/internal/measured.h"

namespace flowarrest::reports::internal {

struct FigureInput {
  const db::Store& store;
  std::int64_t campaign_id;
  std::string campaign;                        // its name, for titles
  std::vector<db::StatePoint> points;          // those with at least one done run
  std::vector<db::CriticalValueRecord> records;
  CriticalTable critical;                      // built from records
  std::vector<FlowScaling> scalings;           // one per critical-table row
};

struct Figure {
  std::optional<Plot> plot;
  std::string why_not;             // set when plot is empty
  std::vector<std::string> notes;  // drawn with part of the data missing
};

// A boundary (mu_s, p_a, N) of the campaign, in sorted order, with its colour and legend label.
struct Boundary {
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  int colour = 1;     // gnuplot linecolor index
  std::string label;  // "mu_s = 0.3", with p_a and N when the campaign has several
  bool holds(const db::RunCoordinates& at) const { return at.mu_s == mu_s && at.pressure == pressure && at.n == n; }
};
std::vector<Boundary> boundaries_of(const std::vector<db::StatePoint>& points);

// arrest | flow | mixed for a point with done runs, from its outcome or, while some of its
// runs are pending, from the done runs' outcomes; empty when none arrested or flowed.
std::string outcome_of(const db::StatePoint& sp);

// Point types for the outcomes, as in the paper: open circles arrest, filled flow, asterisks mixed.
int point_type(const std::string& outcome);

std::string number(double v);        // full precision, for data files
std::string short_number(double v);  // "{:g}", for labels

// The critical value of name at the point's boundary, when bracketed.
std::optional<double> critical_value(const FigureInput& in, const db::RunCoordinates& at, const std::string& name);
// A raw critical-value record of the boundary, when present with a value.
std::optional<double> record_value(const FigureInput& in, const Boundary& b, const std::string& name);

// set grid, key outside right, the title.
std::string frame(const std::string& title);
// Legend-only entries: a line per boundary colour and a black symbol per outcome drawn.
std::vector<std::string> colour_keys(const std::vector<Boundary>& boundaries);
std::vector<std::string> outcome_keys();
// "plot t0, t1, ..." (one term a line, continued) with a newline.
std::string plot_command(const std::vector<std::string>& terms);

// A panel with no data: the message in the middle of a blank linear frame (gnuplot refuses to
// autoscale an empty plot); the axes' log scales and ranges are reset afterwards.
std::string empty_panel(const std::string& message);

// Adds a data block to the plot and returns its file name ('dK.dat', quoted).
std::string add_data(Plot& plot, std::string data);

// A state point's place in a scatter plot, with standard errors.
struct PointXY {
  double x = 0, y = 0, x_error = 0, y_error = 0;
};

struct Scatter {
  std::vector<std::string> terms;  // one per (boundary, outcome) drawn
  int points = 0;
  bool any_arrest = false, any_flow = false;  // mixed counts as both
};

using PlacePoint = std::function<std::optional<PointXY>(const db::StatePoint&)>;

// Every point that place() maps, one colour per boundary and the outcome's symbol, with x and
// y error bars when error_bars.
Scatter outcome_scatter(Plot& plot, const std::vector<Boundary>& boundaries, const std::vector<db::StatePoint>& points,
                        const PlacePoint& place, bool error_bars);

}  // namespace flowarrest::reports::internal
