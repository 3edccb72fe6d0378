#include "campaign/run_results.h"

#include "campaign/text_file.h"

#include <fmt/format.h>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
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
  for (const char* name : {"time", "phi", "mu", "p", "gdot", "I", "Z", "sxy", "Axy", "ac", "Dxy"}) {
    if (!column.count(name)) {
      throw RunResultError(fmt::format("{}: no column '{}'", (run_dir / "timeseries.csv").string(), name));
    }
  }
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split_csv(line));
  auto value = [&](const std::vector<std::string>& row, const char* name) {
    return std::stod(row.at(column[name]));
  };
  // The engineering shear strain, 2 D_xy integrated (trapezoid) over every sample before any is
  // thinned out: signed, so that it counts a reversal's strain the other way.
  std::vector<double> strain(rows.size(), 0.0);
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double dt = value(rows[i], "time") - value(rows[i - 1], "time");
    strain[i] = strain[i - 1] + dt * (value(rows[i], "Dxy") + value(rows[i - 1], "Dxy"));
  }
  const std::size_t stride = std::max<std::size_t>(1, (rows.size() + max_points - 1) / max_points);
  std::vector<db::TimeseriesPoint> out;
  for (std::size_t i = 0; i < rows.size(); i += stride) {
    const auto& row = rows[i];
    out.push_back({value(row, "time") / tc, value(row, "phi"), value(row, "mu"), value(row, "p"),
                   value(row, "gdot"), value(row, "I"), value(row, "Z"), strain[i], value(row, "sxy"),
                   value(row, "Axy"), value(row, "ac")});
  }
  return out;
}

}  // namespace flowarrest
