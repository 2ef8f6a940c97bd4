#include "analysis/csv.hpp"

#include "analysis/tidy.hpp"
#include "core/error.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace apparatus::analysis {

std::string csvField(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

std::string csvNumber(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? kMissing : (value > 0 ? "inf" : "-inf");
  return fmt::format("{}", value);
}

std::string csvRow(const std::vector<std::string>& fields) {
  std::string out;
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i) out += ',';
    out += csvField(fields[i]);
  }
  out += '\n';
  return out;
}

int CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return int(i);
  return -1;
}

CsvTable parseCsv(std::string_view text, const std::string& file) {
  CsvTable table;
  std::vector<std::string> row;
  std::string field;
  int line = 1, col = 1, rowLine = 1;
  bool inQuotes = false, quoted = false, any = false;
  auto fail = [&](const std::string& what) {
    throw core::Error("csv.malformed", what, core::FileLoc{file, line, col},
                      "the file must be comma-separated with RFC 4180 quoting");
  };
  auto endRow = [&] {
    row.push_back(std::move(field));
    field.clear();
    quoted = false;
    if (table.header.empty()) {
      table.header = std::move(row);
    } else {
      if (row.size() != table.header.size()) {
        line = rowLine;
        col = 1;
        fail(fmt::format("row has {} fields, the header has {}", row.size(), table.header.size()));
      }
      table.rows.push_back(std::move(row));
    }
    row.clear();
    any = false;
  };
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a UTF-8 byte-order mark from spreadsheets
  for (; i < text.size(); ++i) {
    char c = text[i];
    if (inQuotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
          ++col;
        } else {
          inQuotes = false;
        }
      } else {
        field += c;
        if (c == '\n') {
          ++line;
          col = 0;
        }
      }
      ++col;
      continue;
    }
    if (c == '"') {
      if (!field.empty() || quoted) fail("a quote inside an unquoted field");
      inQuotes = quoted = any = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      quoted = false;
      any = true;
    } else if (c == '\r' || c == '\n') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty() || !row.empty()) endRow();
      ++line;
      col = 0;
      rowLine = line;
    } else {
      if (quoted) fail("text after a closing quote");
      field += c;
      any = true;
    }
    ++col;
  }
  if (inQuotes) fail("a quoted field is not closed");
  if (any || !field.empty() || !row.empty()) endRow();
  if (table.header.empty())
    throw core::Error("csv.malformed", "the file is empty", core::FileLoc{file, 1, 1});
  return table;
}

double csvParseNumber(const std::string& field, const std::string& file, std::size_t row,
                      const std::string& column) {
  if (field.empty() || field == kMissing) return kNaN;
  if (field == "inf") return HUGE_VAL;
  if (field == "-inf") return -HUGE_VAL;
  double value = 0;
  auto [end, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
  if (ec != std::errc() || end != field.data() + field.size())
    throw core::Error("csv.bad-number",
                      fmt::format("'{}' in column {} is not a number", field, column),
                      core::FileLoc{file, int(row) + 2, 0},
                      "numbers use a '.' decimal point; missing values are n/a");
  return value;
}

}  // namespace apparatus::analysis
