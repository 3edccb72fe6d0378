#include "campaign/run_results.h"

#include "campaign/text_file.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace flowarrest {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string read_file(const fs::path& path) {
  auto text = read_text(path);
  if (!text) throw RunResultError(fmt::format("{}: cannot open", path.string()));
  return std::move(*text);
}

json read_summary(const fs::path& run_dir) {
  const fs::path path = run_dir / "summary.json";
  try {
    return json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw RunResultError(fmt::format("{}: malformed: {}", path.string(), e.what()));
  }
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
  return fields;
}

// Half the rows kept are evenly spaced over the run, half geometrically from its start, so
// that a transient at the start (a start-up, a reversal, the compaction of the gas) keeps its
// every sample while the whole run stays covered.
std::vector<std::size_t> kept_samples(std::size_t rows, std::size_t max_points) {
  if (rows <= max_points) {
    std::vector<std::size_t> all(rows);
    for (std::size_t i = 0; i < rows; ++i) all[i] = i;
    return all;
  }
  const std::size_t half = std::max<std::size_t>(1, max_points / 2);
  std::set<std::size_t> kept;
  const std::size_t stride = (rows + half - 1) / half;
  for (std::size_t i = 0; i < rows; i += stride) kept.insert(i);
  const double ratio = std::pow(static_cast<double>(rows), 1.0 / static_cast<double>(max_points - kept.size()));
  double next = 1;
  for (std::size_t i = 0; kept.size() < max_points && i < rows; i = static_cast<std::size_t>(next)) {
    kept.insert(i);
    next = std::max(next * ratio, static_cast<double>(i + 1));
  }
  return {kept.begin(), kept.end()};
}

}  // namespace

db::ResultRecord read_run_result(const fs::path& run_dir) {
  const json summary = read_summary(run_dir);
  try {
    db::ResultRecord r;
    r.outcome = summary.at("outcome").get<std::string>();
    if (summary.contains("t_arrest_tc") && !summary["t_arrest_tc"].is_null()) {
      r.t_arrest_tc = summary["t_arrest_tc"].get<double>();
    }
    const json& means = summary.at("steady_state").at("means");
    for (const std::string& name : db::kMeasuredNames) {
      r.measured.push_back({means.at(name).at("mean").get<double>(), means.at(name).at("error").get<double>()});
    }
    r.strain = summary.at("total_strain").get<double>();
    r.steps = summary.at("steps").get<std::int64_t>();
    r.wall_seconds = summary.at("wall_seconds").get<double>();
    r.summary_json = summary.dump();
    return r;
  } catch (const json::exception& e) {
    throw RunResultError(fmt::format("{}: not a stress-controlled run's summary: {}",
                                     (run_dir / "summary.json").string(), e.what()));
  }
}

double read_collision_time(const fs::path& run_dir) {
  const json summary = read_summary(run_dir);
  return summary.value("collision_time", 1.0);
}

std::vector<db::TimeseriesPoint> read_downsampled_timeseries(const fs::path& run_dir, double tc,
                                                             std::size_t max_points) {
  std::istringstream in(read_file(run_dir / "timeseries.csv"));
  std::string line;
  std::getline(in, line);
  std::map<std::string, std::size_t> column;
  const auto header = split_csv(line);
  for (std::size_t k = 0; k < header.size(); ++k) column[header[k]] = k;
  for (const char* name : {"time", "phi", "mu", "p", "gdot", "I", "Z"}) {
    if (!column.count(name)) {
      throw RunResultError(fmt::format("{}: no column '{}'", (run_dir / "timeseries.csv").string(), name));
    }
  }
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split_csv(line));
  // A series without a column (written by hand, or by an engine before it had them) reads NaN
  // there, which the database stores as NULL.
  auto value = [&](const std::vector<std::string>& row, const char* name) {
    const auto k = column.find(name);
    return k == column.end() ? std::numeric_limits<double>::quiet_NaN() : std::stod(row.at(k->second));
  };
  // The engineering shear strain, 2 D_xy integrated (trapezoid) over every sample before any is
  // thinned out: signed, so that it counts a reversal's strain the other way.
  std::vector<double> strain(rows.size(), 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double dt = value(rows[i], "time") - value(rows[i - 1], "time");
    strain[i] = strain[i - 1] + dt * (value(rows[i], "Dxy") + value(rows[i - 1], "Dxy"));
  }
  if (!column.count("Dxy")) strain.assign(rows.size(), std::numeric_limits<double>::quiet_NaN());
  std::vector<db::TimeseriesPoint> out;
  for (const std::size_t i : kept_samples(rows.size(), max_points)) {
    const auto& row = rows[i];
    out.push_back({value(row, "time") / tc, value(row, "phi"), value(row, "mu"), value(row, "p"),
                   value(row, "gdot"), value(row, "I"), value(row, "Z"), strain[i], value(row, "sxy"),
                   value(row, "Axy"), value(row, "ac")});
  }
  return out;
}

}  // namespace flowarrest
