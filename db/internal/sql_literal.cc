#include "db/internal/sql_literal.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace flowarrest::db::internal {
namespace {

// SQLite reads a literal too large for a double as an infinity.
constexpr std::string_view kPositiveInfinity = "1e999";
constexpr std::string_view kNegativeInfinity = "-1e999";

// A newline or a carriage return would break the row's line; a NUL byte, the quoted string.
bool spliced_as_char(char c) { return c == '\n' || c == '\r' || c == '\0'; }

void append_real(std::string& out, double x) {
  if (std::isnan(x)) {  // SQLite stores NaN as NULL, so a column never holds one
    out += "NULL";
    return;
  }
  if (std::isinf(x)) {
    out += x > 0 ? kPositiveInfinity : kNegativeInfinity;
    return;
  }
  char buffer[32];
  const char* end = std::to_chars(buffer, buffer + sizeof buffer, x).ptr;
  const std::string_view digits(buffer, static_cast<std::size_t>(end - buffer));
  out += digits;
  if (digits.find_first_of(".e") == std::string_view::npos) out += ".0";  // else it reads back as INTEGER
}

void append_text(std::string& out, std::string_view text) {
  bool written = false, quoted = false;
  for (char c : text) {
    if (spliced_as_char(c)) {
      if (quoted) out += '\'';
      if (written) out += "||";
      out += "char(" + std::to_string(static_cast<unsigned char>(c)) + ")";
      quoted = false;
    } else {
      if (!quoted) {
        if (written) out += "||";
        out += '\'';
        quoted = true;
      }
      if (c == '\'') out += '\'';
      out += c;
    }
    written = true;
  }
  if (!written) out += "''";
  if (quoted) out += '\'';
}

void append_blob(std::string& out, std::string_view bytes) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  out += "X'";
  for (char c : bytes) {
    const auto byte = static_cast<unsigned char>(c);
    out += kHex[byte >> 4];
    out += kHex[byte & 0xF];
  }
  out += '\'';
}

void skip_blanks(std::string_view& text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
}

bool starts_with_word(std::string_view text, std::string_view word) {
  if (text.size() < word.size()) return false;
  for (std::size_t k = 0; k < word.size(); ++k) {
    const char c = text[k];
    const char lower = c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
    if (lower != word[k]) return false;
  }
  return true;
}

std::string shown(std::string_view text) {
  const std::string_view start = text.substr(0, 24);
  return "'" + std::string(start) + (text.size() > start.size() ? "...'" : "'");
}

void append_utf8(std::string& out, std::uint32_t code_point) {
  if (code_point < 0x80) {
    out += static_cast<char>(code_point);
  } else if (code_point < 0x800) {
    out += static_cast<char>(0xC0 | code_point >> 6);
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  } else if (code_point < 0x10000) {
    out += static_cast<char>(0xE0 | code_point >> 12);
    out += static_cast<char>(0x80 | (code_point >> 6 & 0x3F));
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | code_point >> 18);
    out += static_cast<char>(0x80 | (code_point >> 12 & 0x3F));
    out += static_cast<char>(0x80 | (code_point >> 6 & 0x3F));
    out += static_cast<char>(0x80 | (code_point & 0x3F));
  }
}

// 'it''s', with the quotes.
void read_quoted(std::string_view& text, std::string& bytes) {
  std::size_t at = 1;
  for (;;) {
    const std::size_t quote = text.find('\'', at);
    if (quote == std::string_view::npos) throw std::invalid_argument("text without its closing quote");
    bytes.append(text.substr(at, quote - at));
    if (quote + 1 < text.size() && text[quote + 1] == '\'') {
      bytes += '\'';
      at = quote + 2;
      continue;
    }
    text.remove_prefix(quote + 1);
    return;
  }
}

// char(10) or char(13, 10): characters by their code points.
void read_char_call(std::string_view& text, std::string& bytes) {
  text.remove_prefix(5);  // "char("
  for (;;) {
    skip_blanks(text);
    std::uint32_t code_point = 0;
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), code_point);
    if (error != std::errc() || code_point > 0x10FFFF) throw std::invalid_argument("char() of something else than a code point");
    append_utf8(bytes, code_point);
    text.remove_prefix(static_cast<std::size_t>(end - text.data()));
    skip_blanks(text);
    if (!text.empty() && text.front() == ',') {
      text.remove_prefix(1);
      continue;
    }
    if (text.empty() || text.front() != ')') throw std::invalid_argument("char( without its closing parenthesis");
    text.remove_prefix(1);
    return;
  }
}

SqlValue read_text(std::string_view& text) {
  SqlValue value;
  value.kind = SqlValue::Kind::kText;
  for (;;) {
    skip_blanks(text);
    if (!text.empty() && text.front() == '\'') {
      read_quoted(text, value.bytes);
    } else if (starts_with_word(text, "char(")) {
      read_char_call(text, value.bytes);
    } else {
      throw std::invalid_argument("text expected after ||, found " + shown(text));
    }
    skip_blanks(text);
    if (!text.starts_with("||")) return value;
    text.remove_prefix(2);
  }
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

SqlValue read_blob(std::string_view& text) {
  const std::size_t close = text.find('\'', 2);
  if (close == std::string_view::npos) throw std::invalid_argument("blob without its closing quote");
  const std::string_view hex = text.substr(2, close - 2);
  if (hex.size() % 2 != 0) throw std::invalid_argument("blob of an odd number of hex digits");
  SqlValue value;
  value.kind = SqlValue::Kind::kBlob;
  for (std::size_t k = 0; k < hex.size(); k += 2) {
    const int high = hex_digit(hex[k]), low = hex_digit(hex[k + 1]);
    if (high < 0 || low < 0) throw std::invalid_argument("blob with a character that is not a hex digit");
    value.bytes += static_cast<char>(high << 4 | low);
  }
  text.remove_prefix(close + 1);
  return value;
}

SqlValue read_number(std::string_view& text) {
  const std::size_t length = text.find_first_not_of("0123456789.eE+-");
  const std::string_view token = text.substr(0, length);
  text.remove_prefix(token.size());
  SqlValue value;
  if (token == kPositiveInfinity || token == kNegativeInfinity) {
    value.kind = SqlValue::Kind::kReal;
    value.real = token == kPositiveInfinity ? HUGE_VAL : -HUGE_VAL;
    return value;
  }
  const char* end = token.data() + token.size();
  if (token.find_first_of(".eE") != std::string_view::npos) {
    value.kind = SqlValue::Kind::kReal;
    const auto [stop, error] = std::from_chars(token.data(), end, value.real);
    if (error != std::errc() || stop != end) throw std::invalid_argument("not a number: " + shown(token));
    return value;
  }
  value.kind = SqlValue::Kind::kInteger;
  const auto [stop, error] = std::from_chars(token.data(), end, value.integer);
  if (error == std::errc::result_out_of_range) throw std::invalid_argument("integer out of range: " + shown(token));
  if (error != std::errc() || stop != end) throw std::invalid_argument("not a number: " + shown(token));
  return value;
}

bool is_identifier_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

}  // namespace

SqlValue column_value(sqlite3_stmt* statement, int column) {
  SqlValue value;
  switch (sqlite3_column_type(statement, column)) {
    case SQLITE_INTEGER:
      value.kind = SqlValue::Kind::kInteger;
      value.integer = sqlite3_column_int64(statement, column);
      break;
    case SQLITE_FLOAT:
      value.kind = SqlValue::Kind::kReal;
      value.real = sqlite3_column_double(statement, column);
      break;
    case SQLITE_TEXT: {
      value.kind = SqlValue::Kind::kText;
      const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement, column));
      value.bytes.assign(text, static_cast<std::size_t>(sqlite3_column_bytes(statement, column)));
      break;
    }
    case SQLITE_BLOB: {
      value.kind = SqlValue::Kind::kBlob;
      const auto* blob = static_cast<const char*>(sqlite3_column_blob(statement, column));
      if (blob) value.bytes.assign(blob, static_cast<std::size_t>(sqlite3_column_bytes(statement, column)));
      break;
    }
    default: break;
  }
  return value;
}

void append_sql_literal(std::string& out, const SqlValue& value) {
  switch (value.kind) {
    case SqlValue::Kind::kNull: out += "NULL"; break;
    case SqlValue::Kind::kInteger: out += std::to_string(value.integer); break;
    case SqlValue::Kind::kReal: append_real(out, value.real); break;
    case SqlValue::Kind::kText: append_text(out, value.bytes); break;
    case SqlValue::Kind::kBlob: append_blob(out, value.bytes); break;
  }
}

SqlValue parse_sql_literal(std::string_view& text) {
  skip_blanks(text);
  if (text.empty()) throw std::invalid_argument("a value is missing");
  const char c = text.front();
  if (c == '\'' || starts_with_word(text, "char(")) return read_text(text);
  if ((c == 'X' || c == 'x') && text.size() > 1 && text[1] == '\'') return read_blob(text);
  if (starts_with_word(text, "null") && (text.size() == 4 || !is_identifier_char(text[4]))) {
    text.remove_prefix(4);
    return SqlValue{};
  }
  if ((c >= '0' && c <= '9') || c == '-' || c == '.') return read_number(text);
  throw std::invalid_argument("not a value: " + shown(text));
}

int bind_sql_value(sqlite3_stmt* statement, int index, const SqlValue& value) {
  switch (value.kind) {
    case SqlValue::Kind::kNull: return sqlite3_bind_null(statement, index);
    case SqlValue::Kind::kInteger: return sqlite3_bind_int64(statement, index, value.integer);
    case SqlValue::Kind::kReal: return sqlite3_bind_double(statement, index, value.real);
    case SqlValue::Kind::kText:
      return sqlite3_bind_text64(statement, index, value.bytes.data(), value.bytes.size(), SQLITE_TRANSIENT, SQLITE_UTF8);
    case SqlValue::Kind::kBlob:
      return sqlite3_bind_blob64(statement, index, value.bytes.data(), value.bytes.size(), SQLITE_TRANSIENT);
  }
  return SQLITE_MISUSE;
}

}  // namespace flowarrest::db::internal
