#include "hdm/io/table_csv.h"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <sstream>

#include "hdm/core/error.h"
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

std::vector<std::string> split_csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t at = 0;
  for (auto comma = line.find(','); comma != std::string::npos; comma = line.find(',', at)) {
    out.push_back(line.substr(at, comma - at));
    at = comma + 1;
  }
  out.push_back(line.substr(at));
  return out;
}

double csv_number(const std::string& field) {
  if (field.empty()) return std::numeric_limits<double>::quiet_NaN();
  try {
    return std::stod(field);
  } catch (const std::exception&) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

TimeSeriesTable read_table_csv(const std::string& path) {
  std::istringstream in(read_text_file(path));
  std::string line;
  TimeSeriesTable t;
  if (!std::getline(in, line)) return t;
  const auto header = split_csv_fields(line);
  t.columns.assign(header.begin() + 1, header.end());
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto cells = split_csv_fields(line);
    if (cells.size() != header.size()) fail("{}: a row has {} cells where the header has {}", path, cells.size(), header.size());
    t.time_s.push_back(csv_number(cells[0]));
    std::vector<double> row;
    for (std::size_t c = 1; c < cells.size(); ++c) row.push_back(csv_number(cells[c]));
    rows.push_back(std::move(row));
  }
  t.values.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(t.columns.size()));
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < t.columns.size(); ++c) t.values(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = rows[r][c];
  return t;
}

}  // namespace hdm
