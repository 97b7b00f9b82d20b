#pragma once
// Shared pieces of the command-line verbs: model and parameter options, JSON printing, progress bars.
// The CLI is a thin layer: every verb parses options, calls the library, prints.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/progress.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/body_model.h"
#include "hdm/pipeline/body_mass.h"
#include "hdm/pipeline/quality.h"
#include "hdm/sim/params.h"

namespace hdm::cli {

struct ModelOptions {
  std::string model_path;  // empty: the built-in default model
  std::optional<double> mass_kg;
  std::optional<double> height_m;
  std::string markerset;   // empty: the model's own markers
  std::string mass_model;  // empty: the model file's choice
};
void add_model_options(CLI::App* app, ModelOptions& options);
// The angles file of RESULTS: an hdm analyze folder (ik/angles.mot), an hdm ik folder (angles.mot) or
// an angles .mot file. A folder's subject.toml becomes `model_path` when none was given. Fails naming
// `verb` and the folder when it holds neither.
std::string results_angles(const std::string& verb, const std::string& results, std::string& model_path);
ModelSpec load_model_spec(const ModelOptions& options);
// The same for a trial: without --markerset, the marker set whose names match the trial's labels best
// (markerset_match.h), said on stderr; `chosen` gets its description ("" when --markerset was given).
// Throws when no set matches well, naming the closest and the labels nothing names.
ModelSpec load_model_spec(const ModelOptions& options, const Trial& trial, const Params& params, std::string& chosen);
BodyModel load_model(const ModelOptions& options);

struct ParamOptions {
  std::string file;
  std::vector<std::string> overrides;
  std::string coordinates;  // --coordinates: output.coordinates, beating --params and --set
};
void add_param_options(CLI::App* app, ParamOptions& options);
// --coordinates hdm|opensim, for the verbs that write angle or moment files.
void add_coordinates_option(CLI::App* app, ParamOptions& options);
Params load_params(const ParamOptions& options);

struct TrialOptions {
  std::string up = "auto";  // auto | y | z
  bool strict = false;
  std::string skeleton;  // .amc: its .asf
  double amc_rate_hz = 120.0;
};
void add_trial_options(CLI::App* app, TrialOptions& options);
ReadOptions read_options(const TrialOptions& options);

// Pose-fitting options shared by ik, calibrate and analyze; finish_fit_options applies --solver and
// --strict after parsing.
void add_fit_options(CLI::App* app, FitOptions& fit, std::string& solver);
void finish_fit_options(FitOptions& fit, const std::string& solver, bool strict);

// --support contact|distributed|residual (hdm id, hdm analyze, hdm experiment stiff-arm).
void add_support_option(CLI::App* app, std::string& support);
void add_window_option(CLI::App* app, bool& window_plates);
// --flight-filter-hz: the angles' cutoff for a motion with flight phases (DynamicsOptions).
CLI::Option* add_flight_filter_option(CLI::App* app, double& flight_filter_hz);

void print_json(const nlohmann::json& j);

// The exit codes, for the footer of --help.
inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 done; 1 bad input or settings (the message names the file, frame or marker); 2 internal error; 3 the result "
    "failed the quality gate (markers matched, marker RMS, sparse frames, lost recording, residual at its limit, ground force / "
    "weight, energy identity) and nothing was written: --accept-poor writes it anyway, marked as poor.";

// --accept-poor: write a result that failed the quality gate, marked as poor.
void add_accept_poor_option(CLI::App* app, bool& accept_poor);
// A result that failed the quality gate: main prints it and exits with kExitPoorQuality (3).
struct PoorQuality : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Throws PoorQuality listing the failed checks unless the report passed or `accept_poor` (then it is
// marked accepted_poor, and the failures go to stderr).
void enforce_quality(QualityReport& report, bool accept_poor, const std::string& what);

// The run's command line (argv joined by spaces, a word with a space or quote quoted), recorded once by
// main() and written into every output folder's manifest.json.
void set_command_line(int argc, char** argv);
const std::string& command_line();

// SIGINT, SIGTERM and SIGHUP remove the output being staged (hdm::remove_staging_on_signal) and then
// end the process by the same signal, so an interrupted run leaves the previous result whole.
void install_interrupt_cleanup();

// The files the shared options read (the model, a marker-set file, the parameter file), which no
// output may overwrite; with `more` (the verb's own inputs) after them.
std::vector<std::string> input_files(const ModelOptions& model, const ParamOptions& params, std::vector<std::string> more = {});

// This hdm executable's path (/proc/self/exe), empty when it cannot be read.
std::filesystem::path executable_path();

// The CMU 02_01 walk in the shared data folder ($HDM_SHARED_DATA, or ../shared/data beside the
// checkout the executable was built in), or "" when it is absent.
std::string find_shared_file(const std::string& relative);

}  // namespace hdm::cli
