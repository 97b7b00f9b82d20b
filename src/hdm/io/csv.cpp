#include "hdm/io/csv.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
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

// "LASI_x" -> ("LASI", 0); nullopt unless the name ends in a separator and x/y/z.
std::optional<std::pair<std::string, int>> coordinate_column(std::string_view col) {
  if (col.size() < 3) return std::nullopt;
  const char axis = static_cast<char>(std::tolower(static_cast<unsigned char>(col.back())));
  const char sep = col[col.size() - 2];
  if (axis < 'x' || axis > 'z' || (sep != '_' && sep != '.' && sep != ' ')) return std::nullopt;
  return std::make_pair(std::string(col.substr(0, col.size() - 2)), axis - 'x');
}

}  // namespace

Trial read_csv_text(std::string_view text, const std::string& name, const ReadOptions& options) {
  Trial t;
  t.source_path = name;
  t.diagnostics.set_strict(options.strict);
  t.metadata["format"] = "csv";
  const std::vector<TextLine> lines = split_lines(text);
  std::map<std::string, std::string> meta;
  std::size_t i = 0;
  for (; i < lines.size(); ++i) {
    const std::string_view l = trim_view(lines[i].text);
    if (l.empty()) continue;
    if (l.front() != '#') break;
    const std::string_view body = trim_view(l.substr(1));
    const auto eq = body.find_first_of("=:");
    if (eq == std::string_view::npos) continue;
    meta[std::string(trim_view(body.substr(0, eq)))] = std::string(trim_view(body.substr(eq + 1)));
  }
  if (i >= lines.size())
    fail("{}:1: no header row; a marker CSV starts with a row of column names (frame,time,NAME_x,NAME_y,NAME_z,...)", name);
  const TextLine& header = lines[i];
  char delim = ',';
  if (header.text.find(',') == std::string_view::npos) {
    if (header.text.find(';') != std::string_view::npos)
      delim = ';';
    else if (header.text.find('\t') != std::string_view::npos)
      delim = '\t';
  }
  std::vector<std::string> cols;
  for (auto f : split_fields(header.text, delim)) cols.emplace_back(trim_view(f));
  while (!cols.empty() && cols.back().empty()) cols.pop_back();

  int frame_col = -1, time_col = -1;
  std::vector<std::array<int, 3>> marker_cols;
  MarkerData m;
  std::map<std::string, std::size_t> marker_of;
  for (std::size_t c = 0; c < cols.size(); ++c) {
    const std::string& col = cols[c];
    if (iequals(col, "frame") || iequals(col, "frame#")) {
      frame_col = static_cast<int>(c);
      continue;
    }
    if (iequals(col, "time") || iequals(col, "time_s") || iequals(col, "time (s)")) {
      time_col = static_cast<int>(c);
      continue;
    }
    const auto cc = coordinate_column(col);
    if (!cc) fail("{}:{}: column {} ('{}') is not frame, time or NAME_x/_y/_z", name, header.number, c + 1, col.substr(0, 40));
    auto [it, fresh] = marker_of.emplace(cc->first, marker_cols.size());
    if (fresh) {
      marker_cols.push_back({-1, -1, -1});
      m.labels.push_back(cc->first);
    }
    int& slot = marker_cols[it->second][static_cast<std::size_t>(cc->second)];
    if (slot >= 0)
      fail("{}:{}: column {} ('{}') repeats column {} ('{}'): marker '{}' is given twice; rename one of them", name, header.number, c + 1,
           col, slot + 1, cols[static_cast<std::size_t>(slot)], cc->first);
    slot = static_cast<int>(c);
  }
  for (std::size_t k = 0; k < marker_cols.size(); ++k)
    for (int a = 0; a < 3; ++a)
      if (marker_cols[k][static_cast<std::size_t>(a)] < 0)
        fail("{}:{}: marker '{}' has no {}_{} column; every marker needs _x, _y and _z", name, header.number, m.labels[k], m.labels[k],
             "xyz"[a]);

  std::string units = meta.count("units") ? meta["units"] : "";
  double to_m = 1.0;
  if (units.empty()) {
    units = "m";
    t.diagnostics.info("csv_units", fmt::format("{}: no '# units=' line; taking metres", name));
  } else if (auto f = length_to_m(units)) {
    to_m = *f;
  } else {
    fail("{}: units '{}' are not a length unit; use m, mm or cm", name, units);
  }
  t.metadata["file_units"] = units;

  const std::size_t nm = m.labels.size();
  const std::size_t max_cells = 1000000 + 2 * text.size();  // a full row spends at least 3 bytes per marker
  TimeColumn times;
  std::optional<long long> first_frame;
  std::vector<double> magnitudes;
  std::size_t final_line = lines.size();
  for (std::size_t k = i + 1; k < lines.size(); ++k)
    if (!is_blank(lines[k].text) && trim_view(lines[k].text).front() != '#') final_line = k;
  for (++i; i < lines.size(); ++i) {
    const TextLine& line = lines[i];
    if (is_blank(line.text) || trim_view(line.text).front() == '#') continue;
    auto f = split_fields(line.text, delim);
    while (f.size() > cols.size() && is_blank(f.back())) f.pop_back();
    if (f.size() > cols.size()) fail("{}:{}: {} fields on a row under a header of {} columns", name, line.number, f.size(), cols.size());
    const std::size_t frame = times.times_s().size();
    if (f.size() < cols.size()) {
      // Every column must be there; an empty field between separators is a gap, a missing one is not.
      const std::string what =
          fmt::format("{}:{}: the row has {} of the header's {} fields", name, line.number, f.size(), cols.size());
      if (i != final_line)
        fail("{}; a row must list every column (leave the field empty between separators for a gap); fix or remove the line", what);
      t.diagnostics.warn("csv.truncated", fmt::format("{}: the final row is cut short (was the file truncated?); it is left out", what),
                         static_cast<std::int64_t>(frame), name);
      break;
    }
    if ((frame + 1) * std::max<std::size_t>(nm, 1) > max_cells)
      fail("{}:{}: {} markers x {} rows would need far more memory than a {}-byte file can describe", name, line.number, nm, frame + 1,
           text.size());
    auto get = [&](int c, double& v) {
      v = kNaN;
      if (c < 0 || static_cast<std::size_t>(c) >= f.size()) return FieldKind::kMissing;
      const FieldKind k = parse_field(f[static_cast<std::size_t>(c)], v);
      if (k == FieldKind::kInvalid)
        fail("{}:{}: field {} ('{}', column '{}') is not a number", name, line.number, c + 1,
             trim_view(f[static_cast<std::size_t>(c)]).substr(0, 30), cols[static_cast<std::size_t>(c)]);
      if (k == FieldKind::kMissing) v = kNaN;
      return k;
    };
    if (frame_col >= 0 && !first_frame && static_cast<std::size_t>(frame_col) < f.size()) {
      first_frame = parse_integer(f[static_cast<std::size_t>(frame_col)]);
      if (!first_frame)
        fail("{}:{}: the frame column holds '{}', not a frame number", name, line.number,
             trim_view(f[static_cast<std::size_t>(frame_col)]).substr(0, 30));
    }
    double time = kNaN;
    get(time_col, time);
    times.add(time, line.number, name);
    m.positions_W.resize(m.positions_W.size() + nm, Vec3::Constant(kNaN));
    for (std::size_t k = 0; k < nm; ++k) {
      Vec3 p;
      bool missing = false;
      for (std::size_t a = 0; a < 3; ++a) {
        double v;
        if (get(marker_cols[k][a], v) != FieldKind::kNumber) missing = true;
        p[static_cast<Eigen::Index>(a)] = v;
      }
      // (0, 0, 0) is how many exporters write a gap, as in C3D: no real marker sits at the origin.
      if (missing || p.isZero(0.0)) continue;
      m.positions_W[frame * nm + k] = p * to_m;
      if (magnitudes.size() < 10000) magnitudes.push_back(p.norm() * to_m);
    }
  }
  if (!magnitudes.empty()) {
    std::nth_element(magnitudes.begin(), magnitudes.begin() + static_cast<std::ptrdiff_t>(magnitudes.size() / 2), magnitudes.end());
    const double med = magnitudes[magnitudes.size() / 2];
    if (med > 50.0)
      t.diagnostics.warn(
          "csv_units", fmt::format("{}: markers sit a median {:.3g} m from the origin; are the values in mm? Say '# units=mm'", name, med));
  }

  double rate = 0;
  const std::optional<double> time_rate = times.rate_hz();
  if (meta.count("rate_hz")) {
    if (parse_field(meta["rate_hz"], rate) != FieldKind::kNumber || !(rate > 0))
      fail("{}: rate_hz '{}' is not a positive number", name, meta["rate_hz"]);
    if (time_rate && !times.agrees_with(rate)) {
      t.diagnostics.warn("csv.rate_mismatch",
                         fmt::format("{}: '# rate_hz={}' says {:.6g} Hz but the time column advances at {:.6g} Hz; using the time "
                                     "column's {:.6g} Hz (fix rate_hz or the time column so they agree; --strict refuses the file)",
                                     name, meta["rate_hz"], rate, *time_rate, *time_rate));
      rate = *time_rate;
    }
  } else {
    if (!time_rate) fail("{}: no rate: add a '# rate_hz=...' line or a time column", name);
    rate = *time_rate;
  }
  if (!(rate > 0 && rate <= 1e7)) fail("{}: the rate {} Hz is not a frame rate (it must be between 0 and 10 MHz)", name, rate);
  m.rate_hz = rate;
  if (meta.count("subject_prefix")) m.subject_prefix = meta["subject_prefix"];
  if (first_frame)
    m.first_frame = *first_frame;
  else if (meta.count("first_frame")) {
    if (auto ff = parse_integer(meta["first_frame"])) m.first_frame = *ff;
  }

  std::optional<UpAxis> meta_up;
  if (meta.count("up")) meta_up = parse_up_axis(meta["up"], name + ": the '# up=' line");
  if (meta_up == UpAxis::kAuto) meta_up.reset();
  std::string reason;
  const UpAxis up = resolve_up_axis(options.up, meta_up, &m, UpAxis::kZ, reason);
  t.metadata["up_axis"] = reason;
  if (up == UpAxis::kY) rotate_markers(m, R_world_from_file(up));
  t.markers = std::move(m);
  return t;
}

Trial read_csv(const std::string& path, const ReadOptions& options) {
  return read_csv_text(read_text_file(path), path, options);
}

std::string csv_text(const MarkerData& m, const CsvWriteOptions& options) {
  const auto to_m = length_to_m(options.units);
  if (!to_m) fail("CSV writer: units '{}' are not a length unit; use m, mm or cm", options.units);
  const UpAxis up = options.up == UpAxis::kAuto ? UpAxis::kZ : options.up;
  const Mat3 R_FW = R_world_from_file(up).transpose();
  const double scale = 1.0 / *to_m;
  std::string out = fmt::format("# hdm marker csv\n# units={}\n# rate_hz={}\n# up={}\n# first_frame={}\n", options.units,
                                format_number(m.rate_hz), to_string(up), m.first_frame);
  if (!m.subject_prefix.empty()) out += fmt::format("# subject_prefix={}\n", m.subject_prefix);
  out += "frame,time_s";
  for (const auto& l : m.labels) {
    if (l.find_first_of(",\n\r") != std::string::npos) fail("CSV writer: marker label '{}' contains a comma or a line break", l);
    out += fmt::format(",{0}_x,{0}_y,{0}_z", l);
  }
  out += '\n';
  for (int f = 0; f < m.frames(); ++f) {
    out += fmt::format("{},{}", m.first_frame + f, format_number(m.time_s(f)));
    for (int k = 0; k < m.markers(); ++k) {
      const Vec3& p = m.at(f, k);
      if (!p.allFinite()) {
        out += ",,,";
        continue;
      }
      const Vec3 q = R_FW * p * scale;
      out += fmt::format(",{},{},{}", format_number(q.x()), format_number(q.y()), format_number(q.z()));
    }
    out += '\n';
  }
  return out;
}

void write_csv(const std::string& path, const MarkerData& markers, const CsvWriteOptions& options) {
  write_text_file(path, csv_text(markers, options));
}

}  // namespace hdm
