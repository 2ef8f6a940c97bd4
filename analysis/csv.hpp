// CSV as RFC 4180 describes it: comma-separated, fields with a comma, quote or line break in
// double quotes (a quote inside doubled), rows ended by "\n" when written; "\r\n" and a missing
// final line break are accepted when read. Missing values are written "n/a" (the BIDS
// convention; pandas reads it as NaN, R with na.strings = "n/a"). Numbers are written in the
// shortest form that reads back to the same double.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace apparatus::analysis {

inline constexpr const char* kMissing = "n/a";

std::string csvField(std::string_view text);       // quoted when needed
std::string csvNumber(double value);               // shortest round-trip; NaN -> "n/a"
std::string csvRow(const std::vector<std::string>& fields);  // joined, escaped, with "\n"

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  // each as long as the header

  // Column index by name, or -1.
  int column(const std::string& name) const;
};

// Parses `text`; `file` names it in errors. Throws Error("csv.malformed") with line:column
// for an unterminated quote, text after a closing quote, or a row whose field count differs
// from the header's.
CsvTable parseCsv(std::string_view text, const std::string& file);

// A field as a number: "n/a" and "" give NaN; anything else must parse fully or it throws
// Error("csv.bad-number") naming the file, row and column.
double csvParseNumber(const std::string& field, const std::string& file, std::size_t row,
                      const std::string& column);

}  // namespace apparatus::analysis
