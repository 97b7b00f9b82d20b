#pragma once
// Shared pieces of the text readers (TRC, MOT/STO, CSV): lines with any line ending, fields, numbers
// with every missing-value spelling the wild produces, and the number format the text writers use.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hdm {

struct TextLine {
  std::string_view text;  // without the line ending
  int number = 0;         // 1-based
};

// Splits on "\n", "\r\n" and a lone "\r"; a final line without an ending is kept.
std::vector<TextLine> split_lines(std::string_view text);

// Splits on `delimiter` (every occurrence counts: "a\t\tb" has an empty middle field).
std::vector<std::string_view> split_fields(std::string_view line, char delimiter);
// Splits on runs of spaces and tabs (no empty fields).
std::vector<std::string_view> split_whitespace(std::string_view line);

std::string_view trim_view(std::string_view s);
bool is_blank(std::string_view s);
bool iequals(std::string_view a, std::string_view b);

enum class FieldKind { kNumber, kMissing, kInvalid };
// Parses one numeric field: a decimal or E-notation number (leading '+' allowed, surrounding blanks
// ignored) is kNumber; an empty field or a NaN in any spelling ("NaN", "nan", "NAN", "-nan(ind)",
// "1.#QNAN", "#N/A") or an infinity is kMissing; anything else is kInvalid.
FieldKind parse_field(std::string_view field, double& value);

// Parses an integer field (for frame numbers); nullopt unless the whole field is an integer, which
// may be written as a float with a zero fraction ("12.0").
std::optional<long long> parse_integer(std::string_view field);

// The text writers' number format: 9 significant digits, which reproduces any 32-bit float exactly
// after a unit conversion and is within 5e-9 relative of any double. NaN is written as "NaN".
std::string format_number(double v);

}  // namespace hdm
