#pragma once
// Whether a^c/Z stays a unique descriptor of arrested states once they are reached along other
// protocol paths (docs/protocol-paths.md): each path's arrested states, a^c/Z against mu, with
// the line a + b mu through them and their mean offset from a reference path's line (the
// dilute-gas protocol, whose states collapse onto one line in the paper) at the same
// (mu_s, p_a, N).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analysis/line_fit.h"
#include "analysis/line_offset.h"
#include "db/store.h"
#include "reports/gnuplot.h"

namespace flowarrest::reports {

// One done run of a path, flowing or arrested (undecided and failed runs are left out).
struct PathState {
  std::string path;  // the path's label
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  double stress_ratio = 0;  // applied, signed
  bool arrested = false;
  double mu = 0, z = 0, ac = 0;
  double a_over_z() const { return z > 0 ? ac / z : 0; }
};

struct PathCampaign {
  std::string label;
  std::int64_t campaign_id = 0;
};

std::vector<PathState> read_path_states(const db::Store& store, const std::vector<PathCampaign>& paths);

struct PathFabricRow {
  std::string path;
  double mu_s = 0, pressure = 0;
  std::int64_t n = 0;
  int arrested = 0, flowing = 0;
  std::optional<analysis::LineFit> line;      // through the arrested states, with three or more at distinct mu
  std::optional<analysis::LineOffset> offset;  // from the reference's line (empty for the reference itself)
  std::string why_not;                          // why a line or an offset is missing
};

struct PathFabricTable {
  std::string reference;
  std::vector<PathFabricRow> rows;  // by (mu_s, p_a, N), the reference first, then the paths in order
};

// Throws std::invalid_argument (one line) when the reference path has no states.
PathFabricTable build_path_fabric_table(const std::vector<PathState>& states, const std::vector<std::string>& paths);
std::string render_path_fabric_markdown(const PathFabricTable& table);
std::string render_path_fabric_csv(const PathFabricTable& table);
// a^c/Z against mu: a colour a path, filled arrested and open flowing symbols (a shape a mu_s),
// and the reference's lines through its arrested states.
Plot path_fabric_plot(const std::vector<PathState>& states, const PathFabricTable& table);

}  // namespace flowarrest::reports
