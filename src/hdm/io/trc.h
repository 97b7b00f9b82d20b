#pragma once
// TRC marker files (Motion Analysis' format, as OpenSim writes and reads it; docs/io.md, "TRC").
//
// Reading is forgiving where files in the wild differ and strict where a value would be wrong:
// tab-separated fields (whitespace when a line has no tab), names with spaces, blank fields and NaN of
// any spelling for missing markers, E-notation, CRLF/LF/CR line endings, header counts that disagree
// with the names and rows actually present (the names and rows win; the difference is a diagnostic).
// A field that is neither a number nor a missing value is an hdm::Error naming the file, line and
// field. Units come from the header's Units (mm, m, cm, in); the up axis per axes.h (TRC's convention
// is OpenSim's y up).
#include <string>
#include <string_view>

#include "hdm/io/motion_data.h"
#include "hdm/io/trial_io.h"

namespace hdm {

Trial read_trc_text(std::string_view text, const std::string& name, const ReadOptions& options = {});
Trial read_trc(const std::string& path, const ReadOptions& options = {});

struct TrcWriteOptions {
  UpAxis up = UpAxis::kY;    // the file's vertical axis (kY: OpenSim's convention; kAuto means kY)
  std::string units = "mm";  // mm, m or cm
};

// OpenSim-style TRC: tab-separated, header as OpenSim writes it, times from 0 at the first frame,
// Frame# from MarkerData::first_frame, missing markers as NaN, values with 9 significant digits.
std::string trc_text(const MarkerData& markers, const std::string& file_name, const TrcWriteOptions& options = {});
void write_trc(const std::string& path, const MarkerData& markers, const TrcWriteOptions& options = {});

}  // namespace hdm
