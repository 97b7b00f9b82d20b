// hdm calibrate: fit segment sizes and marker offsets to the subject.
#include <fmt/format.h>

#include <filesystem>
#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/calibrate/calibrate.h"
#include "hdm/calibrate/calibration_report.h"
#include "hdm/core/file_util.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/body_mass.h"

namespace hdm::cli {

void register_calibrate_command(CLI::App& app) {
  struct Opts {
    std::string trial;
    std::string static_trial;
    std::string out = "subject.toml";
    ModelOptions model;
    ParamOptions params;
    TrialOptions trial_options;
    CalibrationOptions calibration;
    std::string solver = "dense";
    bool no_symmetry = false;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cal = app.add_subcommand("calibrate",
                                 "fit segment sizes (m) and marker offsets (m) to the subject from a movement trial and/or a static trial; "
                                 "writes the subject model and <model>_calibration.json");
  cal->add_option("TRIAL", o->trial, "movement trial (.c3d, .trc or .csv); a range-of-motion trial finds joint centres best")
      ->required()
      ->check(CLI::ExistingFile);
  cal->add_option("--static", o->static_trial, "static trial: the subject standing in the neutral pose")->check(CLI::ExistingFile);
  cal->add_option("-o,--out", o->out, "output subject model (.toml)")->capture_default_str();
  add_model_options(cal, o->model);
  add_param_options(cal, o->params);
  add_trial_options(cal, o->trial_options);
  add_fit_options(cal, o->calibration.fit, o->solver);
  cal->add_flag("--no-symmetry", o->no_symmetry, "fit left and right segments separately");
  cal->add_flag("!--no-sole-floor", o->calibration.sole_floor,
                "do not hold a standing foot's sole on the floor (z = 0) during the size update (for trials without a level floor)");
  cal->add_option("--frames", o->calibration.frames, "movement frames in each size update")->check(CLI::Range(3, 5000))->capture_default_str();
  cal->add_option("--rounds", o->calibration.max_rounds, "most pose-fit / update rounds")->check(CLI::Range(1, 50))->capture_default_str();
  cal->add_flag("--json", o->json, "print the calibration report as JSON");
  cal->callback([o] {
    finish_fit_options(o->calibration.fit, o->solver, o->trial_options.strict);
    o->calibration.symmetric = !o->no_symmetry;
    o->calibration.height_m = o->model.height_m;
    ModelOptions start = o->model;
    start.mass_kg.reset();
    const ModelSpec spec = load_model_spec(start);
    const Params params = load_params(o->params);
    const ReadOptions ro = read_options(o->trial_options);
    const Trial motion = read_trial(o->trial, ro);
    Trial still;
    if (!o->static_trial.empty()) still = read_trial(o->static_trial, ro);
    const BodyMass mass =
        choose_body_mass(o->model.mass_kg, motion, o->static_trial.empty() ? nullptr : &still, params.world.gravity_m_s2.norm());
    o->calibration.mass_kg = mass.mass_kg;
    Progress progress("calibration", !o->json);
    const CalibrationResult r = calibrate_subject(spec, motion.markers, o->static_trial.empty() ? nullptr : &still.markers, params,
                                                  o->calibration, [&](int round, int rounds, const std::string&) {
                                                    progress.update(static_cast<double>(round) / (rounds + 1));
                                                  });
    progress.done();
    write_model_file(r.spec, o->out);
    const std::filesystem::path out(o->out);
    const std::string report_path = (out.parent_path() / out.stem()).string() + "_calibration.json";
    Diagnostics mass_notes;
    report_body_mass(mass, r.mass_kg, mass_notes);
    nlohmann::json report = calibration_report_json(r, o->trial, o->static_trial, o->out);
    report["mass_source"] = mass.source;
    report["static_plates_mass_kg"] = mass.static_plates_kg ? nlohmann::json(*mass.static_plates_kg) : nlohmann::json(nullptr);
    write_text_file(report_path, report.dump(2) + "\n");
    if (o->json) {
      print_json(report);
      return;
    }
    fmt::print("{}: marker RMS {:.2f} mm with the starting model, {:.2f} mm calibrated ({} rounds, {:.1f} s)\n", o->trial,
               r.marker_rms_m_start * 1e3, r.marker_rms_m * 1e3, r.iterations, r.seconds);
    fmt::print("subject: height {:.3f} m, mass {:.1f} kg{}\n", r.height_m, r.mass_kg, mass_source_note(mass));
    print_mass_checks(mass_notes);
    fmt::print("segment lengths (m, joint centre to joint centre):\n");
    for (const auto& [name, len] : r.segment_lengths_m) {
      const auto it = r.segment_lengths_m_start.find(name);
      fmt::print("  {:<14} {:.3f}  (start {:.3f})\n", name, len, it == r.segment_lengths_m_start.end() ? 0.0 : it->second);
    }
    for (const auto& d : r.diagnostics.items())
      if (d.severity == Severity::kWarning) fmt::print("  warning: {}\n", d.message);
    fmt::print("wrote {} and {}\n", o->out, report_path);
  });
}

}  // namespace hdm::cli
