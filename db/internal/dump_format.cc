#include "db/internal/dump_format.h"

#include <charconv>
#include <stdexcept>

namespace flowarrest::db::internal {
namespace {

constexpr std::string_view kHeaderStart = "-- flowarrest campaign dump, schema version ";
constexpr std::string_view kTablesStart = ", tables:";
constexpr std::string_view kFooterStart = "-- end of flowarrest campaign dump: ";
constexpr std::string_view kFooterEnd = " rows";

void skip_blanks(std::string_view& text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
}

bool is_identifier_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

// A keyword, in any case, as a whole word.
bool take_keyword(std::string_view& text, std::string_view keyword) {
  skip_blanks(text);
  if (text.size() < keyword.size()) return false;
  for (std::size_t k = 0; k < keyword.size(); ++k) {
    const char c = text[k];
    if ((c >= 'a' && c <= 'z' ? static_cast<char>(c - 'a' + 'A') : c) != keyword[k]) return false;
  }
  if (text.size() > keyword.size() && is_identifier_char(text[keyword.size()])) return false;
  text.remove_prefix(keyword.size());
  return true;
}

bool take(std::string_view& text, char c) {
  skip_blanks(text);
  if (text.empty() || text.front() != c) return false;
  text.remove_prefix(1);
  return true;
}

std::string take_identifier(std::string_view& text) {
  skip_blanks(text);
  std::size_t length = 0;
  while (length < text.size() && is_identifier_char(text[length])) ++length;
  std::string name(text.substr(0, length));
  text.remove_prefix(length);
  return name;
}

template <typename Integer>
std::optional<Integer> whole_integer(std::string_view text) {
  Integer value{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace

std::string header_line(const DumpHeader& header) {
  std::string line = std::string(kHeaderStart) + std::to_string(header.schema_version) + std::string(kTablesStart);
  for (const std::string& table : header.tables) line += " " + table;
  return line;
}

DumpHeader parse_header_line(std::string_view line) {
  const std::string expected = "its first line is not '" + std::string(kHeaderStart) + "N" + std::string(kTablesStart) + " ...'";
  if (!line.starts_with(kHeaderStart)) throw std::invalid_argument("not a flowarrest campaign dump: " + expected);
  line.remove_prefix(kHeaderStart.size());
  const std::size_t tables_at = line.find(kTablesStart);
  if (tables_at == std::string_view::npos) throw std::invalid_argument("not a flowarrest campaign dump: " + expected);
  DumpHeader header;
  const auto version = whole_integer<int>(line.substr(0, tables_at));
  if (!version || *version < 1) {
    throw std::invalid_argument("schema version '" + std::string(line.substr(0, tables_at)) + "' is not a version");
  }
  header.schema_version = *version;
  std::string_view tables = line.substr(tables_at + kTablesStart.size());
  while (skip_blanks(tables), !tables.empty()) {
    std::string table = take_identifier(tables);
    if (table.empty()) throw std::invalid_argument("the header's table list holds something else than table names");
    header.tables.push_back(std::move(table));
  }
  return header;
}

std::string footer_line(std::int64_t rows) {
  return std::string(kFooterStart) + std::to_string(rows) + std::string(kFooterEnd);
}

std::optional<std::int64_t> parse_footer_line(std::string_view line) {
  if (!line.starts_with(kFooterStart) || !line.ends_with(kFooterEnd)) return std::nullopt;
  line.remove_prefix(kFooterStart.size());
  line.remove_suffix(kFooterEnd.size());
  return whole_integer<std::int64_t>(line);
}

void append_insert_line(std::string& out, std::string_view table, const std::vector<SqlValue>& values) {
  out += "INSERT INTO ";
  out += table;
  out += " VALUES(";
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (k > 0) out += ',';
    append_sql_literal(out, values[k]);
  }
  out += ");";
}

InsertLine parse_insert_line(std::string_view line) {
  if (!take_keyword(line, "INSERT") || !take_keyword(line, "INTO")) {
    throw std::invalid_argument("not an INSERT statement (a dump holds nothing else)");
  }
  InsertLine insert;
  insert.table = take_identifier(line);
  if (insert.table.empty()) throw std::invalid_argument("INSERT INTO without a table name");
  if (!take_keyword(line, "VALUES") || !take(line, '(')) {
    throw std::invalid_argument("INSERT INTO " + insert.table + " without VALUES(");
  }
  do {
    insert.values.push_back(parse_sql_literal(line));
  } while (take(line, ','));
  if (!take(line, ')') || !take(line, ';')) throw std::invalid_argument("the values do not end in );");
  skip_blanks(line);
  if (!line.empty()) throw std::invalid_argument("more than one statement on the line");
  return insert;
}

}  // namespace flowarrest::db::internal
