#pragma once
// Marker CSV: one row per frame, columns name_x,name_y,name_z (docs/io.md, "CSV").
//
//   # hdm marker csv
//   # units=m
//   # rate_hz=120
//   # up=z
//   # first_frame=1
//   frame,time_s,LFHD_x,LFHD_y,LFHD_z,RFHD_x,...
//   1,0,0.1234,...
//
// '#' lines before the header row hold key=value metadata (all optional). An optional `frame` column
// gives the first frame number, an optional `time`/`time_s` column the rate when no rate_hz is given.
// Marker columns end in _x, _y, _z (or .x / X; any case); each marker needs all three. Fields may be
// separated by commas, semicolons or tabs (whichever the header row uses); blank and NaN fields are
// missing. Units default to metres (with a diagnostic when the file does not say so), the up axis to
// z (the project's own frame), following axes.h. Axes are never swapped: x, y, z stay x, y, z unless
// a y-up file is rotated by the proper rotation of axes.h.
#include <string>
#include <string_view>

#include "hdm/io/motion_data.h"
#include "hdm/io/trial_io.h"

namespace hdm {

Trial read_csv_text(std::string_view text, const std::string& name, const ReadOptions& options = {});
Trial read_csv(const std::string& path, const ReadOptions& options = {});

struct CsvWriteOptions {
  UpAxis up = UpAxis::kZ;   // kAuto means kZ
  std::string units = "m";  // m, mm or cm
};
std::string csv_text(const MarkerData& markers, const CsvWriteOptions& options = {});
void write_csv(const std::string& path, const MarkerData& markers, const CsvWriteOptions& options = {});

}  // namespace hdm
