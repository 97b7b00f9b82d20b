// The whole-trial calls: hdm.calibrate, hdm.fit, hdm.inverse_dynamics, hdm.energetics and
// hdm.analyze, each the library's stage (the same calls as hdm calibrate / ik / id / analyze), and
// their results.
#include <fmt/format.h>

#include <optional>

#include <nlohmann/json.hpp>

#include "common.h"
#include "hdm/calibrate/calibration_report.h"
#include "hdm/core/error.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/fit/fit_output.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/pipeline/analysis_output.h"
#include "hdm/pipeline/stages.h"

namespace hdm::python {

PyDynamics make_dynamics(std::shared_ptr<const DynamicsResult> result, std::shared_ptr<const BodyModel> model, std::string trial_path) {
  PyDynamics d;
  const IdResult& id = result->id;
  const int feet = static_cast<int>(id.grf_W.size());
  const int steps = id.steps();
  d.grf.resize(static_cast<std::size_t>(feet) * steps * 3);
  d.cop.resize(d.grf.size());
  d.free_moment.resize(static_cast<std::size_t>(feet) * steps);
  for (int f = 0; f < feet; ++f)
    for (int k = 0; k < steps; ++k) {
      for (int c = 0; c < 3; ++c) {
        d.grf[(static_cast<std::size_t>(f) * steps + k) * 3 + c] = id.grf_W[f](k, c);
        d.cop[(static_cast<std::size_t>(f) * steps + k) * 3 + c] = id.cop_W[f](k, c);
      }
      d.free_moment[static_cast<std::size_t>(f) * steps + k] = id.free_moment_nm[f][k];
    }
  d.result = std::move(result);
  d.model = std::move(model);
  d.trial_path = std::move(trial_path);
  return d;
}

namespace {

// A trial argument: an hdm.Trial or a path to read.
std::shared_ptr<const Trial> trial_arg(const py::object& value, const std::string& what) {
  if (value.is_none()) return nullptr;
  if (py::isinstance<Trial>(value)) return value.cast<std::shared_ptr<Trial>>();
  if (py::isinstance<py::str>(value) || py::hasattr(value, "__fspath__")) {
    const std::string path = py::str(py::module_::import("os").attr("fspath")(value));
    return without_gil([&] { return std::make_shared<const Trial>(read_trial(path)); });
  }
  throw InputError(fmt::format("{}: expected an hdm.Trial or a path, got {}", what, std::string(py::str(py::type::of(value)))));
}

std::string path_arg(const py::object& value) {
  if (value.is_none()) return {};
  return py::str(py::module_::import("os").attr("fspath")(value));
}

FitOptions fit_options(bool contacts, const std::vector<std::string>& markers, int first, int last, int solver_iterations) {
  FitOptions o;
  o.contacts = contacts;
  o.markers = markers;
  o.first_frame = first;
  o.last_frame = last;
  o.solver_iterations = solver_iterations;
  return o;
}

// The starting model of an analysis or a calibration, as the CLI makes it: the given model or the
// default, the marker set given or chosen from the trial's labels (`chosen` gets its description).
ModelSpec start_spec(const py::object& model, const py::object& markerset, const Trial& trial, const Params& params, std::string& chosen) {
  ModelSpec spec;
  std::string model_path;
  if (model.is_none()) {
    spec = default_model_spec();
  } else if (py::isinstance<PyModel>(model)) {
    const PyModel& pm = model.cast<const PyModel&>();
    spec = pm.model->spec();
    model_path = pm.path.empty() ? std::string("the model given") : pm.path;
  } else {
    model_path = path_arg(model);
    spec = read_model_file(model_path);
  }
  chosen.clear();
  if (!markerset.is_none()) {
    apply_markerset(spec, load_markerset(path_arg(markerset)));
    return spec;
  }
  chosen = choose_trial_markerset(spec, model_path, trial, params).describe();
  return spec;
}

const PyModel& model_arg(const py::object& model) {
  if (!py::isinstance<PyModel>(model))
    throw InputError("expected an hdm.Model (hdm.Model.default(), hdm.Model.load(path), hdm.calibrate(...))");
  return model.cast<const PyModel&>();
}

Support support_arg(const std::string& support, bool measured) {
  return rethrow_as<InputError>([&] { return choose_support(support, measured); });
}

py::object analysis_summary_py(const PyAnalysis& a) {
  return to_python(analysis_summary(*a.result, AnalysisContext{a.trial_path, a.static_path, {}}));
}

// As hdm id and hdm analyze take --filter-hz and --flight-filter-hz: filter_hz alone sets the cutoff
// for every motion; neither keeps DynamicsOptions' (6 Hz, 10 Hz for a motion with flights).
void set_filters(DynamicsOptions& dyn, std::optional<double> filter_hz, std::optional<double> flight_filter_hz) {
  if (filter_hz) dyn.filter_hz = dyn.flight_filter_hz = *filter_hz;
  if (flight_filter_hz) dyn.flight_filter_hz = *flight_filter_hz;
}

}  // namespace

void bind_stages(py::module_& m) {
  m.def(
      "calibrate",
      [](const py::object& trial_obj, std::optional<double> mass_kg, const py::object& static_obj, const py::object& markerset,
         std::optional<double> height_m, const py::object& model, const py::object& params_obj, const py::object& progress) {
        const Params params = params_or_default(params_obj);
        const auto trial = trial_arg(trial_obj, "calibrate: trial");
        const auto still = trial_arg(static_obj, "calibrate: static");
        std::string chosen;
        ModelSpec start = start_spec(model, markerset, *trial, params, chosen);
        if (height_m) start.subject.height_m = *height_m;
        CalibrateStageOptions o;
        o.trial = trial->source_path;
        o.static_trial = still ? still->source_path : std::string();
        o.motion = trial.get();
        o.still = still.get();
        o.calibration.mass_kg = mass_kg;
        o.calibration.height_m = height_m;
        auto cb = stage_progress(progress);
        auto r = without_gil([&] { return run_calibrate_stage(start, params, o, cb); });
        r.markerset = chosen;
        PyModel pm{std::make_shared<const BodyModel>(BodyModel::compile(r.calibration.spec)), ""};
        return py::make_tuple(pm, to_python(calibrate_stage_json(r, o, "")));
      },
      py::arg("trial"), py::kw_only(), py::arg("mass_kg") = py::none(), py::arg("static") = py::none(), py::arg("markerset") = py::none(),
      py::arg("height_m") = py::none(), py::arg("model") = py::none(), py::arg("params") = py::none(), py::arg("progress") = py::none(),
      "Fits the body to the subject (segment sizes, marker offsets; joint centres from a static trial) as hdm calibrate does: "
      "returns (model, report), the report a dict equal to <stem>_calibration.json. trial and static are hdm.Trial objects or "
      "paths; mass_kg defaults to the file's record, else the fitted volumes; without markerset the set is chosen from the "
      "trial's labels. progress(stage, done, total) is called as it goes.");

  m.def(
      "fit",
      [](const py::object& model_obj, const py::object& trial_obj, const py::object& params_obj, bool contacts,
         const std::vector<std::string>& markers, int first, int last, int solver_iterations, const py::object& progress) {
        const PyModel& pm = model_arg(model_obj);
        const Params params = params_or_default(params_obj);
        const auto trial = trial_arg(trial_obj, "fit: trial");
        const FitOptions o = fit_options(contacts, markers, first, last, solver_iterations);
        auto cb = frame_progress(progress, "pose fitting");
        auto fit = without_gil([&] { return std::make_shared<const FitResult>(fit_poses(pm.get(), trial->markers, params, o, cb)); });
        auto track = std::shared_ptr<const PoseTrack>(fit, &fit->track);
        return make_track(track, fit, pm.model, trial->source_path);
      },
      py::arg("model"), py::arg("trial"), py::arg("params") = py::none(), py::kw_only(), py::arg("contacts") = true,
      py::arg("markers") = std::vector<std::string>{}, py::arg("first") = 0, py::arg("last") = -1, py::arg("solver_iterations") = 0,
      py::arg("progress") = py::none(),
      "Pose fitting of every frame (first..last, 0-based, inclusive; -1 = the last) as hdm ik does (the dense solver): a "
      "PoseTrack with the marker figures. contacts=False for treadmill trials; markers: names or groups to use.");

  py::class_<PyDynamics>(m, "Dynamics",
                         "Inverse dynamics of a track, as hdm id runs it (low-pass, floor, inverse dynamics, events, replays, "
                         "plates). Per step k (frame k to k + 1). Arrays are read-only views.")
      .def_property_readonly("support", [](const PyDynamics& d) { return std::string(support_name(d.result->id.support)); })
      .def_property_readonly(
          "time_s", [](py::object self) { return view(self.cast<const PyDynamics&>().result->id.time_s, self); }, "steps (s)")
      .def_property_readonly("dof_names", [](const PyDynamics& d) { return d.result->id.dof_names; })
      .def_property_readonly("joint_names", [](const PyDynamics& d) { return d.result->id.joint_names; })
      .def_property_readonly("foot_names", [](const PyDynamics& d) { return d.result->id.foot_names; })
      .def_property_readonly(
          "tau", [](py::object self) { return view(self.cast<const PyDynamics&>().result->id.tau_nm, self); },
          "steps x DOF generalized torques (N m)")
      .def_property_readonly(
          "qdot", [](py::object self) { return view(self.cast<const PyDynamics&>().result->id.qdot_rad_s, self); },
          "steps x DOF rates (rad/s)")
      .def_property_readonly(
          "grf",
          [](py::object self) {
            const PyDynamics& d = self.cast<const PyDynamics&>();
            constexpr py::ssize_t s = sizeof(double);
            const py::ssize_t steps = d.result->id.steps();
            return view(d.grf.data(), {static_cast<py::ssize_t>(d.result->id.grf_W.size()), steps, 3}, {3 * s * steps, 3 * s, s}, self);
          },
          "feet x steps x 3: the ground's force on each foot (N, world)")
      .def_property_readonly(
          "cop",
          [](py::object self) {
            const PyDynamics& d = self.cast<const PyDynamics&>();
            constexpr py::ssize_t s = sizeof(double);
            const py::ssize_t steps = d.result->id.steps();
            return view(d.cop.data(), {static_cast<py::ssize_t>(d.result->id.cop_W.size()), steps, 3}, {3 * s * steps, 3 * s, s}, self);
          },
          "feet x steps x 3: centre of pressure (m); NaN while the foot carries nothing")
      .def_property_readonly(
          "free_moment",
          [](py::object self) {
            const PyDynamics& d = self.cast<const PyDynamics&>();
            constexpr py::ssize_t s = sizeof(double);
            const py::ssize_t steps = d.result->id.steps();
            return view(d.free_moment.data(), {static_cast<py::ssize_t>(d.result->id.free_moment_nm.size()), steps}, {s * steps, s}, self);
          },
          "feet x steps (N m), about the vertical through the COP")
      .def_property_readonly(
          "residual", [](py::object self) { return view(self.cast<const PyDynamics&>().result->id.residual, self); },
          "steps x 6: along tx ty tz (N) and pitch roll yaw (N m)")
      .def_property_readonly(
          "reactions", [](py::object self) { return view_joints(self.cast<const PyDynamics&>().result->id.joint_force_W, self); },
          "steps x joints x 3: the reaction force the parent exerts on the child (N, world)")
      .def_property_readonly(
          "joint_torque", [](py::object self) { return view_joints(self.cast<const PyDynamics&>().result->id.joint_torque_W, self); },
          "steps x joints x 3: net joint torque on the child about the joint centre (N m, world)")
      .def_property_readonly(
          "track",
          [](const PyDynamics& d) {
            return make_track(std::shared_ptr<const PoseTrack>(d.result, &d.result->track), nullptr, d.model, d.trial_path);
          },
          "the poses inverse dynamics ran on (low-passed, on the floor)")
      .def_property_readonly(
          "events", [](const PyDynamics& d) { return d.result->events; }, "foot events: the trial's, else found from the motion")
      .def_property_readonly(
          "strides", [](const PyDynamics& d) { return static_cast<int>(d.result->strides.size()); }, "complete strides")
      .def_property_readonly("mean_vertical_grf_over_weight",
                             [](const PyDynamics& d) { return d.result->id.mean_vertical_grf_over_weight; })
      .def_property_readonly("peak_vertical_grf_over_weight",
                             [](const PyDynamics& d) { return peak_vertical_grf_over_weight(d.result->id); })
      .def_property_readonly("both_feet_loaded_fraction", [](const PyDynamics& d) { return d.result->both_feet_loaded_fraction; })
      .def_property_readonly(
          "summary", [](const PyDynamics& d) { return to_python(id_summary_json(*d.result, d.trial_path)); },
          "the figures of id_summary.json (without the provenance)")
      .def_property_readonly("diagnostics", [](const PyDynamics& d) { return diagnostics_list(d.result->diagnostics); })
      .def("__repr__", [](const PyDynamics& d) {
        return fmt::format("<hdm.Dynamics {}: {} steps, mean vertical GRF {:.3f} of the weight>", support_name(d.result->id.support),
                           d.result->id.steps(), d.result->id.mean_vertical_grf_over_weight);
      });

  m.def(
      "inverse_dynamics",
      [](const py::object& model_obj, const PyTrack& track, const std::string& support, const py::object& grf,
         const py::object& compare_grf, const py::object& trial_obj, const py::object& params_obj, std::optional<double> filter_hz,
         std::optional<double> flight_filter_hz, bool replay, const std::string& window, const py::object& progress) {
        const PyModel& pm = model_arg(model_obj);
        const Params params = params_or_default(params_obj);
        if (window != "plates" && window != "all") throw InputError(fmt::format("window '{}': plates or all", window));
        if (!grf.is_none() && !compare_grf.is_none())
          throw InputError("inverse_dynamics: give grf (applied) or compare_grf (compared), not both");
        const auto trial = trial_arg(trial_obj, "inverse_dynamics: trial");
        DynamicsOptions dyn;
        set_filters(dyn, filter_hz, flight_filter_hz);
        dyn.replay = replay;
        dyn.window_plates = window == "plates";
        // As hdm id: a trial's own plates are compared (or applied with grf=trial), a GRF file applied or compared.
        bool measured = false;
        if (!grf.is_none()) {
          measured = true;
          if (py::isinstance<Trial>(grf)) {
            const auto& t = grf.cast<const Trial&>();
            if (t.force_plates.empty()) throw InputError(fmt::format("{}: the trial has no force plates", t.source_path));
            dyn.plates = trial_plates(t);
          } else {
            dyn.plates = read_grf_plates(path_arg(grf), {});
          }
        } else if (!compare_grf.is_none()) {
          dyn.plates = read_grf_plates(path_arg(compare_grf), {});
        } else if (trial) {
          dyn.plates = trial_plates(*trial);
        }
        if (trial) dyn.events = trial->events;
        dyn.id.support = support_arg(support, measured);
        if (dyn.id.support != Support::MeasuredForces && !stands_on_floor(dyn.id.support)) dyn.plates = {};
        auto cb = frame_progress(progress, "inverse dynamics");
        auto result =
            without_gil([&] { return std::make_shared<const DynamicsResult>(run_dynamics(pm.get(), params, *track.track, dyn, cb)); });
        return make_dynamics(result, pm.model, trial ? trial->source_path : track.trial_path);
      },
      py::arg("model"), py::arg("track"), py::kw_only(), py::arg("support") = "distributed", py::arg("grf") = py::none(),
      py::arg("compare_grf") = py::none(), py::arg("trial") = py::none(), py::arg("params") = py::none(), py::arg("filter_hz") = py::none(),
      py::arg("flight_filter_hz") = py::none(), py::arg("replay") = true, py::arg("window") = "plates", py::arg("progress") = py::none(),
      "Inverse dynamics as hdm id runs it. support: 'distributed' (default), 'contact' or 'residual'; grf applies measured "
      "forces (an OpenSim GRF .mot path, or a Trial with force plates); compare_grf compares a GRF .mot without applying it; "
      "trial gives the trial's events and plates (compared). filter_hz: the low-pass of the angles (Hz, 0: off; default 6, or "
      "flight_filter_hz, default 10, for a motion with flight phases; filter_hz alone applies to every motion).");

  py::class_<PyEnergetics>(m, "Energetics", "Joint power and mechanical work (N samples, the steps of inverse dynamics).")
      .def_property_readonly("time_s", [](py::object self) { return view(self.cast<const PyEnergetics&>().input->time_s, self); })
      .def_property_readonly("dof_names", [](const PyEnergetics& e) { return e.input->dof_names; })
      .def_property_readonly("joint_names", [](const PyEnergetics& e) { return e.input->joint_names; })
      .def_property_readonly(
          "dof_power", [](py::object self) { return view(self.cast<const PyEnergetics&>().result->dof_power_w, self); },
          "N x DOF: tau_i qdot_i (W)")
      .def_property_readonly(
          "joint_power", [](py::object self) { return view(self.cast<const PyEnergetics&>().result->joint_power_w, self); },
          "N x joints: T . omega_rel (W)")
      .def_property_readonly(
          "total_power", [](py::object self) { return view(self.cast<const PyEnergetics&>().result->total_power_w, self); },
          "N: the sum of the joint powers (W)")
      .def_property_readonly(
          "work", [](const PyEnergetics& e) { return to_python(energetics_to_json(*e.result, *e.input)); },
          "work per DOF, joint, stride and in total (J and J/kg), as summary.json's energetics");

  m.def(
      "energetics",
      [](const py::object& model_obj, const PyDynamics& dynamics) {
        const PyModel& pm = model_arg(model_obj);
        auto input = std::make_shared<const PowerInput>(power_input(dynamics.result->id, pm.get().total_mass_kg()));
        auto result = without_gil(
            [&] { return std::make_shared<const EnergeticsResult>(compute_energetics(*input, dynamics.result->strides, nullptr)); });
        return PyEnergetics{result, input};
      },
      py::arg("model"), py::arg("dynamics"),
      "Joint power and work over the whole trial and per stride (as hdm analyze with --window all).");

  py::class_<PyAnalysis>(m, "Analysis", "The whole analysis of a trial (hdm analyze): every stage's result and the summary.")
      .def_property_readonly(
          "model",
          [](const PyAnalysis& a) {
            return PyModel{a.result->model, ""};
          },
          "the subject model used")
      .def_property_readonly(
          "track",
          [](const PyAnalysis& a) {
            auto fit = std::shared_ptr<const FitResult>(a.result, &a.result->fit);
            return make_track(std::shared_ptr<const PoseTrack>(a.result, &a.result->fit.track), fit, a.result->model, a.trial_path);
          },
          "the fitted poses (ik/angles.mot)")
      .def_property_readonly("dynamics",
                             [](const PyAnalysis& a) {
                               return make_dynamics(std::shared_ptr<const DynamicsResult>(a.result, &a.result->dynamics), a.result->model,
                                                    a.trial_path);
                             })
      .def_property_readonly("energetics",
                             [](const PyAnalysis& a) {
                               return PyEnergetics{std::shared_ptr<const EnergeticsResult>(a.result, &a.result->energetics),
                                                   std::shared_ptr<const PowerInput>(a.result, &a.result->power)};
                             })
      .def_property_readonly(
          "calibration",
          [](const PyAnalysis& a) -> py::object {
            if (!a.result->calibration) return py::none();
            return to_python(calibration_report_json(*a.result->calibration, a.trial_path, a.static_path, ""));
          },
          "the calibration report (None with a subject model)")
      .def(
          "gait_cycle",
          [](const PyAnalysis& a, const std::string& quantity, const std::string& side) -> py::object {
            const GaitCurve* c = a.result->gait.find(quantity, side);
            if (!c) return py::none();
            py::dict d;
            d["quantity"] = c->quantity, d["side"] = c->side, d["unit"] = c->unit;
            std::vector<double> percent(c->mean.size());
            for (std::size_t i = 0; i < percent.size(); ++i)
              percent[i] = 100.0 * static_cast<double>(i) / static_cast<double>(percent.size() - 1);
            d["percent"] = copy(percent), d["mean"] = copy(c->mean), d["sd"] = copy(c->sd);
            d["n"] = c->n;
            py::list strides;
            for (const auto& s : c->strides) strides.append(copy(s));
            d["strides"] = strides;
            return d;
          },
          py::arg("quantity"), py::arg("side"),
          "One curve over the gait cycle (gait_cycle.csv): {'quantity', 'side', 'unit', 'percent' (101 points), 'mean', 'sd', "
          "'n', 'strides'} for quantity e.g. 'knee_flexion_angle' (deg), 'knee_flexion_moment' (N m/kg), side 'left' or 'right'; "
          "None when the trial has no such curve.")
      .def_property_readonly(
          "gait_quantities",
          [](const PyAnalysis& a) {
            std::vector<std::pair<std::string, std::string>> out;
            for (const GaitCurve& c : a.result->gait.curves) out.emplace_back(c.quantity, c.side);
            return out;
          },
          "every (quantity, side) gait_cycle() has")
      .def_property_readonly("summary", &analysis_summary_py, "a dict equal to summary.json")
      .def_property_readonly("diagnostics", [](const PyAnalysis& a) { return diagnostics_list(a.result->diagnostics); })
      .def_property_readonly(
          "quality_passed", [](const PyAnalysis& a) { return a.result->quality.passed(); },
          "the quality gate's verdict (the CLI refuses to write a failing result without --accept-poor)")
      .def_property_readonly("params", [](const PyAnalysis& a) { return a.params; })
      .def(
          "write",
          [](const PyAnalysis& a, const py::object& dir) {
            const std::string d = path_arg(dir);
            without_gil([&] {
              write_analysis(d, *a.result, a.params, AnalysisContext{a.trial_path, a.static_path, "hdm.analyze (Python)"});
            });
          },
          py::arg("dir"),
          "Writes what hdm analyze writes (ik/, id/, power.sto, summary.json, report.html, manifest.json), the folder whole.")
      .def("__repr__", [](const PyAnalysis& a) {
        return fmt::format("<hdm.Analysis '{}': {} frames, {:.1f} kg, {} strides>", a.trial_path, a.result->fit.frames(),
                           a.result->model->total_mass_kg(), a.result->dynamics.strides.size());
      });

  m.def(
      "analyze",
      [](const py::object& trial_obj, std::optional<double> mass_kg, const py::object& static_obj, const py::object& model,
         const py::object& markerset, std::optional<double> height_m, const std::string& support, const py::object& grf,
         const py::object& compare_grf, bool force_plates, const py::object& params_obj, std::optional<double> filter_hz,
         std::optional<double> flight_filter_hz, bool replay, const std::string& window, bool contacts, const std::vector<std::string>& markers, const py::object& progress) {
        const Params params = params_or_default(params_obj);
        if (window != "plates" && window != "all") throw InputError(fmt::format("window '{}': plates or all", window));
        const int given = !grf.is_none() + !compare_grf.is_none() + force_plates;
        if (given > 1) throw InputError("analyze: give one of grf, compare_grf and force_plates");
        const auto trial = trial_arg(trial_obj, "analyze: trial");
        const auto still = trial_arg(static_obj, "analyze: static");
        AnalysisOptions ao;
        ao.fit = fit_options(contacts, markers, 0, -1, 0);
        set_filters(ao.dynamics, filter_hz, flight_filter_hz);
        ao.dynamics.replay = replay;
        ao.dynamics.window_plates = window == "plates";
        ao.calibrate = model.is_none();
        ao.calibration.mass_kg = mass_kg;
        ao.calibration.height_m = height_m;
        ao.dynamics.id.support = support_arg(support, !grf.is_none() || force_plates);
        if (!grf.is_none()) ao.dynamics.plates = read_grf_plates(path_arg(grf), {});
        if (!compare_grf.is_none()) ao.dynamics.plates = read_grf_plates(path_arg(compare_grf), {});
        std::string chosen;
        ModelSpec spec = start_spec(model, markerset, *trial, params, chosen);
        // As hdm analyze: a model given is used as it is, its mass set when mass_kg is given; the
        // default model is calibrated, rescaled to the mass at the end.
        if (!ao.calibrate && mass_kg) spec.subject.mass_kg = *mass_kg;
        if (height_m) spec.subject.height_m = *height_m;
        auto cb = stage_progress(progress);
        auto result = without_gil([&] {
          auto r = std::make_shared<AnalysisResult>(analyze_trial(spec, *trial, still.get(), params, ao, cb));
          r->markerset = chosen;
          return r;
        });
        return PyAnalysis{result, params, trial->source_path, still ? still->source_path : std::string()};
      },
      py::arg("trial"), py::kw_only(), py::arg("mass_kg") = py::none(), py::arg("static") = py::none(), py::arg("model") = py::none(),
      py::arg("markerset") = py::none(), py::arg("height_m") = py::none(), py::arg("support") = "distributed", py::arg("grf") = py::none(),
      py::arg("compare_grf") = py::none(), py::arg("force_plates") = false, py::arg("params") = py::none(), py::arg("filter_hz") = py::none(),
      py::arg("flight_filter_hz") = py::none(), py::arg("replay") = true, py::arg("window") = "plates", py::arg("contacts") = true, py::arg("markers") = std::vector<std::string>{},
      py::arg("progress") = py::none(),
      "The whole analysis as hdm analyze runs it: calibration (unless model is given), pose fitting, inverse dynamics, the "
      "replays, energetics and the gait analysis. trial and static: hdm.Trial objects or paths; model: an hdm.Model or a "
      "model file (used as it is, not calibrated). The result's summary equals the summary.json hdm analyze writes.");
}

}  // namespace hdm::python
