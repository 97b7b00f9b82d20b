// hdm export [MODEL] -o FILE.osim|FILE.xml|FILE.urdf: the body model in another tool's format (OpenSim, MuJoCo MJCF, URDF).
#include <fmt/format.h>

#include <filesystem>
#include <memory>
#include <optional>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/diagnostics.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/output_folder.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/sto.h"
#include "hdm/io/text_fields.h"
#include "hdm/model/mjcf_export.h"
#include "hdm/model/osim_export.h"
#include "hdm/model/urdf_export.h"

namespace hdm::cli {

void register_export_command(CLI::App& app) {
  struct Opts {
    ModelOptions model;
    ParamOptions params;
    std::string out;
    std::string motion;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "export",
      "write a body model in another tool's format: .osim is OpenSim 4 (a body per segment with exact mass and inertia in kg and "
      "kg m^2, a CustomJoint per joint with the OpenSim coordinates of --coordinates opensim and their ranges in rad, markers; "
      "replay it with the angles.mot that hdm ik, id or analyze write with --coordinates opensim); .xml is MuJoCo MJCF (bodies at the "
      "segments' centres of mass with exact masses and "
      "inertias in kg and kg m^2, ball and hinge joints with the DOF's axes and ranges in rad, shapes in m, markers as sites); .urdf is "
      "URDF (revolute joints, a ball joint as three in sequence with massless links between). SI units; z up, but .osim is y up "
      "as OpenSim's ground");
  cmd->add_option("MODEL", o->model.model_path,
                  "body model file (TOML, hdm-model format, e.g. the subject.toml of hdm calibrate); "
                  "default: the built-in model")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mass", o->model.mass_kg, "subject body mass (kg); segment masses are rescaled to it")->check(CLI::Range(1.0, 500.0));
  cmd->add_option("--markerset", o->model.markerset, "marker set: a built-in name (cmu41) or an hdm-markerset file");
  cmd->add_option("-o,--output", o->out, "output file: FILE.osim (OpenSim 4), FILE.xml (MuJoCo MJCF) or FILE.urdf")->required();
  cmd->add_option("--motion", o->motion,
                  "also write a fitted motion for the exported model: RESULTS is an hdm analyze folder (its subject.toml is then the "
                  "model), an hdm ik folder or an angles .mot; beside FILE.osim goes FILE.mot (OpenSim coordinates, deg and m, y-up "
                  "ground), beside FILE.xml FILE_qpos.csv (MuJoCo qpos per frame: m, quaternions, rad)")
      ->check(CLI::ExistingPath);
  add_param_options(cmd, o->params);
  cmd->callback([o] {
    const std::string ext = std::filesystem::path(o->out).extension().string();
    if (ext != ".xml" && ext != ".urdf" && ext != ".osim")
      fail("export: {} has the extension '{}'; hdm writes OpenSim (.osim), MuJoCo MJCF (.xml) and URDF (.urdf)", o->out, ext);
    namespace fs = std::filesystem;
    std::string angles, motion_out;
    if (!o->motion.empty()) {
      if (ext == ".urdf") fail("export: --motion writes an OpenSim .mot beside .osim or MuJoCo qpos beside .xml; not a URDF motion");
      angles = results_angles("export", o->motion, o->model.model_path);
      const fs::path p(o->out);
      motion_out = (p.parent_path() / (p.stem().string() + (ext == ".osim" ? ".mot" : "_qpos.csv"))).string();
    }
    std::vector<std::string> outputs{o->out};
    if (!motion_out.empty()) outputs.push_back(motion_out);
    std::vector<std::string> inputs = input_files(o->model, o->params);
    if (!angles.empty()) inputs.push_back(angles);
    check_output_files(outputs, inputs);
    const BodyModel model = load_model(o->model);
    const Params params = load_params(o->params);
    std::optional<PoseTrack> track;
    if (!angles.empty()) {
      Diagnostics diagnostics;
      track = track_from_angle_table(model, read_sto(angles), angles, diagnostics);
    }
    if (ext == ".osim") {
      write_osim(o->out, model, params.world.gravity_m_s2);
      if (track) {
        write_sto(motion_out, opensim_angle_table(model, *track));
        fmt::print("wrote {} ({} frames of {} in OpenSim coordinates: load it on {} in OpenSim)\n", motion_out, track->frames(), angles,
                   o->out);
      }
      fmt::print(
          "wrote {} (OpenSim 4: {} bodies, {} custom joints, {} coordinates, {} markers, {:.2f} kg); replay it with the angles.mot "
          "of hdm ik, id or analyze --coordinates opensim\n",
          o->out, model.segments().size(), model.joints().size() + 1, model.dof_count() + 6, model.markers().size(), model.total_mass_kg());
      return;
    }
    if (ext == ".urdf") {
      write_urdf(o->out, model);
      fmt::print("wrote {} (URDF: {} segment links, {} revolute joints, {:.2f} kg)\n", o->out, model.segments().size(), model.dof_count(),
                 model.total_mass_kg());
      return;
    }
    write_mjcf(o->out, model, params.world.gravity_m_s2);
    if (track) {
      // One row per frame: time, then MuJoCo's qpos in the exported model's order (mjcf_qpos).
      std::string csv = "time_s";
      const std::size_t nq = mjcf_qpos(model, track->poses.front()).size();
      for (std::size_t i = 0; i < nq; ++i) csv += fmt::format(",qpos_{}", i);
      csv += "\n";
      const std::vector<double> times = track->times_s();
      for (int f = 0; f < track->frames(); ++f) {
        csv += format_number(times[static_cast<std::size_t>(f)]);
        for (double v : mjcf_qpos(model, track->poses[static_cast<std::size_t>(f)])) csv += "," + format_number(v);
        csv += "\n";
      }
      write_text_file(motion_out, csv);
      fmt::print("wrote {} ({} frames of {} as MuJoCo qpos, {} values a frame)\n", motion_out, track->frames(), angles, nq);
    }
    fmt::print("wrote {} (MuJoCo MJCF: {} bodies, {} DOF + a free root, {:.2f} kg)\n", o->out, model.segments().size(), model.dof_count(),
               model.total_mass_kg());
  });
}

}  // namespace hdm::cli
