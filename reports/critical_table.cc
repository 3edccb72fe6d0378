#include "reports/critical_table.h"

#include <cmath>
#include <fmt/format.h>
#include <map>
#include <stdexcept>
#include <tuple>

#include "reports/table_text.h"

namespace flowarrest::reports {

const std::vector<CriticalQuantity> kCriticalQuantities = {
    {"mu_c", "mu_c", "$\\mu_c$"},
    {"phi_c", "phi_c", "$\\phi_c$"},
    {"Z_c", "Z_c", "$Z_c$"},
    {"ac_c", "ac_c", "$a_c^c$"},
    {"phi_J", "phi_J", "$\\phi_J$"},
    {"Z_J", "Z_J", "$Z_J$"},
    {"mu_c_fit", "mu_c (fit)", "$\\mu_c$ (fit)"},
    {"bracket_width", "bracket width", "bracket width"},
};


namespace {

std::string full(double v) { return full_precision(v); }

bool is_inequality(const std::string& bound) { return bound.starts_with(">") || bound.starts_with("<"); }

std::string number(double v) { return fmt::format("{:g}", v); }

std::string bracket(const CriticalRow& row) {
  auto side = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("?"); };
  return side(row.bracket_low) + " .. " + side(row.bracket_high);
}

std::string count(const std::optional<std::int64_t>& v) { return v ? std::to_string(*v) : std::string("-"); }

std::string latex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': case '%': case '$': case '#': case '_': case '{': case '}': out += '\\'; out += c; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '\\': out += "\\textbackslash{}"; break;
      case '<': out += "$<$"; break;
      case '>': out += "$>$"; break;
      default: out += c;
    }
  }
  return out;
}

// Value and error as text with the error's two significant digits, e.g. {"0.340", "0.012"}.
std::pair<std::string, std::string> rounded(double value, double error) {
  if (!(error > 0) || !std::isfinite(error) || !std::isfinite(value)) {
    return {fmt::format("{:.4g}", value), fmt::format("{:.2g}", error)};
  }
  const int decimals = 1 - static_cast<int>(std::floor(std::log10(error)));
  if (decimals > 10) return {fmt::format("{:.6g}", value), fmt::format("{:.2g}", error)};
  const int d = decimals < 0 ? 0 : decimals;
  return {fmt::format("{:.{}f}", value, d), fmt::format("{:.{}f}", error, d)};
}

}  // namespace

CriticalTable build_critical_table(const std::vector<db::CriticalValueRecord>& records, const std::string& method) {
  using Key = std::tuple<double, double, std::int64_t>;
  std::map<Key, std::map<std::string, const db::CriticalValueRecord*>> by_boundary;
  // The method's records, and the bracket's for the names the method does not estimate.
  for (const auto& r : records) {
    if (r.method == method) by_boundary[{r.mu_s, r.pressure, r.n}][r.name] = &r;
  }
  for (const auto& r : records) {
    if (r.method == "bracket") by_boundary[{r.mu_s, r.pressure, r.n}].emplace(r.name, &r);
  }
  CriticalTable table;
  for (const auto& [key, m] : by_boundary) {
    CriticalRow row;
    std::tie(row.mu_s, row.pressure, row.n) = key;
    auto find = [&](const char* name) -> const db::CriticalValueRecord* {
      auto it = m.find(name);
      return it == m.end() ? nullptr : it->second;
    };
    for (const auto& q : kCriticalQuantities) {
      CriticalCell cell;
      if (const auto* r = find(q.record)) {
        cell.present = true;
        cell.value = r->value;
        cell.error = r->value ? r->error : 0;
        cell.bound = r->value ? std::string() : r->bound;
      }
      row.cells.push_back(cell);
    }
    auto integer = [&](const char* name) -> std::optional<std::int64_t> {
      const auto* r = find(name);
      if (!r || !r->value) return std::nullopt;
      return std::llround(*r->value);
    };
    auto ratio = [&](const char* name) -> std::optional<double> {
      const auto* r = find(name);
      return r ? r->value : std::nullopt;
    };
    row.state_points = integer("state_points");
    row.runs = integer("runs");
    row.bracket_low = ratio("bracket_low");
    row.bracket_high = ratio("bracket_high");
    table.rows.push_back(std::move(row));
  }
  return table;
}

const CriticalRow* find_row(const CriticalTable& table, double mu_s, double pressure, std::int64_t n) {
  for (const auto& row : table.rows) {
    if (row.mu_s == mu_s && row.pressure == pressure && row.n == n) return &row;
  }
  return nullptr;
}

const CriticalCell& cell(const CriticalRow& row, const std::string& record) {
  for (std::size_t k = 0; k < kCriticalQuantities.size() && k < row.cells.size(); ++k) {
    if (record == kCriticalQuantities[k].record) return row.cells[k];
  }
  throw std::invalid_argument("no critical quantity named " + record);
}

std::string with_error(double value, double error) {
  const auto [v, e] = rounded(value, error);
  return v + " ± " + e;
}

std::string display(const CriticalCell& cell) {
  if (!cell.present) return "-";
  if (!cell.value) {
    if (is_inequality(cell.bound) || cell.bound == "not fitted") return cell.bound;
    return "unbracketed";
  }
  return with_error(*cell.value, cell.error);
}

DisplayTable display_table(const CriticalTable& table) {
  DisplayTable t;
  t.columns = {"mu_s", "p_a", "N"};
  for (const auto& q : kCriticalQuantities) t.columns.push_back(q.label);
  for (const char* c : {"points", "runs", "bracket tau_a/p_a"}) t.columns.push_back(c);
  for (const auto& row : table.rows) {
    std::vector<std::string> cells{number(row.mu_s), number(row.pressure), std::to_string(row.n)};
    for (const auto& c : row.cells) cells.push_back(display(c));
    cells.push_back(count(row.state_points));
    cells.push_back(count(row.runs));
    cells.push_back(bracket(row));
    t.rows.push_back(std::move(cells));
  }
  return t;
}

namespace {

// The first `right_aligned` columns are numbers, aligned right.
std::string markdown_of(const DisplayTable& t, std::size_t right_aligned) {
  auto line = [](const std::vector<std::string>& cells) {
    std::string s = "|";
    for (const auto& c : cells) {
      s += ' ';
      s += markdown_escape(c);
      s += " |";
    }
    return s + "\n";
  };
  std::string out = line(t.columns) + "|";
  for (std::size_t k = 0; k < t.columns.size(); ++k) out += k < right_aligned ? "---:|" : "---|";
  out += "\n";
  for (const auto& row : t.rows) out += line(row);
  return out;
}

}  // namespace

std::string render_markdown(const CriticalTable& table) { return markdown_of(display_table(table), 3); }

std::string render_markdown(const std::vector<LabelledTable>& tables) {
  DisplayTable all;
  for (const auto& [label, table] : tables) {
    DisplayTable t = display_table(table);
    if (all.columns.empty()) {
      all.columns = t.columns;
      all.columns.insert(all.columns.begin(), "campaign");
    }
    for (auto& row : t.rows) {
      row.insert(row.begin(), label);
      all.rows.push_back(std::move(row));
    }
  }
  if (all.columns.empty()) all = display_table({});
  // The campaign column is text; the three after it are numbers.
  std::string out = markdown_of(all, 4);
  return out.replace(out.find("---:|"), 5, "---|");
}

std::string render_csv(const std::vector<LabelledTable>& tables) {
  std::string out;
  for (const auto& [label, table] : tables) {
    const std::string csv = render_csv(table);
    const auto header_end = csv.find('\n') + 1;
    if (out.empty()) out = "campaign," + csv.substr(0, header_end);
    for (std::size_t at = header_end; at < csv.size();) {
      const auto end = csv.find('\n', at) + 1;
      out += csv_field(label) + "," + csv.substr(at, end - at);
      at = end;
    }
  }
  return out;
}

std::string render_csv(const CriticalTable& table) {
  std::vector<std::string> columns{"mu_s", "p_a", "N"};
  for (const auto& q : kCriticalQuantities) {
    for (const char* suffix : {"", "_err", "_bound"}) columns.push_back(std::string(q.record) + suffix);
  }
  for (const char* c : {"state_points", "runs", "bracket_low", "bracket_high"}) columns.push_back(c);
  auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (k) s += ',';
      s += csv_field(cells[k]);
    }
    return s + "\n";
  };
  std::string out = line(columns);
  for (const auto& row : table.rows) {
    std::vector<std::string> cells{full(row.mu_s), full(row.pressure), std::to_string(row.n)};
    for (const auto& c : row.cells) {
      cells.push_back(c.value ? full(*c.value) : "");
      cells.push_back(c.value ? full(c.error) : "");
      cells.push_back(c.bound);
    }
    cells.push_back(row.state_points ? std::to_string(*row.state_points) : "");
    cells.push_back(row.runs ? std::to_string(*row.runs) : "");
    cells.push_back(row.bracket_low ? full(*row.bracket_low) : "");
    cells.push_back(row.bracket_high ? full(*row.bracket_high) : "");
    out += line(cells);
  }
  return out;
}

std::string render_latex(const CriticalTable& table) {
  std::vector<std::string> columns{"$\\mu_s$", "$p_a$", "$N$"};
  for (const auto& q : kCriticalQuantities) columns.push_back(q.latex);
  for (const char* c : {"points", "runs", "bracket $\\tau_a/p_a$"}) columns.push_back(c);
  auto line = [](const std::vector<std::string>& cells) {
    std::string s;
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (k) s += " & ";
      s += cells[k];
    }
    return s + " \\\\\n";
  };
  std::string out = "\\begin{tabular}{";
  out += std::string(columns.size(), 'r');
  out += "}\n\\hline\n";
  out += line(columns);
  out += "\\hline\n";
  for (const auto& row : table.rows) {
    std::vector<std::string> cells{number(row.mu_s), number(row.pressure), std::to_string(row.n)};
    for (const auto& c : row.cells) {
      if (c.present && c.value) {
        const auto [value, error] = rounded(*c.value, c.error);
        cells.push_back(value + " $\\pm$ " + error);
      } else {
        cells.push_back(c.present ? latex_escape(display(c)) : "--");
      }
    }
    cells.push_back(row.state_points ? std::to_string(*row.state_points) : "--");
    cells.push_back(row.runs ? std::to_string(*row.runs) : "--");
    auto side = [](const std::optional<double>& v) { return v ? fmt::format("{:.4g}", *v) : std::string("?"); };
    cells.push_back(side(row.bracket_low) + "--" + side(row.bracket_high));
    out += line(cells);
  }
  return out + "\\hline\n\\end{tabular}\n";
}

ReportFormat parse_report_format(const std::string& name) {
  if (name == "md") return ReportFormat::kMarkdown;
  if (name == "csv") return ReportFormat::kCsv;
  if (name == "tex") return ReportFormat::kLatex;
  throw std::invalid_argument("--format must be md, csv or tex (got '" + name + "')");
}

std::string render(const CriticalTable& table, ReportFormat format) {
  switch (format) {
    case ReportFormat::kMarkdown: return render_markdown(table);
    case ReportFormat::kCsv: return render_csv(table);
    case ReportFormat::kLatex: return render_latex(table);
  }
  throw std::invalid_argument("unknown report format");
}

}  // namespace flowarrest::reports
