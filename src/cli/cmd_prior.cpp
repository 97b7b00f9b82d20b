// hdm prior build: a learned pose prior (the principal components of full-marker fits' joint angles)
// for reduced-marker fitting with --prior (fit/pose_subspace.h, docs/experiments.md).
#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/output_folder.h"
#include "hdm/fit/fit_output.h"
#include "hdm/fit/pose_subspace.h"
#include "hdm/io/sto.h"

namespace hdm::cli {

void register_prior_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("prior", "learned pose priors for fitting with few markers (--prior; docs/experiments.md)");
  cmd->require_subcommand(1);
  struct Opts {
    std::vector<std::string> fits;
    std::string out;
    std::string model;
    double variance = 0.95;
    int components = 0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* build = cmd->add_subcommand(
      "build", "the principal components of the joint angles of full-marker fits (all their frames), written as a prior file (TOML)");
  build->add_option("FITS", o->fits, "fits to learn from: hdm analyze folders (ik/angles.mot), hdm ik folders (angles.mot) or angle .mot files")
      ->required()
      ->check(CLI::ExistingPath);
  build->add_option("-o,--out", o->out, "the prior file (.toml)")->required();
  build->add_option("--model", o->model, "the model the angles belong to (its DOF names); default: the first folder's subject.toml, else the built-in model")
      ->check(CLI::ExistingFile);
  build->add_option("--variance", o->variance, "keep the fewest components explaining this fraction of the angles' variance")
      ->check(CLI::Range(0.01, 1.0))
      ->capture_default_str();
  build->add_option("--components", o->components, "keep exactly this many components (beats --variance)")->check(CLI::Range(1, 1000));
  build->add_flag("--json", o->json, "print what was built as JSON");
  build->callback([o] {
    ModelOptions mo;
    mo.model_path = o->model;
    std::vector<std::string> angle_files;
    for (const std::string& f : o->fits) angle_files.push_back(results_angles("prior build", f, mo.model_path));
    std::vector<std::string> inputs = angle_files;
    inputs.push_back(mo.model_path);
    check_output_files({o->out}, inputs);
    const BodyModel model = load_model(mo);
    std::vector<PoseTrack> tracks;
    Diagnostics diagnostics;
    for (const std::string& a : angle_files) tracks.push_back(track_from_angle_table(model, read_sto(a), a, diagnostics));
    std::vector<std::string> names;
    for (const Dof& d : model.dofs()) names.push_back(d.name);
    PoseSubspaceOptions so;
    so.variance_fraction = o->variance;
    so.components = o->components;
    const PoseSubspace prior = build_pose_subspace(tracks, names, so, angle_files);
    write_pose_subspace(o->out, prior);
    if (o->json) {
      nlohmann::json v = nlohmann::json::array();
      for (int c = 0; c < prior.dimension(); ++c) v.push_back(prior.variances_rad2[c]);
      print_json({{"prior", o->out},
                  {"frames", prior.frames},
                  {"dofs", prior.dof_names.size()},
                  {"components", prior.dimension()},
                  {"explained_fraction", prior.explained_fraction()},
                  {"variances_rad2", v},
                  {"sources", angle_files}});
      return;
    }
    fmt::print("wrote {}: {} components explain {:.1f}% of the variance of {} DOF over {} frames of {} fit(s)\n", o->out, prior.dimension(),
               100.0 * prior.explained_fraction(), prior.dof_names.size(), prior.frames, angle_files.size());
    for (const auto& d : diagnostics.items())
      if (d.severity == Severity::kWarning) fmt::print(stderr, "warning: {}\n", d.message);
  });
}

}  // namespace hdm::cli
