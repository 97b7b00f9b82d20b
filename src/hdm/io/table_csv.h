#pragma once
// Any TimeSeriesTable as CSV: a header row "time_s,<column>[_<unit>]..." then one row per sample;
// NaN is written as an empty field so spreadsheet tools show a gap.
#include <string>
#include <vector>

#include "hdm/io/motion_data.h"

namespace hdm {

std::string table_csv_text(const TimeSeriesTable& table);
void write_table_csv(const std::string& path, const TimeSeriesTable& table);
// The reverse: a table written so (its columns keep their unit suffixes; empty fields are NaN). Throws
// hdm::Error naming the file for a row whose cells do not match the header.
TimeSeriesTable read_table_csv(const std::string& path);
// The fields of one CSV line, split at every comma (hdm's CSVs quote nothing).
std::vector<std::string> split_csv_fields(const std::string& line);
// A field as a number: NaN when empty or not a number.
double csv_number(const std::string& field);

}  // namespace hdm
