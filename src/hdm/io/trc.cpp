#include "hdm/io/trc.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/axes.h"
#include "hdm/io/text_fields.h"
#include "hdm/io/time_column.h"
#include "hdm/io/units.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A data or name line's fields: tab-separated when the line has a tab before its trailing blanks
// (empty fields between tabs are gaps), else runs of whitespace (a space-separated row may end in a
// stray tab).
std::vector<std::string_view> fields_of(std::string_view line) {
  const std::size_t end = line.find_last_not_of(" \t");
  const std::string_view body = end == std::string_view::npos ? std::string_view() : line.substr(0, end + 1);
  if (body.find('\t') != std::string_view::npos) return split_fields(line, '\t');
  return split_whitespace(line);
}

// A header line's fields (lines 2 and 3, keys and values). Tabs when every tab field is free of inner
// blanks, otherwise runs of spaces and tabs, as OpenSim reads them; trailing blank fields dropped.
std::vector<std::string_view> header_fields(std::string_view line) {
  std::vector<std::string_view> f;
  if (line.find('\t') != std::string_view::npos) {
    f = split_fields(line, '\t');
    for (auto& x : f) x = trim_view(x);
    const bool clean = std::none_of(f.begin(), f.end(), [](std::string_view x) { return x.find_first_of(" \t") != std::string_view::npos; });
    if (!clean) f = split_whitespace(line);
  } else {
    f = split_whitespace(line);
  }
  while (!f.empty() && f.back().empty()) f.pop_back();
  return f;
}

// Line 1: "PathFileType" then the version, the format and the file name, separated by tabs or spaces.
void check_first_line(const TextLine& line, const std::string& name) {
  const auto f = split_whitespace(line.text);
  std::string_view first = f.empty() ? std::string_view() : f[0];
  if (first.size() >= 3 && static_cast<unsigned char>(first[0]) == 0xEF && static_cast<unsigned char>(first[1]) == 0xBB &&
      static_cast<unsigned char>(first[2]) == 0xBF)
    first.remove_prefix(3);  // a UTF-8 byte order mark
  if (!iequals(first, "PathFileType"))
    fail("{}:1: expected 'PathFileType' at the start of a TRC file, found '{}'; is this a TRC file?", name,
         trim_view(line.text).substr(0, 40));
}

// The marker names must differ: two columns with one name cannot both be that marker.
void check_unique_names(const std::vector<std::string>& names, const std::string& name) {
  std::map<std::string, std::size_t> seen;
  for (std::size_t k = 0; k < names.size(); ++k) {
    auto [it, fresh] = seen.emplace(names[k], k);
    if (!fresh)
      fail("{}:4: the marker label '{}' is given twice, to columns {}-{} (marker {}) and {}-{} (marker {}); rename one of them", name,
           names[k], 3 + 3 * it->second, 5 + 3 * it->second, it->second + 1, 3 + 3 * k, 5 + 3 * k, k + 1);
  }
}

// The index of the last line holding a data row (a non-blank line at or after `first`).
std::size_t last_data_line(const std::vector<TextLine>& lines, std::size_t first) {
  std::size_t last = lines.size();
  for (std::size_t li = first; li < lines.size(); ++li)
    if (!is_blank(lines[li].text)) last = li;
  return last;
}

}  // namespace

Trial read_trc_text(std::string_view text, const std::string& name, const ReadOptions& options) {
  Trial t;
  t.source_path = name;
  t.diagnostics.set_strict(options.strict);
  t.metadata["format"] = "trc";
  const std::vector<TextLine> lines = split_lines(text);
  if (lines.empty() || is_blank(text)) fail("{}:1: the file is empty; a TRC file starts with a 'PathFileType' line", name);
  check_first_line(lines[0], name);
  if (lines.size() < 4) fail("{}:{}: the file ends inside the 5-line TRC header", name, lines.back().number);

  // Lines 2 and 3: header keys and their values, aligned by field.
  std::map<std::string, std::string> header;
  {
    const auto keys = header_fields(lines[1].text);
    const auto values = header_fields(lines[2].text);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      const std::string k(trim_view(keys[i]));
      if (k.empty()) continue;
      header[k] = i < values.size() ? std::string(trim_view(values[i])) : std::string();
    }
  }
  auto header_number = [&](const char* key) -> std::optional<double> {
    auto it = header.find(key);
    double v = 0;
    if (it == header.end() || parse_field(it->second, v) != FieldKind::kNumber) return std::nullopt;
    return v;
  };
  for (const auto& [k, val] : header) t.metadata["trc_" + k] = val;

  double rate = header_number("DataRate").value_or(0.0);
  const char* rate_key = "DataRate";
  if (!(rate > 0)) {
    rate = header_number("CameraRate").value_or(0.0);
    rate_key = "CameraRate";
  }

  std::string units = header.count("Units") ? header["Units"] : "";
  double to_m = 1e-3;
  if (auto f = length_to_m(units)) {
    to_m = *f;
  } else {
    t.diagnostics.warn("trc_units", fmt::format("{}:3: Units is '{}', not a length unit (mm, m, cm, in); assuming mm", name, units));
    units = "mm";
  }
  t.metadata["file_units"] = units;

  // Line 4: Frame# Time and the marker names (non-empty fields; names may contain spaces).
  const auto name_fields = fields_of(lines[3].text);
  if (name_fields.empty() || !iequals(trim_view(name_fields[0]), "Frame#"))
    fail("{}:4: expected the 'Frame#  Time  names...' line, found '{}'", name, trim_view(lines[3].text).substr(0, 40));
  std::vector<std::string> names;
  for (std::size_t i = 2; i < name_fields.size(); ++i) {
    const std::string_view n = trim_view(name_fields[i]);
    if (!n.empty()) names.emplace_back(n);
  }
  std::size_t first_data = 4;
  if (lines.size() > 4) {
    // Line 5 names the coordinates (X1 Y1 Z1 ...); its highest index is another count of markers.
    const auto coord = fields_of(lines[4].text);
    const bool is_coordinate_line = std::any_of(coord.begin(), coord.end(), [](std::string_view f) {
      f = trim_view(f);
      return !f.empty() && (f[0] == 'X' || f[0] == 'x');
    });
    if (is_coordinate_line) {
      first_data = 5;
      // Count the X<n> fields rather than trusting the largest n, so a short line cannot claim a
      // million markers.
      std::size_t coordinates = 0;
      for (auto f : coord) {
        f = trim_view(f);
        if (f.size() > 1 && (f[0] == 'X' || f[0] == 'x') && parse_integer(f.substr(1))) ++coordinates;
      }
      if (coordinates > names.size()) {
        t.diagnostics.info("trc_unnamed_markers", fmt::format("{}:5: the coordinate line counts {} markers but line 4 names {}; the "
                                                              "unnamed ones are called Marker<n>",
                                                              name, coordinates, names.size()));
        for (std::size_t k = names.size(); k < coordinates; ++k) names.push_back(fmt::format("Marker{}", k + 1));
      }
    }
  }
  check_unique_names(names, name);
  if (auto n = header_number("NumMarkers"); n && *n != static_cast<double>(names.size()))
    t.diagnostics.info("trc_header_markers", fmt::format("{}:3: NumMarkers is {} but {} markers are named; reading the {} named", name, *n,
                                                         names.size(), names.size()));

  MarkerData m;
  m.labels = names;
  const std::size_t nm = names.size();
  const std::size_t row_fields = 2 + 3 * nm;
  const std::size_t max_cells = 1000000 + 2 * text.size();  // a full row spends at least 3 bytes per marker
  const std::size_t final_line = last_data_line(lines, first_data);
  TimeColumn times;
  bool warned_extra = false;
  std::optional<long long> first_frame_number;
  for (std::size_t li = first_data; li < lines.size(); ++li) {
    const TextLine& line = lines[li];
    if (is_blank(line.text)) continue;
    const auto f = fields_of(line.text);
    const std::size_t frame = times.times_s().size();
    if ((frame + 1) * std::max<std::size_t>(nm, 1) > max_cells)
      fail("{}:{}: {} markers x {} rows would need far more memory than a {}-byte file can describe; the header is corrupt", name,
           line.number, nm, frame + 1, text.size());
    if (f.size() < row_fields) {
      // Every column must be there; an empty field between tabs is a gap, a missing one is not.
      const std::string what = fmt::format("{}:{}: the row has {} of the {} fields the header's {} markers need (Frame#, Time, X Y Z per marker)",
                                           name, line.number, f.size(), row_fields, nm);
      if (li != final_line)
        fail("{}; a row must list every column (write NaN or leave the field empty between tabs for a gap); fix or remove the line", what);
      t.diagnostics.warn("trc.truncated", fmt::format("{}: the final row is cut short (was the file truncated?); it is left out", what),
                         static_cast<std::int64_t>(frame), name);
      break;
    }
    auto frame_no = parse_integer(f[0]);
    if (!frame_no) fail("{}:{}: field 1 ('{}') is not a frame number", name, line.number, trim_view(f[0]).substr(0, 30));
    if (!first_frame_number) first_frame_number = frame_no;
    double time = kNaN;
    const FieldKind tk = parse_field(f[1], time);
    if (tk == FieldKind::kInvalid) fail("{}:{}: field 2 ('{}') is not a time", name, line.number, trim_view(f[1]).substr(0, 30));
    if (tk == FieldKind::kMissing) time = kNaN;
    times.add(time, line.number, name);
    m.positions_W.resize(m.positions_W.size() + nm, Vec3::Constant(kNaN));
    for (std::size_t k = 0; k < nm; ++k) {
      Vec3 p;
      bool missing = false;
      for (std::size_t c = 0; c < 3; ++c) {
        const std::size_t fi = 2 + 3 * k + c;
        double v = kNaN;
        const FieldKind kind = parse_field(f[fi], v);
        if (kind == FieldKind::kInvalid)
          fail("{}:{}: field {} ('{}', {} of marker '{}') is neither a number nor a missing value", name, line.number, fi + 1,
               trim_view(f[fi]).substr(0, 30), "XYZ"[c], names[k]);
        if (kind == FieldKind::kMissing) missing = true;
        p[static_cast<Eigen::Index>(c)] = v;
      }
      // (0, 0, 0) is how many exporters write a gap, as in C3D: no real marker sits at the origin.
      if (!missing && !p.isZero(0.0)) m.positions_W[frame * nm + k] = p * to_m;
    }
    if (!warned_extra && f.size() > row_fields) {
      for (std::size_t fi = row_fields; fi < f.size(); ++fi) {
        double v = 0;
        const FieldKind kind = parse_field(f[fi], v);
        if (kind == FieldKind::kMissing) continue;
        if (kind == FieldKind::kInvalid)
          fail("{}:{}: field {} ('{}') after the last named marker is not a number", name, line.number, fi + 1,
               trim_view(f[fi]).substr(0, 30));
        t.diagnostics.info("trc_extra_columns", fmt::format("{}:{}: values beyond the {} named markers (unnamed trajectories) are ignored",
                                                            name, line.number, nm));
        warned_extra = true;
        break;
      }
    }
  }
  const int frames = static_cast<int>(times.times_s().size());
  if (auto n = header_number("NumFrames"); n && *n != frames)
    t.diagnostics.info("trc_header_frames",
                       fmt::format("{}:3: NumFrames is {} but the file has {} rows; reading {}", name, *n, frames, frames));

  const std::optional<double> time_rate = times.rate_hz();
  if (!(rate > 0) || !std::isfinite(rate)) {
    // No usable DataRate: derive it from the time column.
    if (!time_rate) fail("{}:3: DataRate is missing or not positive and the time column cannot tell the rate; add DataRate", name);
    rate = *time_rate;
    t.diagnostics.warn("trc_rate", fmt::format("{}:3: DataRate is missing or not positive; {:.6g} Hz from the time column", name, rate));
  } else if (time_rate && !times.agrees_with(rate)) {
    // The rows' own times win over the header (a downsampled table keeps the capture's DataRate).
    t.diagnostics.warn("trc.rate_mismatch",
                       fmt::format("{}:3: {} is {:.6g} Hz but the time column advances at {:.6g} Hz; using the time column's {:.6g} Hz "
                                   "(fix {} or the Time column so they agree; --strict refuses the file)",
                                   name, rate_key, rate, *time_rate, *time_rate, rate_key));
    rate = *time_rate;
  }
  if (!(rate > 0 && rate <= 1e7)) fail("{}:3: the rate {} Hz is not a frame rate (it must be between 0 and 10 MHz)", name, rate);
  m.rate_hz = rate;
  if (first_frame_number)
    m.first_frame = *first_frame_number;
  else if (auto s = header_number("OrigDataStartFrame"); s && *s >= 0 && *s < 1e12)
    m.first_frame = static_cast<std::int64_t>(*s);

  std::string reason;
  const UpAxis up = resolve_up_axis(options.up, std::nullopt, &m, UpAxis::kY, reason);
  t.metadata["up_axis"] = reason;
  if (up == UpAxis::kY) rotate_markers(m, R_world_from_file(up));
  t.markers = std::move(m);
  return t;
}

Trial read_trc(const std::string& path, const ReadOptions& options) {
  return read_trc_text(read_text_file(path), path, options);
}

std::string trc_text(const MarkerData& m, const std::string& file_name, const TrcWriteOptions& options) {
  const auto to_m = length_to_m(options.units);
  if (!to_m) fail("TRC writer: units '{}' are not a length unit; use mm, m or cm", options.units);
  const double scale = 1.0 / *to_m;
  const Mat3 R_FW = R_world_from_file(options.up == UpAxis::kAuto ? UpAxis::kY : options.up).transpose();
  const int frames = m.frames(), nm = m.markers();
  std::string out;
  out.reserve(static_cast<std::size_t>(frames) * static_cast<std::size_t>(nm) * 30 + 1000);
  out += fmt::format("PathFileType\t4\t(X/Y/Z)\t{}\n", file_name);
  out += "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n";
  const std::string rate = format_number(m.rate_hz);
  out += fmt::format("{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n", rate, rate, frames, nm, options.units, rate, m.first_frame, frames);
  out += "Frame#\tTime";
  for (const auto& l : m.labels) {
    if (l.find_first_of("\t\r\n") != std::string::npos) fail("TRC writer: marker label '{}' contains a tab or a line break", l);
    out += "\t" + l + "\t\t";
  }
  out += "\n\t";
  for (int k = 1; k <= nm; ++k) out += fmt::format("\tX{}\tY{}\tZ{}", k, k, k);
  out += "\n\n";
  for (int f = 0; f < frames; ++f) {
    out += fmt::format("{}\t{}", m.first_frame + f, format_number(m.time_s(f)));
    for (int k = 0; k < nm; ++k) {
      const Vec3& p = m.at(f, k);
      if (!p.allFinite()) {
        out += "\tNaN\tNaN\tNaN";
        continue;
      }
      const Vec3 q = R_FW * p * scale;
      out += fmt::format("\t{}\t{}\t{}", format_number(q.x()), format_number(q.y()), format_number(q.z()));
    }
    out += '\n';
  }
  return out;
}

void write_trc(const std::string& path, const MarkerData& markers, const TrcWriteOptions& options) {
  write_text_file(path, trc_text(markers, std::filesystem::path(path).filename().string(), options));
}

}  // namespace hdm
