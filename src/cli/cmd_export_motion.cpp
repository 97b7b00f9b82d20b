// hdm export-motion RESULTS -o FILE.bvh: a fitted motion as BVH for animation tools.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/output_folder.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/model/bvh_motion.h"

namespace hdm::cli {

void register_export_motion_command(CLI::App& app) {
  struct Opts {
    std::string results;
    ModelOptions model;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "export-motion",
      "write a fitted motion as BVH (Biovision hierarchy) for animation tools: the model's skeleton (joints at their centres, in cm, y "
      "up), the root's position (cm) and every joint's rotation (Z-X-Y, deg) per frame");
  cmd->add_option("RESULTS", o->results,
                  "an hdm analyze folder (its subject.toml and ik/angles.mot), an hdm ik folder (angles.mot) or an angles .mot file")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--model", o->model.model_path,
                  "body model file (TOML) the angles belong to; default: RESULTS/subject.toml when there is one, else the built-in model")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->out, "output file (.bvh)")->required();
  cmd->callback([o] {
    namespace fs = std::filesystem;
    if (fs::path(o->out).extension() != ".bvh") fail("export-motion: {} must end in .bvh", o->out);
    const std::string angles = results_angles("export-motion", o->results, o->model.model_path);
    check_output_files({o->out}, {angles, o->model.model_path});
    const BodyModel model = load_model(o->model);
    Diagnostics diagnostics;
    const TimeSeriesTable table = read_sto(angles);
    const PoseTrack track = track_from_angle_table(model, table, angles, diagnostics);
    write_bvh(o->out, bvh_from_track(model, track));
    fmt::print("wrote {} (BVH: {} frames at {:g} Hz of {} ({}), {} joints)\n", o->out, track.frames(), track.rate_hz, angles,
               o->model.model_path.empty() ? std::string("the built-in model") : o->model.model_path, model.joints().size());
    for (const auto& d : diagnostics.items())
      if (d.severity == Severity::kWarning) fmt::print(stderr, "warning: {}\n", d.message);
  });
}

}  // namespace hdm::cli
