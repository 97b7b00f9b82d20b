// The per-frame solvers: hdm.PoseFitter and hdm.InverseDynamicsSolver, what a live loop (a VR
// experiment, a stream) calls once a frame, each owning its ODE world.
#include <fmt/format.h>

#include <chrono>
#include <limits>
#include <mutex>
#include <optional>
#include <span>

#include "common.h"
#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/fit/marker_selection.h"
#include "hdm/stream/live_analysis.h"

namespace hdm::python {
namespace {

struct PyFitter {
  std::shared_ptr<const BodyModel> model;
  Params params;
  std::vector<std::string> labels;
  std::unique_ptr<PoseFitter> fitter;
  bool started = false;
  std::mutex busy;  // one step at a time: a fitter shared by threads is stepped in turn, never at once
};

struct PySolver {
  std::shared_ptr<const BodyModel> model;
  Params params;
  IdOptions options;
  std::unique_ptr<InverseDynamicsSolver> solver;
  Pose last;  // the last target pose given (frame k), for the causal pelvis velocity
  double rate_hz = 0.0;
  bool started = false;
  std::mutex busy;
};

// One frame's markers as the span the fitter takes, without a copy when the array is C-contiguous float64.
std::span<const Vec3> frame_markers(const py::array_t<double, py::array::c_style | py::array::forcecast>& a) {
  return {reinterpret_cast<const Vec3*>(a.data()), static_cast<std::size_t>(a.shape(0))};
}

FitOptions fit_options(bool contacts, const std::vector<std::string>& markers, int substeps, int solver_iterations) {
  FitOptions o;
  o.contacts = contacts;
  o.markers = markers;
  o.substeps = substeps;
  o.solver_iterations = solver_iterations;
  return o;
}

FitFrame fitter_call(PyFitter& f, const py::object& markers, bool start) {
  if (start == false && !f.started) throw Error("PoseFitter.step: call start(markers of the first frame) first");
  const auto a =
      as_array(markers, {static_cast<py::ssize_t>(f.labels.size()), 3}, "PoseFitter: one frame's markers (markers x 3, m; NaN = missing)");
  const std::span<const Vec3> s = frame_markers(a);
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(f.busy);                       // taken without the GIL, so a waiting thread cannot deadlock
  FitFrame out = start ? f.fitter->start(s) : f.fitter->step(s);  // a copy, made while no other step can run
  f.started = true;
  return out;
}

IdFrame solver_step(PySolver& s, const Pose& next, const py::object& velocity, const py::object& angular_velocity) {
  if (!s.started) throw Error("InverseDynamicsSolver.step: call start(pose of frame 0, pose of frame 1, rate_hz) first");
  if (next.q.size() != s.model->dof_count())
    throw InputError(fmt::format("InverseDynamicsSolver.step: the pose has {} DOF, the model {}", next.q.size(), s.model->dof_count()));
  std::optional<Vec3> v, w;
  if (!velocity.is_none()) {
    const auto a = as_array(velocity, {3}, "pelvis_velocity (m/s)");
    v = Vec3(a.at(0), a.at(1), a.at(2));
  }
  if (!angular_velocity.is_none()) {
    const auto a = as_array(angular_velocity, {3}, "pelvis_angular_velocity (rad/s)");
    w = Vec3(a.at(0), a.at(1), a.at(2));
  }
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(s.busy);
  IdStepInput in;
  in.next = &next;
  // Causal by default: the backward difference from the last pose given (the offline loop uses the
  // central difference, one frame of look-ahead: pass it to match it).
  in.pelvis_velocity_W = v ? *v : Vec3((next.root_position_W - s.last.root_position_W) * s.rate_hz);
  in.pelvis_angular_velocity_W =
      w ? *w
        : Vec3(log_so3(next.root_orientation_W.toRotationMatrix() * s.last.root_orientation_W.toRotationMatrix().transpose()) * s.rate_hz);
  IdFrame out = s.solver->step(in);
  s.last = next;
  return out;
}

Eigen::VectorXd joint_power(const IdFrame& f) {
  Eigen::VectorXd p(static_cast<Eigen::Index>(f.joint_torque_W.size()));
  for (std::size_t j = 0; j < f.joint_torque_W.size(); ++j) p[j] = f.joint_torque_W[j].dot(f.omega_rel_W[j]);
  return p;
}

}  // namespace

void bind_solvers(py::module_& m) {
  py::class_<FitFrame>(m, "FitFrame", "One fitted frame: the pose, the model's marker points and their distances to the measured ones.")
      .def_readonly("frame", &FitFrame::frame)
      .def_readonly("pose", &FitFrame::pose)
      .def_property_readonly(
          "q", [](const FitFrame& f) { return copy(f.pose.q); }, "DOF angles (rad)")
      .def_property_readonly(
          "model_markers", [](const FitFrame& f) { return copy(f.model_markers_W); }, "used markers x 3 (m)")
      .def_property_readonly(
          "distance", [](const FitFrame& f) { return copy(f.distance_m); }, "used markers (m); NaN where released")
      .def_property_readonly(
          "tied", [](const FitFrame& f) { return std::vector<bool>(f.tied.begin(), f.tied.end()); }, "used markers: held the fit")
      .def_property_readonly(
          "flags", [](const FitFrame& f) { return static_cast<int>(f.flags); }, "1 marker jump, 2 segment unmarked, 4 marker missing")
      .def("__repr__", [](const FitFrame& f) { return fmt::format("<hdm.FitFrame {}>", f.frame); });

  py::class_<PyFitter>(m, "PoseFitter",
                       "Pose fitting one frame at a time (causal), with its own ODE world: start(first frame's markers) places and "
                       "settles the body, step(markers) fits the next frame. The whole-trial hdm.fit is a loop over it.")
      .def(py::init([](const PyModel& model, const std::vector<std::string>& labels, double rate_hz, const py::object& params,
                       bool contacts, const std::vector<std::string>& markers, int substeps, int first_frame, int solver_iterations) {
             auto f = std::make_unique<PyFitter>();
             f->model = model.model;
             f->params = params_or_default(params);
             f->labels = labels;
             f->fitter = std::make_unique<PoseFitter>(*f->model, f->params, fit_options(contacts, markers, substeps, solver_iterations),
                                                      f->labels, rate_hz, first_frame);
             return f;
           }),
           py::arg("model"), py::arg("labels"), py::arg("rate_hz"), py::arg("params") = py::none(), py::kw_only(),
           py::arg("contacts") = true, py::arg("markers") = std::vector<std::string>{}, py::arg("substeps") = 1, py::arg("first_frame") = 0,
           py::arg("solver_iterations") = 0,
           "`labels`: the marker columns of every frame to come, in order; the model's markers among them are used. "
           "solver_iterations 0 is the dense solver (the default of every stage), n > 0 ODE's quick step.")
      .def(
          "start", [](PyFitter& f, const py::object& markers) { return fitter_call(f, markers, true); }, py::arg("markers"),
          "The first frame (markers x 3, m, world; NaN = missing): the reference pose moved onto its markers and settled.")
      .def(
          "step", [](PyFitter& f, const py::object& markers) { return fitter_call(f, markers, false); }, py::arg("markers"),
          "The next frame (markers x 3, m; NaN = missing): one world step toward its markers.")
      .def_property_readonly(
          "marker_names", [](const PyFitter& f) { return f.fitter->marker_names(); }, "the markers used, in model order")
      .def_property_readonly("frames_done", [](const PyFitter& f) { return f.fitter->frames_done(); })
      .def_property_readonly("diagnostics", [](const PyFitter& f) { return diagnostics_list(f.fitter->diagnostics()); });

  py::class_<IdFrame>(m, "IdFrame", "One step of inverse dynamics (frame k to k + 1): torques, ground forces, residual, joint power.")
      .def_readonly("step", &IdFrame::step)
      .def_property_readonly(
          "tau", [](const IdFrame& f) { return copy(f.tau_nm); }, "DOF generalized torques (N m)")
      .def_property_readonly(
          "qdot", [](const IdFrame& f) { return copy(f.qdot_rad_s); }, "DOF rates (rad/s)")
      .def_property_readonly(
          "stop_torque", [](const IdFrame& f) { return copy(f.stop_torque_nm); },
          "what range-of-motion stops held, per DOF (N m; not in tau)")
      .def_property_readonly(
          "grf",
          [](const IdFrame& f) {
            std::vector<Vec3> v;
            for (const PlateSample& s : f.feet) v.push_back(s.force_W);
            return copy(v);
          },
          "feet x 3: the ground's force on each foot (N)")
      .def_property_readonly(
          "cop",
          [](const IdFrame& f) {
            std::vector<Vec3> v;
            for (const PlateSample& s : f.feet) v.push_back(s.cop_W);
            return copy(v);
          },
          "feet x 3: centre of pressure (m); NaN while unloaded")
      .def_property_readonly(
          "free_moment",
          [](const IdFrame& f) {
            std::vector<double> v;
            for (const PlateSample& s : f.feet) v.push_back(s.free_moment_nm);
            return copy(v);
          },
          "feet: about the vertical through the COP (N m)")
      .def_property_readonly(
          "residual", [](const IdFrame& f) { return copy(std::vector<double>(f.residual.begin(), f.residual.end())); },
          "6: along tx ty tz (N) and pitch roll yaw (N m)")
      .def_property_readonly(
          "joint_torque", [](const IdFrame& f) { return copy(f.joint_torque_W); }, "joints x 3: net joint torque on the child (N m, world)")
      .def_property_readonly(
          "joint_force", [](const IdFrame& f) { return copy(f.joint_force_W); },
          "joints x 3: reaction force of the parent on the child (N)")
      .def_property_readonly(
          "joint_power", [](const IdFrame& f) { return copy(joint_power(f)); },
          "joints: T . omega_rel (W), the joint power the energetics integrate")
      .def_readonly("achieved", &IdFrame::achieved, "the pose the model reached (frame k + 1)")
      .def("__repr__", [](const IdFrame& f) { return fmt::format("<hdm.IdFrame step {}>", f.step); });

  py::class_<PySolver>(m, "InverseDynamicsSolver",
                       "Inverse dynamics one step at a time, with its own ODE world: start(pose 0, pose 1, rate_hz), then "
                       "step(next pose) per frame. support: 'distributed' (the default, the most accurate against force plates), "
                       "'contact' (the paper's solver) or 'residual'.")
      .def(py::init([](const PyModel& model, const py::object& params, const std::string& support, const py::object& like) {
             auto s = std::make_unique<PySolver>();
             s->model = model.model;
             s->params = params_or_default(params);
             s->options.support = rethrow_as<InputError>([&] { return parse_support(support); });
             if (!like.is_none()) {
               // The options a whole-trial run used (the ground's velocity it found, a treadmill's belt).
               s->options = like.cast<const PyDynamics&>().result->id_options;
               s->options.ground_loads.clear();
             }
             if (s->options.support == Support::MeasuredForces)
               throw InputError(
                   "InverseDynamicsSolver: support 'measured' needs the plates of every step; use hdm.inverse_dynamics(grf=...)");
             s->solver = std::make_unique<InverseDynamicsSolver>(*s->model, s->params, s->options);
             return s;
           }),
           py::arg("model"), py::arg("params") = py::none(), py::kw_only(), py::arg("support") = "distributed",
           py::arg("like") = py::none(),
           "like: an hdm.Dynamics whose options (support, the ground's velocity found) the solver takes, to step as that run did.")
      .def(
          "start",
          [](PySolver& s, const Pose& first, const Pose& second, double rate_hz, const std::optional<Pose>& third) {
            if (first.q.size() != s.model->dof_count() || second.q.size() != s.model->dof_count() ||
                (third && third->q.size() != s.model->dof_count()))
              throw InputError("InverseDynamicsSolver.start: the poses are not of this model (DOF count)");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(s.busy);
            s.solver->start(first, third ? start_velocity_pose({first, second, *third}) : second, rate_hz);
            s.last = second;
            s.rate_hz = rate_hz;
            s.started = true;
          },
          py::arg("first"), py::arg("second"), py::arg("rate_hz"), py::arg("third") = py::none(),
          "Places the model at pose 0 moving toward pose 1 (rate in Hz); with third (pose 2), with pose 0's own velocity from the "
          "three, as the whole-trial call starts.")
      .def("step", &solver_step, py::arg("next"), py::arg("pelvis_velocity") = py::none(), py::arg("pelvis_angular_velocity") = py::none(),
           "The step to the next pose. The pelvis velocity at the next pose defaults to the backward difference from the "
           "last pose given (causal); the whole-trial call passes the central difference (m/s, rad/s, world).")
      .def_property_readonly("steps_done", [](const PySolver& s) { return s.solver->steps_done(); });

  struct PyLive {
    std::shared_ptr<const BodyModel> model;
    Params params;
    std::unique_ptr<LiveAnalyzer> live;
    std::mutex busy;
    std::uint64_t next_frame = 0;
  };
  auto record_dict = [](const LiveRecord& r) {
    py::dict d;
    d["frame"] = r.frame;
    d["capture_time_us"] = r.capture_time_us;
    d["q"] = copy(r.pose.q);
    d["root"] = py::make_tuple(copy(r.pose.root_position_W), quat_wxyz(r.pose.root_orientation_W));
    d["has_dynamics"] = r.has_dynamics;
    d["tau"] = copy(r.tau_nm);
    std::vector<Vec3> grf, cop;
    for (const PlateSample& f : r.feet) grf.push_back(f.force_W), cop.push_back(f.cop_W);
    d["grf"] = copy(grf);
    d["cop"] = copy(cop);
    d["residual"] = copy(std::vector<double>(r.residual.begin(), r.residual.end()));
    d["joint_power"] = copy(r.joint_power_w);
    d["work_positive_j"] = copy(r.positive_work_j);
    d["work_negative_j"] = copy(r.negative_work_j);
    d["total_positive_work_j"] = r.total_positive_work_j;
    d["total_negative_work_j"] = r.total_negative_work_j;
    d["marker_rms_m"] = r.marker_rms_m;
    return d;
  };
  py::class_<PyLive>(m, "LiveAnalyzer",
                     "hdm stream's live analysis in-process (docs/stream.md): push(markers) per frame fits it, low-passes causally, "
                     "steps inverse dynamics and integrates joint power; it returns the record now complete (a dict with q, tau, grf, "
                     "cop, residual, joint_power, work_positive_j, ...), or None while the delay fills.")
      .def(py::init([](const PyModel& model, const std::vector<std::string>& labels, double rate_hz, const py::object& params,
                       int delay_frames, double filter_hz, const std::string& support) {
             auto l = std::make_unique<PyLive>();
             l->model = model.model;
             l->params = params_or_default(params);
             LiveOptions o;
             o.delay_frames = delay_frames;
             o.filter_hz = filter_hz;
             o.support = rethrow_as<InputError>([&] { return parse_support(support); });
             l->live = std::make_unique<LiveAnalyzer>(*l->model, l->params, o, labels, rate_hz);
             return l;
           }),
           py::arg("model"), py::arg("labels"), py::arg("rate_hz"), py::arg("params") = py::none(), py::kw_only(),
           py::arg("delay_frames") = 0, py::arg("filter_hz") = 8.0, py::arg("support") = "distributed")
      .def(
          "push",
          [record_dict](PyLive& l, const py::object& markers, std::optional<std::uint64_t> frame,
                        std::int64_t capture_time_us) -> py::object {
            const auto a =
                as_array(markers, {static_cast<py::ssize_t>(l.live->labels().size()), 3}, "LiveAnalyzer.push: markers (markers x 3, m)");
            MarkerFrame f;
            f.frame = frame ? *frame : l.next_frame;
            f.capture_time_us = capture_time_us;
            const double* p = a.data();
            f.markers_W.resize(l.live->labels().size());
            for (std::size_t i = 0; i < f.markers_W.size(); ++i) {
              Vec3 v(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
              if (!v.allFinite()) v.setConstant(std::numeric_limits<double>::quiet_NaN());
              f.markers_W[i] = v;
            }
            std::optional<LiveRecord> out;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(l.busy);
              if (const LiveRecord* r = l.live->push(f)) out = *r;
            }
            l.next_frame = f.frame + 1;
            if (!out) return py::none();
            return record_dict(*out);
          },
          py::arg("markers"), py::arg("frame") = py::none(), py::arg("capture_time_us") = 0,
          "One frame (markers x 3, m, in the labels' order; NaN = missing), numbered `frame` (default: the next). A gap in the "
          "numbers restarts inverse dynamics.")
      .def(
          "flush",
          [record_dict](PyLive& l) {
            py::list out;
            for (const LiveRecord& r : l.live->flush()) out.append(record_dict(r));
            return out;
          },
          "The records the delay still holds, at the end of a stream.")
      .def_property_readonly("dof_names", [](const PyLive& l) { return l.live->dof_names(); })
      .def_property_readonly("joint_names", [](const PyLive& l) { return l.live->joint_names(); })
      .def_property_readonly("foot_names", [](const PyLive& l) { return l.live->foot_names(); })
      .def_property_readonly("gaps", [](const PyLive& l) { return l.live->gaps(); });

  // The binding's overhead, measured: the same per-frame loop in C++ (no Python between frames), for
  // benchmarks that compare it with a Python loop over PoseFitter.step in the same process.
  m.def(
      "_cpp_fit_loop_seconds",
      [](const PyModel& model, const Trial& trial, const py::object& params, int frames) {
        const Params p = params_or_default(params);
        return without_gil([&] {
          PoseFitter f(*model.model, p, FitOptions{}, trial.markers.labels, trial.markers.rate_hz);
          const int M = trial.markers.markers();
          const int n = std::min(frames, trial.markers.frames());
          f.start(std::span<const Vec3>(&trial.markers.positions_W[0], M));
          const auto t0 = std::chrono::steady_clock::now();
          for (int k = 1; k < n; ++k) f.step(std::span<const Vec3>(&trial.markers.positions_W[static_cast<std::size_t>(k) * M], M));
          return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        });
      },
      py::arg("model"), py::arg("trial"), py::arg("params") = py::none(), py::arg("frames") = 1 << 30);
  m.def(
      "_cpp_id_loop_seconds",
      [](const PyModel& model, const PyTrack& track, const py::object& params, const std::string& support, int steps) {
        const Params p = params_or_default(params);
        IdOptions o;
        o.support = parse_support(support);
        return without_gil([&] {
          InverseDynamicsSolver s(*model.model, p, o);
          const PoseTrack& t = *track.track;
          const int n = std::min(steps, t.frames() - 1);
          s.start(t.poses[0], t.poses[1], t.rate_hz);
          IdStepInput in;
          const auto t0 = std::chrono::steady_clock::now();
          for (int k = 0; k < n; ++k) {
            in.next = &t.poses[static_cast<std::size_t>(k + 1)];
            pelvis_velocity(t, k + 1, in.pelvis_velocity_W, in.pelvis_angular_velocity_W);
            s.step(in);
          }
          return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        });
      },
      py::arg("model"), py::arg("track"), py::arg("params") = py::none(), py::arg("support") = "distributed", py::arg("steps") = 1 << 30);
}

}  // namespace hdm::python
