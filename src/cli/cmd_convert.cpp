// hdm convert IN OUT: between C3D, TRC and CSV by extension, and force plates to an OpenSim GRF .mot.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/output_folder.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"

namespace hdm::cli {

namespace {

struct ConvertOptions {
  std::string in, out;
  std::string up = "auto";
  std::string out_up = "auto";
  double min_force_n = 20.0;
  bool strict = false;
  bool json = false;
  std::string coordinates;  // an hdm angle file to these coordinates
  std::string model;        // the body the angles are of (default: hdm's default body)
};

// hdm convert angles.mot out.mot --coordinates opensim: an hdm angle table (hdm ik's angles.mot or
// angles_hdm.mot) written in OpenSim's coordinates, or again in hdm's.
void convert_angles(const ConvertOptions& o) {
  const std::string out_ext = file_extension(o.out);
  if (out_ext != "mot" && out_ext != "sto") fail("{}: --coordinates writes an angle table; give OUT a .mot or .sto extension", o.out);
  check_output_files({o.out}, {o.in, o.model});
  const BodyModel model = BodyModel::compile(o.model.empty() ? default_model_spec() : read_model_file(o.model));
  const CoordinateConvention c = coordinate_convention_for(model, o.coordinates, "--coordinates");
  Diagnostics notes;
  const PoseTrack track = track_from_angle_table(model, read_sto(o.in), o.in, notes);
  TimeSeriesTable out = c == CoordinateConvention::kOpenSim ? opensim_angle_table(model, track) : joint_angle_table(model, track, true);
  out.metadata["source"] = o.in;
  write_sto(o.out, out);
  if (o.json) {
    print_json({{"input", o.in}, {"output", o.out}, {"coordinates", o.coordinates}, {"frames", track.frames()}, {"diagnostics", to_json(notes)}});
    return;
  }
  for (const Diagnostic& d : notes.items())
    if (d.severity == Severity::kWarning) fmt::print(stderr, "warning: {}\n", d.message);
  fmt::print("wrote {}: {} frames of {} coordinates ({}; angles in degrees, translations in m)\n", o.out, track.frames(), out.cols(),
             o.coordinates);
}

void run_convert(const ConvertOptions& o) {
  if (!o.coordinates.empty()) return convert_angles(o);
  if (!o.model.empty()) fail("--model goes with --coordinates (an angle file); motion files need no model");
  const std::string out_ext = file_extension(o.out);
  if (!is_trial_extension(out_ext)) fail("{}: unknown output extension '.{}'; use .c3d, .trc, .csv or .mot", o.out, out_ext);
  check_output_files({o.out}, {o.in});
  ReadOptions ro;
  ro.up = parse_up_axis(o.up);
  ro.strict = o.strict;
  const Trial t = read_trial(o.in, ro);
  WriteOptions wo;
  wo.up = parse_up_axis(o.out_up);
  wo.grf_min_force_n = o.min_force_n;
  write_trial(o.out, t, wo);
  const bool grf = out_ext == "mot" || out_ext == "sto";
  if (o.json) {
    nlohmann::json j{{"input", o.in},
                     {"output", o.out},
                     {"markers", grf ? 0 : t.markers.markers()},
                     {"frames", grf ? (t.force_plates.empty() ? 0 : t.force_plates.front().samples()) : t.markers.frames()},
                     {"force_plates", t.force_plates.size()},
                     {"up_axis_in", t.metadata.count("up_axis") ? t.metadata.at("up_axis") : ""},
                     {"diagnostics", to_json(t.diagnostics)}};
    print_json(j);
    return;
  }
  for (const Diagnostic& d : t.diagnostics.items())
    if (d.severity == Severity::kWarning) fmt::print(stderr, "warning: {}\n", d.message);
  if (grf) {
    fmt::print("wrote {}: {} force plate(s) as GRF, {} samples at {} Hz (forces N, COP m, free moments N.m)\n", o.out,
               t.force_plates.size(), t.force_plates.front().samples(), t.force_plates.front().rate_hz);
  } else {
    fmt::print("wrote {}: {} markers, {} frames at {} Hz", o.out, t.markers.markers(), t.markers.frames(), t.markers.rate_hz);
    if (out_ext == "c3d")
      fmt::print(", {} analog channels, {} force plate(s), {} events", t.analog.channels(), t.force_plates.size(), t.events.size());
    fmt::print("\n");
  }
}

}  // namespace

void register_convert_command(CLI::App& app) {
  auto o = std::make_shared<ConvertOptions>();
  auto* cmd = app.add_subcommand(
      "convert",
      "convert motion files by extension: .c3d, .trc, .csv (markers; C3D also analog, force plates, events) and force plates to an "
      "OpenSim GRF .mot (one column set per plate: ground_force_<n>_v* in N, ground_force_<n>_p* COP in m, ground_torque_<n>_* free "
      "moment in N.m)");
  cmd->add_option("IN", o->in, "input file (.c3d, .trc, .csv, or a GRF .mot/.sto)")->required()->check(CLI::ExistingPath);
  cmd->add_option("OUT", o->out, "output file (.c3d, .trc, .csv, or .mot for the force plates)")->required();
  cmd->add_option("--up", o->up,
                  "the input's vertical axis: y, z or auto (file metadata, else a guess from the markers, else the format's "
                  "convention)")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  cmd->add_option("--out-up", o->out_up, "the output's vertical axis: y, z or auto (TRC and MOT: y as OpenSim expects; C3D and CSV: z)")
      ->check(CLI::IsMember({"auto", "y", "z"}));
  cmd->add_option("--min-force", o->min_force_n,
                  "GRF .mot only: samples whose vertical force is below this (N) are written as zeros, as OpenSim's GRF files are while a "
                  "foot is in the air (default 20 N; 0 keeps every sample)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--coordinates", o->coordinates,
                  "IN is an hdm angle table (hdm ik's angles.mot, or angles_hdm.mot): write it in these coordinates, opensim (OpenSim "
                  "gait2392/Rajagopal names, signs and sequences, degrees, y-up ground; docs/model.md) or hdm")
      ->check(CLI::IsMember({"hdm", "opensim"}));
  cmd->add_option("--model", o->model, "with --coordinates: the body the angles are of (subject.toml; default: hdm's default body)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--strict", o->strict, "treat data warnings as errors");
  cmd->add_flag("--json", o->json, "print a JSON summary instead of text");
  cmd->callback([o] { run_convert(*o); });
}

}  // namespace hdm::cli
