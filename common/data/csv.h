// CSV lines as data.csv uses them: comma-separated fields, a field that contains a comma,
// a double quote or a line break is enclosed in double quotes with inner quotes doubled
// (RFC 4180). Lines end in "\n" or "\r\n".
//
// Thread-safety: pure functions.
#ifndef FEDEC_COMMON_DATA_CSV_H_
#define FEDEC_COMMON_DATA_CSV_H_

#include <string>
#include <string_view>
#include <vector>

#include "common/base/statusor.h"

namespace fedec::data {

// Splits one line (without its line ending) into fields. Errors: an unterminated quote,
// or characters after a closing quote other than a comma.
StatusOr<std::vector<std::string>> ParseCsvLine(std::string_view line);

// Joins fields into one line (no line ending), quoting those that need it.
std::string FormatCsvLine(const std::vector<std::string>& fields);

// Splits a whole file into lines, dropping "\r" before "\n" and a final empty line.
std::vector<std::string_view> SplitLines(std::string_view text);

}  // namespace fedec::data

#endif  // FEDEC_COMMON_DATA_CSV_H_
