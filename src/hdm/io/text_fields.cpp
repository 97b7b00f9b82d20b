#include "hdm/io/text_fields.h"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace hdm {

std::vector<TextLine> split_lines(std::string_view text) {
  std::vector<TextLine> lines;
  std::size_t start = 0;
  int number = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c != '\n' && c != '\r') continue;
    lines.push_back({text.substr(start, i - start), number++});
    if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    start = i + 1;
  }
  if (start < text.size()) lines.push_back({text.substr(start), number});
  return lines;
}

std::vector<std::string_view> split_fields(std::string_view line, char delimiter) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= line.size(); ++i) {
    if (i == line.size() || line[i] == delimiter) {
      out.push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  return out;
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

std::string_view trim_view(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

bool is_blank(std::string_view s) {
  return trim_view(s).empty();
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  return true;
}

namespace {

bool istarts_with(std::string_view s, std::string_view p) {
  return s.size() >= p.size() && iequals(s.substr(0, p.size()), p);
}

bool is_missing_spelling(std::string_view s) {
  if (!s.empty() && (s[0] == '-' || s[0] == '+')) s.remove_prefix(1);
  if (istarts_with(s, "nan")) {
    const std::string_view rest = s.substr(3);
    return rest.empty() || (rest.front() == '(' && rest.back() == ')');
  }
  if (iequals(s, "inf") || iequals(s, "infinity")) return true;
  // MSVC's "1.#QNAN", "1.#IND", "1.#INF" and spreadsheets' "#N/A".
  if (istarts_with(s, "1.#")) return true;
  return iequals(s, "#N/A") || iequals(s, "N/A") || iequals(s, "NA");
}

}  // namespace

FieldKind parse_field(std::string_view field, double& value) {
  std::string_view s = trim_view(field);
  if (s.empty()) return FieldKind::kMissing;
  if (is_missing_spelling(s)) return FieldKind::kMissing;
  std::string_view num = s;
  const bool plus = num.front() == '+';
  if (plus) num.remove_prefix(1);
  if (num.empty() || (plus && (num.front() == '+' || num.front() == '-'))) return FieldKind::kInvalid;
  const char* end = num.data() + num.size();
  const auto [ptr, ec] = std::from_chars(num.data(), end, value, std::chars_format::general);
  if (ptr != end) return FieldKind::kInvalid;
  if (ec == std::errc::result_out_of_range) {
    // Too large is an infinity (missing); too small is zero (or a denormal).
    value = std::strtod(std::string(num).c_str(), nullptr);
    return std::isfinite(value) ? FieldKind::kNumber : FieldKind::kMissing;
  }
  if (ec != std::errc()) return FieldKind::kInvalid;
  if (!std::isfinite(value)) return FieldKind::kMissing;
  return FieldKind::kNumber;
}

std::optional<long long> parse_integer(std::string_view field) {
  std::string_view s = trim_view(field);
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  long long v = 0;
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, v);
  if (ec == std::errc() && ptr == end) return v;
  double d = 0;
  if (parse_field(s, d) == FieldKind::kNumber && std::floor(d) == d && std::abs(d) < 9.0e15) return static_cast<long long>(d);
  return std::nullopt;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "NaN";
  return fmt::format("{:.9g}", v);
}

}  // namespace hdm
