#include "cli/common.h"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <map>

#include "hdm/core/error.h"
#include "hdm/core/output_folder.h"
#include "hdm/fit/pose_subspace.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/default_model.h"
#include "hdm/model/markerset_match.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/stages.h"

namespace hdm::cli {

void add_model_options(CLI::App* app, ModelOptions& o) {
  app->add_option("--model", o.model_path, "body model file (TOML, hdm-model format); default: the built-in model")
      ->check(CLI::ExistingFile);
  app->add_option("--mass", o.mass_kg, "subject body mass (kg); segment masses are rescaled to it")->check(CLI::Range(1.0, 500.0));
  app->add_option("--height", o.height_m, "subject height (m), recorded with the subject data")->check(CLI::Range(0.3, 3.0));
  app->add_option("--markerset", o.markerset, "marker set: a built-in name (cmu41) or an hdm-markerset file");
  app->add_option("--mass-model", o.mass_model,
                  "segment masses: 'shapes' (volume x density, rescaled) or 'deleva' (de Leva 1996 fractions)")
      ->check(CLI::IsMember({"shapes", "deleva"}));
}

ModelSpec load_model_spec(const ModelOptions& o) {
  ModelSpec spec = o.model_path.empty() ? default_model_spec() : read_model_file(o.model_path);
  if (o.mass_kg) spec.subject.mass_kg = *o.mass_kg;
  if (o.height_m) spec.subject.height_m = *o.height_m;
  if (!o.markerset.empty()) apply_markerset(spec, load_markerset(o.markerset));
  if (o.mass_model == "shapes") spec.mass_model = MassModel::kShapes;
  if (o.mass_model == "deleva") spec.mass_model = MassModel::kDeLeva;
  return spec;
}

ModelSpec load_model_spec(const ModelOptions& o, const Trial& trial, const Params& params, std::string& chosen) {
  ModelSpec spec = load_model_spec(o);
  chosen.clear();
  if (!o.markerset.empty()) return spec;
  const MarkersetChoice c = choose_trial_markerset(spec, o.model_path, trial, params);
  chosen = c.describe();
  fmt::print(stderr, "{}\n", markerset_choice_text(c));
  return spec;
}

BodyModel load_model(const ModelOptions& o) {
  return BodyModel::compile(load_model_spec(o));
}

void add_param_options(CLI::App* app, ParamOptions& o) {
  app->add_option("--params", o.file, "simulation parameter file (TOML; see `hdm params show`)")->check(CLI::ExistingFile);
  app->add_option("--set", o.overrides, "override one parameter, e.g. --set contact.friction=0.8 (repeatable; beats --params)");
}

void add_coordinates_option(CLI::App* app, ParamOptions& o) {
  app->add_option("--coordinates", o.coordinates,
                  "names, signs and sequences of the angle (deg) and moment (N m) files: hdm (hdm's DOF, pelvis in the z-up world) "
                  "or opensim (OpenSim gait2392/Rajagopal coordinates: hip_flexion_r, knee_angle_r, ..., y-up ground; the hdm angles "
                  "then go to angles_hdm.mot, the hdm torques to joint_torques_hdm.sto; docs/model.md); default: output.coordinates")
      ->check(CLI::IsMember({"hdm", "opensim"}));
}

Params load_params(const ParamOptions& o) {
  Params p;
  if (!o.file.empty()) load_params_file(p, o.file);
  for (const auto& s : o.overrides) apply_param_override(p, s);
  if (!o.coordinates.empty()) apply_param_override(p, "output.coordinates=" + o.coordinates);
  return p;
}

void add_trial_options(CLI::App* app, TrialOptions& o) {
  app->add_option("--up", o.up, "vertical axis of the file: auto (from its metadata or the markers), y or z")
      ->check(CLI::IsMember({"auto", "y", "z"}))
      ->capture_default_str();
  app->add_flag("--strict", o.strict, "treat data warnings (gaps, jumps, unmarked segments, odd headers) as errors");
  app->add_option("--skeleton", o.skeleton,
                  "an .amc trial's ASF skeleton (default: <name>.asf beside it, CMU's <subject>.asf for <subject>_<trial>.amc, or the "
                  "folder's only .asf); .amc and .bvh trials are read as the cmu41 markers placed on the skeleton (docs/io.md)")
      ->check(CLI::ExistingFile);
  app->add_option("--amc-rate", o.amc_rate_hz, "an .amc trial's frame rate (Hz; AMC files have none)")
      ->check(CLI::Range(1.0, 10000.0))
      ->capture_default_str();
}

std::string results_angles(const std::string& verb, const std::string& results, std::string& model_path) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(results)) return results;
  std::string angles;
  for (const char* candidate : {"ik/angles.mot", "angles.mot"})
    if (fs::exists(fs::path(results) / candidate)) {
      angles = (fs::path(results) / candidate).string();
      break;
    }
  if (angles.empty()) fail("{}: {} holds neither ik/angles.mot (hdm analyze) nor angles.mot (hdm ik)", verb, results);
  if (model_path.empty() && fs::exists(fs::path(results) / "subject.toml")) model_path = (fs::path(results) / "subject.toml").string();
  return angles;
}

ReadOptions read_options(const TrialOptions& o) {
  ReadOptions r;
  r.up = parse_up_axis(o.up);
  r.strict = o.strict;
  r.skeleton = o.skeleton;
  r.amc_rate_hz = o.amc_rate_hz;
  return r;
}

void add_fit_options(CLI::App* app, FitOptions& fit, std::string& solver) {
  app->add_option("--markers", fit.markers,
                  "markers to use: names or groups (head, neck, torso, pelvis, trunk, arms, hands, legs, feet, left, right, all), comma "
                  "separated; default: every model marker the trial has")
      ->delimiter(',');
  app->add_flag("!--no-contact", fit.contacts,
                "switch foot-ground contact off (treadmill trials, where the stance foot moves with the belt)");
  app->add_option("--substeps", fit.substeps, "world steps per frame")->check(CLI::Range(1, 100))->capture_default_str();
  app->add_option(
         "--solver", solver,
         "ODE solver: dense (dWorldStep, the default of every stage, so that hdm ik then hdm id gives hdm analyze's torques) or "
         "quick (dWorldQuickStep, 50 iterations, seeded every step: about 2x faster, as good on the markers, a few degrees apart at "
         "ankles and toes, which inverse dynamics feels; see hdm bench)")
      ->check(CLI::IsMember({"quick", "dense"}))
      ->capture_default_str();
  app->add_flag(
      "--paper-prior", [&fit](std::int64_t) { fit.prior = PosePrior::kMotors; },
      "use the paper's force-limited pose motors on every DOF instead of pose springs on unmarked joints only");
  app->add_option_function<std::string>(
         "--prior", [&fit](const std::string& path) { fit.subspace = std::make_shared<const PoseSubspace>(read_pose_subspace(path)); },
         "a learned pose prior (hdm prior build): every DOF is held toward the subspace of the fits it was built from, for trials with "
         "few markers")
      ->check(CLI::ExistingFile);
  app->add_option("--prior-stiffness", fit.subspace_stiffness_nm_per_rad, "stiffness of the --prior springs (N m/rad)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app->add_option("--iterations", fit.solver_iterations, "iterations of the quick solver (with --solver quick; default 50)")
      ->check(CLI::Range(1, 10000));
  app->add_option("--first", fit.first_frame, "first frame to fit (0-based)")->check(CLI::NonNegativeNumber);
  app->add_option("--last", fit.last_frame, "last frame to fit (0-based, inclusive; default: the last)");
  app->add_option("--jump-speed", fit.jump_speed_m_s, "marker speed (m/s) above which a frame is flagged as a jump and the marker released")
      ->capture_default_str();
}

void finish_fit_options(FitOptions& fit, const std::string& solver, bool strict) {
  if (solver == "dense" && fit.solver_iterations > 0)
    fail("--iterations {} sets the quick solver's iterations; add --solver quick (the default solver, dense, has none)",
         fit.solver_iterations);
  if (solver == "dense") fit.solver_iterations = 0;
  if (solver == "quick" && fit.solver_iterations == 0) fit.solver_iterations = 50;
  fit.strict = strict;
}

void add_support_option(CLI::App* app, std::string& support) {
  app->add_option("--support", support,
                  "what holds the body up without force plates: 'distributed' (the default and the most accurate against force plates: "
                  "the pelvis held on its path, the whole-body wrench shared over the sole points near the floor and slow; follows a "
                  "treadmill belt), 'contact' (the feet on the floor, ODE's contact solver, a weak limited pitch/roll residual; the "
                  "paper's method) or 'residual' (feet off the floor, the full 6-DOF pelvis residual carries the ground's share); "
                  "docs/dynamics.md compares them")
      ->check(CLI::IsMember({"contact", "distributed", "residual"}))
      ->capture_default_str();
}

CLI::Option* add_flight_filter_option(CLI::App* app, double& flight_filter_hz) {
  return app
      ->add_option("--flight-filter-hz", flight_filter_hz,
                   "low-pass of the angles instead of --filter-hz for a motion with flight phases (running, hopping: both feet off "
                   "the floor, the centre of mass falling freely; Hz; 0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
}

void add_window_option(CLI::App* app, bool& window_plates) {
  static const std::map<std::string, std::string> words{{"plates", "1"}, {"all", "0"}};
  app->add_option("--window", window_plates,
                  "with force plates: 'plates' compares them with the estimate, and computes energetics when they are applied, only "
                  "where every foot in stance stands on a plate (plates_cover_s in summary.json); 'all' uses the whole trial")
      ->transform(CLI::CheckedTransformer(words))
      ->type_name("plates|all")
      ->default_str("plates");
}

void print_json(const nlohmann::json& j) {
  std::cout << j.dump(2) << std::endl;
}

namespace {

std::string& recorded_command_line() {
  static std::string line;
  return line;
}

void remove_staging_and_die(int sig) {
  hdm::remove_staging_on_signal();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

void set_command_line(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string word = argv[i];
    if (word.empty() || word.find_first_of(" \t\n'\"") != std::string::npos) {
      std::string quoted = "'";
      for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      word = quoted + "'";
    }
    line += (i ? " " : "") + word;
  }
  recorded_command_line() = line;
}

const std::string& command_line() {
  return recorded_command_line();
}

void install_interrupt_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = remove_staging_and_die;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

std::vector<std::string> input_files(const ModelOptions& model, const ParamOptions& params, std::vector<std::string> more) {
  std::vector<std::string> files{model.model_path, model.markerset, params.file};
  files.insert(files.end(), more.begin(), more.end());
  return files;
}

std::filesystem::path executable_path() {
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : exe;
}

std::string find_shared_file(const std::string& relative) {
  namespace fs = std::filesystem;
  std::vector<fs::path> roots;
  if (const char* e = std::getenv("HDM_SHARED_DATA")) roots.emplace_back(e);
  std::error_code ec;
  const fs::path exe = executable_path();
  if (!exe.empty()) {
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
      roots.push_back(p / ".." / "shared" / "data");
  }
  roots.emplace_back(fs::current_path(ec) / ".." / "shared" / "data");
  for (const auto& r : roots) {
    const fs::path f = r / relative;
    if (fs::exists(f, ec)) return fs::weakly_canonical(f, ec).string();
  }
  return {};
}

void add_accept_poor_option(CLI::App* app, bool& accept_poor) {
  app->footer(kExitCodesHelp);
  app->add_flag("--accept-poor", accept_poor,
                "write a result that fails the quality gate (exit code 3 without it), marked as poor in the summary and the report");
}

void enforce_quality(QualityReport& report, bool accept_poor, const std::string& what) {
  if (report.passed()) return;
  if (!accept_poor)
    throw PoorQuality(
        fmt::format("{}: the result fails the quality gate, so nothing was written:\n{}"
                    "(the limits are the [quality] parameters, `hdm params show`; --accept-poor writes the result "
                    "anyway, marked as poor)",
                    what, quality_text(report)));
  report.accepted_poor = true;
  fmt::print(stderr, "hdm: warning: {}: POOR RESULT written because of --accept-poor:\n{}", what, quality_text(report));
}

}  // namespace hdm::cli
