#pragma once
// Any TimeSeriesTable as CSV: a header row "time_s,<column>[_<unit>]..." then one row per sample;
// NaN is written as an empty field so spreadsheet tools show a gap.
#include <string>

#include "hdm/io/motion_data.h"

namespace hdm {

std::string table_csv_text(const TimeSeriesTable& table);
void write_table_csv(const std::string& path, const TimeSeriesTable& table);

}  // namespace hdm
