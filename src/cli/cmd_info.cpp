// hdm info FILE: what a motion file holds (rate, frames, markers and their gaps, analog channels,
// force plates, events), as text or JSON; hdm/io/trial_summary.h builds both.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/io/axes.h"
#include "hdm/io/trial_summary.h"

namespace hdm::cli {

namespace {

struct InfoOptions {
  std::string path;
  bool json = false;
  bool parameters = false;
  bool strict = false;
  std::string up = "auto";
};

void run_info(const InfoOptions& o) {
  TrialSummaryOptions so;
  so.read.up = parse_up_axis(o.up);
  so.read.strict = o.strict;
  so.c3d_parameters = o.parameters;
  const TrialSummary s = summarize_trial_file(o.path, so);
  if (o.json)
    print_json(s.json);
  else
    fmt::print("{}", s.text);
}

}  // namespace

void register_info_command(CLI::App& app) {
  auto o = std::make_shared<InfoOptions>();
  auto* cmd = app.add_subcommand("info",
                                 "show what a motion file holds: rate (Hz), frames, duration (s), units, markers with their gaps, analog "
                                 "channels, force plates (type, corners in m), events (s)");
  cmd->add_option("FILE", o->path, "a .c3d, .trc, .csv, .mot or .sto file")->required()->check(CLI::ExistingPath);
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
