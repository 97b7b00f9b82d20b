#include "hdm/io/sto.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/text_fields.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::string_view> fields_of(std::string_view line) {
  if (line.find('\t') != std::string_view::npos) return split_fields(line, '\t');
  return split_whitespace(line);
}

std::optional<UpAxis> up_from_metadata(const TimeSeriesTable& t) {
  auto it = t.metadata.find("up");
  if (it == t.metadata.end()) return std::nullopt;
  if (iequals(it->second, "y")) return UpAxis::kY;
  if (iequals(it->second, "z")) return UpAxis::kZ;
  return std::nullopt;
}

}  // namespace

TimeSeriesTable read_sto_text(std::string_view text, const std::string& name) {
  const std::vector<TextLine> lines = split_lines(text);
  TimeSeriesTable t;
  std::size_t i = 0;
  bool ended = false;
  for (; i < lines.size(); ++i) {
    const std::string_view l = trim_view(lines[i].text);
    if (iequals(l, "endheader")) {
      ended = true;
      ++i;
      break;
    }
    if (l.empty()) continue;
    const auto eq = l.find('=');
    if (eq != std::string_view::npos) {
      t.metadata[std::string(trim_view(l.substr(0, eq)))] = std::string(trim_view(l.substr(eq + 1)));
      continue;
    }
    const auto sp = l.find_first_of(" \t");
    if (sp == std::string_view::npos)
      t.metadata[i == 0 ? "name" : std::string(l)] = i == 0 ? std::string(l) : "";
    else
      t.metadata[std::string(l.substr(0, sp))] = std::string(trim_view(l.substr(sp)));
  }
  if (!ended)
    fail("{}:{}: no 'endheader' line; an OpenSim .mot/.sto file has a header ending with 'endheader'", name,
         lines.empty() ? 1 : lines.back().number);
  if (auto it = t.metadata.find("inDegrees"); it != t.metadata.end()) {
    t.in_degrees = iequals(it->second, "yes");
  } else {
    // Old SIMM motion files have no inDegrees key; their angles are in degrees.
    for (std::size_t k = 0; k < i; ++k)
      if (trim_view(lines[k].text).starts_with("# SIMM Motion File Header")) t.in_degrees = true;
  }
  while (i < lines.size() && is_blank(lines[i].text)) ++i;
  if (i >= lines.size())
    fail("{}:{}: the file ends after 'endheader'; the column labels are missing", name, lines.empty() ? 1 : lines.back().number);

  std::vector<std::string> labels;
  for (auto f : fields_of(lines[i].text)) labels.emplace_back(trim_view(f));
  while (!labels.empty() && labels.back().empty()) labels.pop_back();
  if (labels.empty()) fail("{}:{}: the column label line is empty", name, lines[i].number);
  for (std::size_t c = 0; c < labels.size(); ++c)
    if (labels[c].empty()) fail("{}:{}: column {} has no label", name, lines[i].number, c + 1);
  t.metadata["time_column"] = labels[0];
  t.columns.assign(labels.begin() + 1, labels.end());
  t.units.assign(t.columns.size(), "");
  const std::size_t ncols = labels.size();
  ++i;

  std::vector<double> cells;
  for (; i < lines.size(); ++i) {
    if (is_blank(lines[i].text)) continue;
    auto f = fields_of(lines[i].text);
    while (f.size() > ncols && is_blank(f.back())) f.pop_back();
    if (f.size() != ncols)
      fail("{}:{}: {} values on a row of a table with {} columns (time and {} labelled columns)", name, lines[i].number, f.size(), ncols,
           ncols - 1);
    for (std::size_t c = 0; c < ncols; ++c) {
      double v = kNaN;
      const FieldKind k = parse_field(f[c], v);
      if (k == FieldKind::kInvalid)
        fail("{}:{}: field {} ('{}', column '{}') is not a number", name, lines[i].number, c + 1, trim_view(f[c]).substr(0, 30), labels[c]);
      if (k == FieldKind::kMissing) v = kNaN;
      if (c == 0)
        t.time_s.push_back(v);
      else
        cells.push_back(v);
    }
  }
  const auto rows = static_cast<Eigen::Index>(t.time_s.size());
  t.values.resize(rows, static_cast<Eigen::Index>(ncols - 1));
  for (Eigen::Index r = 0; r < rows; ++r)
    for (Eigen::Index c = 0; c < static_cast<Eigen::Index>(ncols - 1); ++c)
      t.values(r, c) = cells[static_cast<std::size_t>(r) * (ncols - 1) + static_cast<std::size_t>(c)];
  return t;
}

TimeSeriesTable read_sto(const std::string& path) {
  return read_sto_text(read_text_file(path), path);
}

std::string sto_text(const TimeSeriesTable& t, const std::string& name) {
  std::string out;
  out += name + "\n";
  out += "version=1\n";
  out += fmt::format("nRows={}\n", t.rows());
  out += fmt::format("nColumns={}\n", t.cols() + 1);
  out += fmt::format("inDegrees={}\n", t.in_degrees ? "yes" : "no");
  for (const auto& [k, v] : t.metadata) {
    if (k == "version" || k == "nRows" || k == "nColumns" || k == "inDegrees" || k == "name" || k == "time_column") continue;
    if (k.find_first_of("=\n\r") != std::string::npos || v.find_first_of("\n\r") != std::string::npos) continue;
    out += fmt::format("{}={}\n", k, v);
  }
  out += "endheader\n";
  out += "time";
  for (const auto& c : t.columns) out += "\t" + c;
  out += "\n";
  for (int r = 0; r < t.rows(); ++r) {
    out += format_number(t.time_s[static_cast<std::size_t>(r)]);
    for (int c = 0; c < t.cols(); ++c) out += "\t" + format_number(t.values(r, c));
    out += "\n";
  }
  return out;
}

void write_sto(const std::string& path, const TimeSeriesTable& table) {
  write_text_file(path, sto_text(table, std::filesystem::path(path).filename().string()));
}

TimeSeriesTable grf_table(const std::vector<ForcePlate>& plates, UpAxis up, double min_force_n) {
  if (up == UpAxis::kAuto) up = UpAxis::kY;
  const Mat3 R_FW = R_world_from_file(up).transpose();
  TimeSeriesTable t;
  t.metadata["up"] = to_string(up);
  if (plates.empty()) return t;
  const int n = plates.front().samples();
  const double rate = plates.front().rate_hz;
  for (std::size_t i = 0; i < plates.size(); ++i)
    if (plates[i].samples() != n || plates[i].rate_hz != rate)
      fail("GRF writer: force plate {} has {} samples at {} Hz, plate 1 has {} at {} Hz; they must match", i + 1, plates[i].samples(),
           plates[i].rate_hz, n, rate);
  if (!(rate > 0)) fail("GRF writer: the force plates' rate is {} Hz; it must be positive", rate);
  t.metadata["DataRate"] = format_number(rate);
  for (std::size_t i = 1; i <= plates.size(); ++i) {
    for (const char* c : {"vx", "vy", "vz", "px", "py", "pz"}) {
      t.columns.push_back(fmt::format("ground_force_{}_{}", i, c));
      t.units.emplace_back(c[0] == 'v' ? "N" : "m");
    }
    for (const char* c : {"x", "y", "z"}) {
      t.columns.push_back(fmt::format("ground_torque_{}_{}", i, c));
      t.units.emplace_back("N.m");
    }
  }
  t.values.setZero(n, static_cast<Eigen::Index>(t.columns.size()));
  t.time_s.resize(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    t.time_s[static_cast<std::size_t>(s)] = s / rate;
    for (std::size_t i = 0; i < plates.size(); ++i) {
      const ForcePlate& p = plates[i];
      const auto si = static_cast<std::size_t>(s);
      const Vec3& F = p.force_W[si];
      const Vec3& cop = p.cop_W[si];
      // The torque about the COP: for a plate, the free moment about its normal; for a given-COP
      // plate (centre at the origin), whatever torque it came with.
      const Vec3 torque = p.moment_W[si] - (cop - p.centre_W).cross(F);
      if (!(F.z() >= min_force_n) || !cop.allFinite() || !torque.allFinite() || !F.allFinite()) continue;
      const auto col = static_cast<Eigen::Index>(9 * i);
      t.values.row(s).segment<3>(col) = (R_FW * F).transpose();
      t.values.row(s).segment<3>(col + 3) = (R_FW * cop).transpose();
      t.values.row(s).segment<3>(col + 6) = (R_FW * torque).transpose();
    }
  }
  return t;
}

std::vector<ForcePlate> force_plates_from_grf_table(const TimeSeriesTable& t, UpAxis up, Diagnostics& diagnostics,
                                                    const std::string& name) {
  if (up == UpAxis::kAuto) up = up_from_metadata(t).value_or(UpAxis::kY);
  const Mat3 R = R_world_from_file(up);
  double rate = 0;
  if (auto it = t.metadata.find("DataRate"); it != t.metadata.end()) parse_field(it->second, rate);
  if (!(rate > 0) && t.time_s.size() > 1) {
    const double span = t.time_s.back() - t.time_s.front();
    if (span > 0) rate = static_cast<double>(t.time_s.size() - 1) / span;
  }
  std::vector<ForcePlate> plates;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const std::string& col = t.columns[c];
    // <a>force<b>vx with <a>force<b>vy/vz, <a>force<b>px/py/pz and <a>torque<b>x/y/z: covers
    // ground_force_vx, 1_ground_force_vx and ground_force_1_vx.
    const auto fpos = col.rfind("force");
    if (!col.ends_with("vx") || fpos == std::string::npos || fpos + 5 > col.size() - 2) continue;
    const std::string stem = col.substr(0, col.size() - 2);  // ..._force_ / ..._force_1_
    const std::string vbase = stem + "v", pbase = stem + "p";
    const std::string tbase = stem.substr(0, fpos) + "torque" + stem.substr(fpos + 5);
    auto idx = [&](const std::string& n) { return t.find(n); };
    const auto vy = idx(vbase + "y"), vz = idx(vbase + "z");
    const auto px = idx(pbase + "x"), py = idx(pbase + "y"), pz = idx(pbase + "z");
    const auto tx = idx(tbase + "x"), ty = idx(tbase + "y"), tz = idx(tbase + "z");
    if (!vy || !vz || !px || !py || !pz) {
      diagnostics.warn("grf_columns",
                       fmt::format("{}: column '{}' has no complete {}y/z and {}x/y/z companions; skipped", name, col, vbase, pbase));
      continue;
    }
    const bool has_torque = tx && ty && tz;
    if (!has_torque)
      diagnostics.info("grf_columns", fmt::format("{}: no {}x/y/z columns for '{}'; its free moment is taken as zero", name, tbase, col));
    const int n = t.rows();
    std::vector<Vec3> F(static_cast<std::size_t>(n)), P(static_cast<std::size_t>(n)), T(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      const auto rs = static_cast<std::size_t>(r);
      F[rs] = R * Vec3(t.values(r, static_cast<Eigen::Index>(c)), t.values(r, *vy), t.values(r, *vz));
      P[rs] = R * Vec3(t.values(r, *px), t.values(r, *py), t.values(r, *pz));
      T[rs] = has_torque ? Vec3(R * Vec3(t.values(r, *tx), t.values(r, *ty), t.values(r, *tz))) : Vec3::Zero();
      if (F[rs].isZero(0.0)) P[rs] = Vec3::Constant(kNaN);  // an unloaded foot has no point of application
    }
    ForcePlate plate = force_plate_from_cop(F, P, T, rate);
    plates.push_back(std::move(plate));
  }
  return plates;
}

Trial read_grf_trial(const std::string& path, const ReadOptions& options) {
  return grf_trial_from_table(read_sto(path), path, options);
}

Trial grf_trial_from_table(const TimeSeriesTable& table, const std::string& path, const ReadOptions& options) {
  Trial t;
  t.source_path = path;
  t.diagnostics.set_strict(options.strict);
  t.metadata["format"] = "grf";
  std::string reason;
  const UpAxis up = resolve_up_axis(options.up, up_from_metadata(table), nullptr, UpAxis::kY, reason);
  t.metadata["up_axis"] = reason;
  t.force_plates = force_plates_from_grf_table(table, up, t.diagnostics, path);
  if (t.force_plates.empty())
    fail("{}: no ground-reaction column sets (<prefix>force_vx/vy/vz with <prefix>force_px/py/pz); this table holds {} other columns", path,
         table.cols());
  t.analog.rate_hz = t.force_plates.front().rate_hz;
  return t;
}

}  // namespace hdm
