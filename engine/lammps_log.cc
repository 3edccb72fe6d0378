#include "engine/lammps_log.h"

#include <fmt/format.h>

#include <fstream>
#include <optional>

#include "engine/internal/lammps_text.h"
#include "engine/lammps_data.h"  // DataFileError, from engine::internal::open_for_reading

namespace flowarrest {

namespace {

using engine::internal::split_fields;

bool starts_with_word(const std::vector<std::string_view>& fields, std::string_view word) {
  return !fields.empty() && fields[0].starts_with(word);
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : " ") + name;
  return text;
}

class ThermoParser {
 public:
  explicit ThermoParser(const std::string& file) { table_.source = file; }

  ThermoTable parse(std::istream& in) {
    std::string text;
    while (std::getline(in, text)) {
      ++line_;
      handle(split_fields(text), text);
    }
    if (in.bad()) fail(fmt::format("read error after line {}", line_));
    if (in_run_) {
      fail(fmt::format("ends inside the run whose thermo header is at line {} (no 'Loop time' "
                       "line: LAMMPS did not finish it)",
                       run_header_line_));
    }
    if (table_.columns.empty()) fail("no thermo table (no header line starting with 'Step')");
    return std::move(table_);
  }

 private:
  [[noreturn]] void fail(std::string_view message) const {
    throw LammpsLogError(fmt::format("{}: {}", table_.source, message));
  }
  [[noreturn]] void fail_here(std::string_view message) const {
    throw LammpsLogError(fmt::format("{}:{}: {}", table_.source, line_, message));
  }

  void handle(const std::vector<std::string_view>& fields, std::string_view text) {
    if (starts_with_word(fields, "ERROR")) {
      fail_here(fmt::format("LAMMPS stopped with: {}", engine::internal::trim(text)));
    }
    if (!in_run_) {
      if (!fields.empty() && fields[0] == "Step") begin_run(fields);
      return;
    }
    if (fields.empty() || starts_with_word(fields, "WARNING")) return;
    if (fields[0] == "Loop") {
      in_run_ = false;
      return;
    }
    row(fields);
  }

  void begin_run(const std::vector<std::string_view>& fields) {
    std::vector<std::string> columns(fields.begin(), fields.end());
    if (table_.columns.empty()) {
      table_.columns = std::move(columns);
      table_.header_line = line_;
    } else if (columns != table_.columns) {
      fail_here(fmt::format("thermo header '{}' differs from the first run's (line {}: '{}'); "
                            "runs are concatenated only when their columns match",
                            joined(columns), table_.header_line, joined(table_.columns)));
    }
    in_run_ = true;
    run_header_line_ = line_;
    first_row_of_run_ = true;
  }

  void row(const std::vector<std::string_view>& fields) {
    if (fields.size() != table_.columns.size()) {
      fail_here(fmt::format("expected a row of {} values (the thermo header at line {}), got {} "
                            "fields",
                            table_.columns.size(), run_header_line_, fields.size()));
    }
    std::vector<double> values(fields.size());
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::optional<double> value = engine::internal::parse_whole<double>(fields[k]);
      if (!value) {
        fail_here(fmt::format("column '{}': '{}' is not a number", table_.columns[k], fields[k]));
      }
      values[k] = *value;
    }
    const bool repeats_previous_end = first_row_of_run_ && !table_.rows.empty() &&
                                      values[0] == table_.rows.back()[0];
    first_row_of_run_ = false;
    if (repeats_previous_end) return;
    if (!table_.rows.empty() && !(values[0] > table_.rows.back()[0])) {
      fail_here(fmt::format("column 'Step': {} does not follow step {} (line {}); steps must "
                            "increase",
                            fields[0], table_.rows.back()[0], table_.lines.back()));
    }
    table_.rows.push_back(std::move(values));
    table_.lines.push_back(line_);
  }

  ThermoTable table_;
  long line_ = 0;
  bool in_run_ = false;
  long run_header_line_ = 0;
  bool first_row_of_run_ = false;
};

}  // namespace

std::size_t ThermoTable::column(std::string_view name, std::string_view why) const {
  for (std::size_t k = 0; k < columns.size(); ++k) {
    if (columns[k] == name) return k;
  }
  throw LammpsLogError(fmt::format("{}:{}: no column '{}' in the thermo header ({})", source,
                                   header_line, name, why));
}

ThermoTable parse_lammps_thermo(std::istream& in, const std::string& name_for_errors) {
  return ThermoParser(name_for_errors).parse(in);
}

ThermoTable read_lammps_thermo(const std::string& path) {
  std::ifstream in;
  try {
    in = engine::internal::open_for_reading(path, "LAMMPS log");
  } catch (const DataFileError& e) {
    throw LammpsLogError(e.what());
  }
  return parse_lammps_thermo(in, path);
}

}  // namespace flowarrest
