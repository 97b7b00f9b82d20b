#include "hdm/io/table_csv.h"

#include <fmt/format.h>

#include <cmath>

#include "hdm/core/file_util.h"

namespace hdm {

std::string table_csv_text(const TimeSeriesTable& table) {
  std::string out = "time_s";
  for (int c = 0; c < table.cols(); ++c) {
    const std::string& unit = static_cast<std::size_t>(c) < table.units.size() ? table.units[static_cast<std::size_t>(c)] : std::string();
    out += "," + table.columns[static_cast<std::size_t>(c)];
    if (!unit.empty() && !table.columns[static_cast<std::size_t>(c)].ends_with("_" + unit)) out += "_" + unit;
  }
  out += "\n";
  for (int r = 0; r < table.rows(); ++r) {
    out += fmt::format("{:.9g}", table.time_s[static_cast<std::size_t>(r)]);
    for (int c = 0; c < table.cols(); ++c) {
      const double v = table.values(r, c);
      out += std::isfinite(v) ? fmt::format(",{:.9g}", v) : std::string(",");
    }
    out += "\n";
  }
  return out;
}

void write_table_csv(const std::string& path, const TimeSeriesTable& table) { write_text_file(path, table_csv_text(table)); }

}  // namespace hdm
