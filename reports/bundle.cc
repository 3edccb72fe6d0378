#include "reports/bundle.h"

#include <chrono>
#include <fmt/chrono.h>
#include <fmt/format.h>
#include <fstream>
#include <nlohmann/json.hpp>
#include <system_error>
#include <unistd.h>

#include "reports/critical_table.h"
#include "reports/estimates_table.h"
#include "reports/flow_scaling.h"
#include "reports/html_page.h"
#include "reports/reference_comparison.h"

namespace flowarrest::reports {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw fs::filesystem_error("cannot write", path, std::make_error_code(std::errc::io_error));
}

std::string list_of(const json& values) {
  if (!values.is_array()) return values.dump();
  std::string s;
  for (const auto& v : values) s += (s.empty() ? "" : ", ") + (v.is_string() ? v.get<std::string>() : v.dump());
  return s;
}

// The campaign's parameters from its stored config (campaign_config.h's JSON form).
std::string parameters_section(const std::string& config_text) {
  std::string s = "## Parameters\n\n";
  const json config = json::parse(config_text, nullptr, false);
  if (config.is_discarded() || !config.is_object() || config.empty()) return s + "No parameters were recorded.\n\n";
  if (const auto sweep = config.find("sweep"); sweep != config.end() && sweep->is_object()) {
    const std::pair<const char*, const char*> axes[] = {
        {"mu_s", "friction mu_s"}, {"stress_ratio", "applied stress ratio tau_a/p_a"},
        {"pressure", "applied pressure p_a"}, {"N", "particles N"}, {"seeds", "seeds per state point"}};
    for (const auto& [key, label] : axes) {
      if (sweep->contains(key)) s += fmt::format("- {}: {}\n", label, list_of((*sweep)[key]));
    }
  }
  if (config.contains("duration_tc")) s += fmt::format("- run length: {} t_c\n", config["duration_tc"].dump());
  if (const auto r = config.find("refinement"); r != config.end() && r->is_object()) {
    s += fmt::format("- adaptive refinement: tolerance {}, {} seeds a point, at most {} points a boundary\n",
                     r->value("tolerance", json()).dump(), r->value("seeds", json()).dump(),
                     r->value("max_points", json()).dump());
  }
  s += "\n<details><summary>The whole campaign config, as stored in the database</summary>\n\n```json\n" +
       config.dump(2) + "\n```\n\n</details>\n\n";
  return s;
}

std::string runs_section(const db::StatusCounts& c, const std::vector<db::StatePoint>& points) {
  std::map<std::string, int> outcomes;  // arrest, flow, mixed, failed, pending
  int failed_runs = 0;
  for (const auto& sp : points) {
    ++outcomes[sp.outcome];
    failed_runs += sp.failed;
  }
  // Two kinds of failure: a run whose process kept failing (status), and a run that finished
  // without a physical outcome (a packing blown apart), which the state points leave out.
  return fmt::format(
      "## Runs\n\n{} runs: {} done ({} of them without a physical outcome, left out of the state points), "
      "{} failed to run, {} queued, {} running. {} state points: {} arrested, {} flowing, {} mixed, {} whose "
      "runs all failed, {} pending.\n\n",
      c.queued + c.running + c.done + c.failed + c.lost, c.done, failed_runs, c.failed, c.queued, c.running + c.lost,
      points.size(), outcomes["arrest"], outcomes["flow"], outcomes["mixed"], outcomes["failed"], outcomes["pending"]);
}

std::string figures_section(const FiguresSummary& summary) {
  std::string s = "## Figures\n\n";
  for (const auto& info : kFigures) {
    s += fmt::format("### {}\n\n{}\n\n", info.name, info.caption);
    bool skipped = false;
    for (const auto& k : summary.skipped) {
      if (k.name == info.name) {
        s += fmt::format("Not drawn: {}.\n\n", k.reason);
        skipped = true;
      }
    }
    if (!skipped) s += fmt::format("![{0}](figures/{0}.png)\n\n[SVG](figures/{0}.svg)\n\n", info.name);
  }
  if (!summary.notes.empty()) {
    s += "Drawn with part of their data missing:\n\n";
    for (const auto& n : summary.notes) s += "- " + n + "\n";
    s += "\n";
  }
  return s;
}

// Marks a directory as a report bundle, so that only bundles are ever replaced.
constexpr const char* kMarker = ".flowarrest-report";

// An existing out_dir is replaced only when it is a bundle (or empty): a mistyped --out must
// never delete a directory of the user's.
void check_replaceable(const fs::path& out_dir) {
  std::error_code ec;
  if (!fs::exists(out_dir, ec)) return;
  if (!fs::is_directory(out_dir, ec)) {
    throw ReportDataError(out_dir.string() + ": exists and is not a directory; choose another --out");
  }
  if (fs::exists(out_dir / kMarker, ec) || fs::is_empty(out_dir, ec)) return;
  throw ReportDataError(out_dir.string() +
                        ": exists and is not a flowarrest report, so it is not replaced; choose another --out");
}

// Replaces out_dir by staging: the old bundle moves aside, the new one moves in, the old one
// goes. A crash in between leaves both directories, never a half-written bundle.
void swap_into_place(const fs::path& staging, const fs::path& out_dir) {
  if (!fs::exists(out_dir)) {
    fs::rename(staging, out_dir);
    return;
  }
  const fs::path old = out_dir.parent_path() / fmt::format(".{}.old.{}", out_dir.filename().string(), ::getpid());
  fs::rename(out_dir, old);
  fs::rename(staging, out_dir);
  fs::remove_all(old);
}

}  // namespace

BundleSummary write_bundle(const db::Store& store, std::int64_t campaign_id, const std::string& database_label,
                           const fs::path& out_dir_given, const ReferenceSet* reference,
                           const FitCritical& fit_critical) {
  const fs::path out_dir = out_dir_given.filename().empty() ? out_dir_given.parent_path() : out_dir_given;
  const std::string campaign = campaign_name(store, campaign_id);
  check_replaceable(out_dir);
  if (!out_dir.parent_path().empty()) fs::create_directories(out_dir.parent_path());
  const fs::path staging = out_dir.parent_path() / fmt::format(".{}.partial.{}", out_dir.filename().string(), ::getpid());
  fs::remove_all(staging);
  fs::create_directories(staging);
  BundleSummary summary;
  try {
    summary.figures = write_figures(store, campaign_id, staging / "figures", fit_critical);
    const auto records = store.critical_values(campaign_id);
    const CriticalTable critical = build_critical_table(records);
    const EstimatesTable estimates = build_estimates_table(records);
    const auto points = store.state_points(campaign_id);
    const auto scalings = flow_scalings(measured_points(points), critical, fit_critical);
    std::vector<std::pair<const char*, std::string>> tables = {
        {"critical.md", render_markdown(critical)},
        {"critical.csv", render_csv(critical)},
        {"critical.tex", render_latex(critical)},
        {"estimates.md", render_estimates_markdown(estimates)},
        {"estimates.csv", render_estimates_csv(estimates)},
        {"flow_scaling.md", render_flow_scaling_markdown(scalings)},
        {"flow_scaling.csv", render_flow_scaling_csv(scalings)},
    };
    const auto comparison = reference ? compare_with_reference(*reference, critical, scalings) : std::vector<Comparison>{};
    if (reference) {
      tables.emplace_back("comparison.md", render_comparison_markdown(*reference, comparison));
      tables.emplace_back("comparison.csv", render_comparison_csv(comparison));
    }
    for (const auto& [name, text] : tables) {
      write_file(staging / name, text);
      summary.files.emplace_back(name);
    }
    std::string readme = fmt::format("# Campaign {}\n\nFrom `{}`, written {:%Y-%m-%d %H:%M} UTC by `flowarrest report all`.\n\n",
                                     campaign, database_label, fmt::gmtime(std::chrono::system_clock::to_time_t(std::chrono::system_clock::now())));
    readme += parameters_section(store.campaign_config(campaign_id));
    readme += runs_section(store.counts(campaign_id), points);
    readme += "## Critical values\n\nBracketed by the arrested and the flowing state point nearest the transition: "
              "value = midpoint, error = half the gap combined with the standard errors; an unbracketed value shows "
              "its bound. Also as [CSV](critical.csv) and [LaTeX](critical.tex).\n\n";
    readme += records.empty() ? "No critical values yet: run or resume the campaign.\n\n" : render_markdown(critical) + "\n";
    if (!records.empty()) {
      readme += "## Three estimators side by side\n\nThe bracket above beside the outcome model (a probit over every "
                "run) and the censored arrest-time model, each with its 95% interval (docs/critical-values.md of "
                "flowarrest). Also as [CSV](estimates.csv).\n\n" + render_estimates_markdown(estimates) + "\n";
    }
    if (reference) {
      readme += "## Against the reference\n\nEach value beside its published counterpart, with a verdict. Also as "
                "[CSV](comparison.csv).\n\n" + render_comparison_markdown(*reference, comparison) + "\n";
    }
    readme += "## Scaling of the flowing states\n\nLeast-squares power laws on log-log axes over each boundary's "
              "flowing state points (errors: the slope's standard error). Also as [CSV](flow_scaling.csv).\n\n";
    readme += scalings.empty() ? "No boundaries with critical values yet.\n\n" : render_flow_scaling_markdown(scalings) + "\n";
    readme += figures_section(summary.figures);
    write_file(staging / "README.md", readme);
    // The same page for the browser, figures inline: the one file to double-click.
    write_file(staging / "index.html", render_html_page("Campaign " + campaign, readme, staging));
    summary.files.emplace_back("index.html");
    write_file(staging / kMarker, "This directory is a flowarrest report; `flowarrest report all` replaces it whole.\n");
    summary.files.emplace_back("README.md");
    for (auto& path : summary.figures.written) {
      path = fs::path("figures") / path.filename();
      summary.files.push_back(path);
    }
    swap_into_place(staging, out_dir);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(staging, ignored);
    throw;
  }
  return summary;
}

}  // namespace flowarrest::reports
