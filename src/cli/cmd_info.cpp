// hdm info FILE: what a motion file holds (rate, frames, markers and their gaps, analog channels,
// force plates, events), as text or JSON.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/c3d.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"

namespace hdm::cli {

namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
  bool parameters = false;
  bool strict = false;
  std::string up = "auto";
};

nlohmann::json vec_json(const Vec3& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

std::string get(const std::map<std::string, std::string>& m, const std::string& k) {
  auto it = m.find(k);
  return it == m.end() ? std::string() : it->second;
}

nlohmann::json trial_json(const Trial& t) {
  const MarkerData& m = t.markers;
  nlohmann::json j;
  j["file"] = t.source_path;
  j["format"] = get(t.metadata, "format");
  j["rate_hz"] = m.rate_hz;
  j["frames"] = m.frames();
  j["first_frame"] = m.first_frame;
  j["duration_s"] = m.duration_s();
  std::string file_units = get(t.metadata, "point_units");
  if (file_units.empty()) file_units = get(t.metadata, "file_units");
  j["units"] = {{"file_positions", file_units}, {"positions", "m"}, {"forces", "N"}, {"moments", "N.m"}, {"time", "s"}};
  j["up_axis"] = get(t.metadata, "up_axis");
  j["subject_prefix"] = m.subject_prefix;
  nlohmann::json markers = nlohmann::json::array();
  for (int k = 0; k < m.markers(); ++k) {
    const MarkerGaps g = marker_gaps(m, k);
    markers.push_back({{"name", m.labels[static_cast<std::size_t>(k)]},
                       {"gaps", g.gaps},
                       {"missing_frames", g.missing_frames},
                       {"longest_gap_frames", g.longest_gap}});
  }
  j["markers"] = markers;
  nlohmann::json analog = nlohmann::json::array();
  for (int c = 0; c < t.analog.channels(); ++c) {
    const auto cs = static_cast<std::size_t>(c);
    analog.push_back({{"name", t.analog.labels[cs]},
                      {"unit", cs < t.analog.units.size() ? t.analog.units[cs] : ""},
                      {"description", cs < t.analog.descriptions.size() ? t.analog.descriptions[cs] : ""}});
  }
  j["analog_channels"] = analog;
  j["analog_rate_hz"] = t.analog.rate_hz;
  j["analog_samples"] = t.analog.samples();
  nlohmann::json plates = nlohmann::json::array();
  for (const ForcePlate& p : t.force_plates) {
    nlohmann::json pj{{"type", p.type}, {"rate_hz", p.rate_hz}, {"samples", p.samples()}};
    if (p.type != 0) {
      nlohmann::json corners = nlohmann::json::array();
      for (const Vec3& c : p.corners_W) corners.push_back(vec_json(c));
      pj["corners_m"] = corners;
      pj["centre_m"] = vec_json(p.centre_W);
      pj["origin_m"] = vec_json(p.origin_P);
      pj["channels"] = nlohmann::json::array();
      for (int c : p.channels)
        pj["channels"].push_back(c < t.analog.channels() ? t.analog.labels[static_cast<std::size_t>(c)] : std::to_string(c));
    }
    double peak = 0;
    for (const Vec3& f : p.force_W)
      if (std::isfinite(f.z())) peak = std::max(peak, f.z());
    pj["peak_vertical_force_n"] = peak;
    plates.push_back(pj);
  }
  j["force_plates"] = plates;
  nlohmann::json events = nlohmann::json::array();
  for (const Event& e : t.events) events.push_back({{"label", e.label}, {"context", e.context}, {"time_s", e.time_s}});
  j["events"] = events;
  nlohmann::json derived = nlohmann::json::array();
  for (int i = 0; i < t.derived_points.points(); ++i) {
    const auto is = static_cast<std::size_t>(i);
    derived.push_back({{"name", t.derived_points.labels[is]}, {"kind", t.derived_points.kinds[is]}, {"unit", t.derived_points.units[is]}});
  }
  j["derived_points"] = derived;
  j["metadata"] = t.metadata;
  j["diagnostics"] = to_json(t.diagnostics);
  return j;
}

void print_trial(const Trial& t) {
  const MarkerData& m = t.markers;
  fmt::print("{}: {}", t.source_path, get(t.metadata, "format"));
  if (auto p = get(t.metadata, "processor"); !p.empty()) fmt::print(" ({}, {} storage)", p, get(t.metadata, "storage"));
  if (auto s = get(t.metadata, "software"); !s.empty()) fmt::print(", written by {}", s);
  fmt::print("\n");
  std::string file_units = get(t.metadata, "point_units");
  if (file_units.empty()) file_units = get(t.metadata, "file_units");
  if (m.markers() > 0 || m.rate_hz > 0) {
    fmt::print("markers: {} at {} Hz, {} frames (first frame {}), {:.3f} s\n", m.markers(), m.rate_hz, m.frames(), m.first_frame,
               m.duration_s());
    fmt::print("units: positions {} in the file, m here; up axis {}\n", file_units.empty() ? "?" : file_units, get(t.metadata, "up_axis"));
    if (!m.subject_prefix.empty()) fmt::print("subject prefix '{}' stripped from the labels\n", m.subject_prefix);
  }
  if (auto mass = get(t.metadata, "subject_mass_kg"), height = get(t.metadata, "subject_height_m"); !mass.empty() || !height.empty())
    fmt::print("subject: {}{}{} (recorded in the file)\n", mass.empty() ? "" : mass + " kg", !mass.empty() && !height.empty() ? ", " : "",
               height.empty() ? "" : height + " m");
  if (t.analog.channels() > 0) {
    fmt::print("analog: {} channels at {} Hz, {} samples:", t.analog.channels(), t.analog.rate_hz, t.analog.samples());
    for (int c = 0; c < t.analog.channels(); ++c) {
      const auto cs = static_cast<std::size_t>(c);
      fmt::print(" {}{}", t.analog.labels[cs],
                 cs < t.analog.units.size() && !t.analog.units[cs].empty() ? " (" + t.analog.units[cs] + ")" : "");
    }
    fmt::print("\n");
  }
  fmt::print("force plates: {}\n", t.force_plates.size());
  for (std::size_t i = 0; i < t.force_plates.size(); ++i) {
    const ForcePlate& p = t.force_plates[i];
    double peak = 0;
    for (const Vec3& f : p.force_W)
      if (std::isfinite(f.z())) peak = std::max(peak, f.z());
    if (p.type == 0) {
      fmt::print("  {}: force, point and torque given directly, {} samples at {} Hz, peak vertical force {:.1f} N\n", i + 1, p.samples(),
                 p.rate_hz, peak);
      continue;
    }
    fmt::print("  {}: type {}, centre ({:.4f}, {:.4f}, {:.4f}) m, corners (m):", i + 1, p.type, p.centre_W.x(), p.centre_W.y(),
               p.centre_W.z());
    for (const Vec3& c : p.corners_W) fmt::print(" ({:.4f}, {:.4f}, {:.4f})", c.x(), c.y(), c.z());
    fmt::print(", peak vertical force {:.1f} N\n", peak);
  }
  if (const std::optional<double> w = standing_weight_n(t.force_plates))
    fmt::print("  the plates carry a steady {:.1f} N: a subject of {:.1f} kg (at 9.81 m/s²) standing still\n", *w, *w / 9.81);
  fmt::print("events: {}\n", t.events.size());
  for (const Event& e : t.events) fmt::print("  {:8.3f} s  {} {}\n", e.time_s, e.context, e.label);
  if (t.derived_points.points() > 0)
    fmt::print("model outputs (not markers): {} points (angles, forces, moments, powers)\n", t.derived_points.points());
  if (m.markers() > 0) {
    std::size_t width = 6;
    for (const auto& l : m.labels) width = std::max(width, l.size());
    fmt::print("{:<{}}  {:>5}  {:>14}  {:>11}\n", "marker", width, "gaps", "missing frames", "longest gap");
    for (int k = 0; k < m.markers(); ++k) {
      const MarkerGaps g = marker_gaps(m, k);
      fmt::print("{:<{}}  {:>5}  {:>14}  {:>11}\n", m.labels[static_cast<std::size_t>(k)], width, g.gaps, g.missing_frames, g.longest_gap);
    }
  }
  for (const Diagnostic& d : t.diagnostics.items()) fmt::print("{}: {}\n", d.severity == Severity::kInfo ? "note" : "warning", d.message);
}

nlohmann::json parameters_json(const C3dParameters& p) {
  nlohmann::json arr = nlohmann::json::array();
  for (const C3dParameter& q : p.parameters) {
    nlohmann::json j{{"group", q.group}, {"name", q.name}, {"type", q.type}, {"dims", q.dims}, {"description", q.description}};
    if (q.type == -1)
      j["strings"] = q.strings;
    else
      j["values"] = q.numbers;
    arr.push_back(j);
  }
  return arr;
}

void print_parameters(const C3dParameters& p) {
  fmt::print("parameters:\n");
  for (const C3dParameter& q : p.parameters) {
    std::string values;
    if (q.type == -1) {
      for (std::size_t i = 0; i < q.strings.size() && values.size() < 100; ++i) values += (i ? " | " : "") + q.strings[i];
    } else {
      for (std::size_t i = 0; i < q.numbers.size() && values.size() < 100; ++i) values += fmt::format("{}{:g}", i ? " " : "", q.numbers[i]);
    }
    if (values.size() >= 100) values += " ...";
    std::string dims;
    for (int d : q.dims) dims += fmt::format("{}{}", dims.empty() ? "" : "x", d);
    fmt::print("  {}:{} [{}] {}\n", q.group, q.name, dims.empty() ? "scalar" : dims, values);
  }
}

void print_table(const std::string& path, const TimeSeriesTable& t) {
  double rate = 0;
  if (t.time_s.size() > 1 && t.time_s.back() > t.time_s.front())
    rate = static_cast<double>(t.time_s.size() - 1) / (t.time_s.back() - t.time_s.front());
  fmt::print("{}: OpenSim table, {} rows x {} columns, {:.6g} Hz from the time column, {} to {} s, inDegrees={}\n", path, t.rows(),
             t.cols(), rate, t.time_s.empty() ? 0.0 : t.time_s.front(), t.time_s.empty() ? 0.0 : t.time_s.back(),
             t.in_degrees ? "yes" : "no");
  fmt::print("columns:");
  for (const auto& c : t.columns) fmt::print(" {}", c);
  fmt::print("\n");
}

nlohmann::json table_json(const std::string& path, const TimeSeriesTable& t) {
  double rate = 0;
  if (t.time_s.size() > 1 && t.time_s.back() > t.time_s.front())
    rate = static_cast<double>(t.time_s.size() - 1) / (t.time_s.back() - t.time_s.front());
  return {{"file", path},
          {"format", "sto"},
          {"rate_hz", rate},
          {"frames", t.rows()},
          {"duration_s", t.time_s.empty() ? 0.0 : t.time_s.back() - t.time_s.front()},
          {"columns", t.columns},
          {"in_degrees", t.in_degrees},
          {"markers", nlohmann::json::array()},
          {"analog_channels", nlohmann::json::array()},
          {"force_plates", nlohmann::json::array()},
          {"events", nlohmann::json::array()},
          {"metadata", t.metadata}};
}

void run_info(const InfoOptions& o) {
  const std::string ext = file_extension(o.path);
  ReadOptions ro;
  ro.up = parse_up_axis(o.up);
  ro.strict = o.strict;
  if (ext == "mot" || ext == "sto") {
    const TimeSeriesTable table = read_sto(o.path);
    Diagnostics d;
    if (force_plates_from_grf_table(table, ro.up, d, o.path).empty()) {
      if (o.json)
        print_json(table_json(o.path, table));
      else
        print_table(o.path, table);
      return;
    }
  }
  const Trial t = read_trial(o.path, ro);
  std::optional<C3dParameters> params;
  if (o.parameters) {
    if (ext != "c3d") fail("{}: --parameters lists C3D parameters; this is a .{} file", o.path, ext);
    const std::string bytes = read_text_file(o.path);
    params = read_c3d_parameters(std::span(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), o.path);
  }
  if (o.json) {
    nlohmann::json j = trial_json(t);
    if (params) j["parameters"] = parameters_json(*params);
    print_json(j);
    return;
  }
  print_trial(t);
  if (params) print_parameters(*params);
}

}  // namespace

void register_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand("info",
                                 "show what a motion file holds: rate (Hz), frames, duration (s), units, markers with their gaps, analog "
                                 "channels, force plates (type, corners in m), events (s)");
  cmd->add_option("FILE", o->path, "a .c3d, .trc, .csv, .mot or .sto file")->required()->check(CLI::ExistingFile);
  cmd->add_flag("--json", o->json,
                "print JSON: rate_hz, frames, duration_s, units, markers [{name, gaps, missing_frames}], analog_channels, force_plates "
                "[{type, corners_m}], events [{label, context, time_s}]");
  cmd->add_option("--up", o->up,
                  "the file's vertical axis: y, z or auto (file metadata, else a guess from the markers, else the format's "
                  "convention: C3D/CSV z, TRC/MOT y)")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  cmd->add_flag("--parameters", o->parameters, "also list every C3D parameter (group:name, dimensions, values)");
  cmd->add_flag("--strict", o->strict, "treat data warnings (inconsistent header counts, skipped force plates) as errors");
  cmd->callback([o] { run_info(*o); });
}

}  // namespace hdm::cli
