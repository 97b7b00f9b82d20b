// hdm.Model (the compiled body), hdm.Pose, hdm.SegmentPoses and hdm.PoseTrack.
#include <fmt/format.h>

#include <cmath>

#include "common.h"
#include "hdm/core/error.h"
#include "hdm/model/default_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"

namespace hdm::python {

PyTrack make_track(std::shared_ptr<const PoseTrack> track, std::shared_ptr<const FitResult> fit, std::shared_ptr<const BodyModel> model,
                   std::string trial_path) {
  PyTrack t;
  const int frames = track->frames();
  const int dofs = model->dof_count();
  t.q.resize(frames, dofs);
  t.root.resize(frames, 7);
  for (int k = 0; k < frames; ++k) {
    const Pose& p = track->poses[k];
    t.q.row(k) = p.q.transpose();
    const Quat& o = p.root_orientation_W;
    t.root.row(k) << p.root_position_W.x(), p.root_position_W.y(), p.root_position_W.z(), o.w(), o.x(), o.y(), o.z();
  }
  t.track = std::move(track);
  t.fit = std::move(fit);
  t.model = std::move(model);
  t.trial_path = std::move(trial_path);
  return t;
}

namespace {

std::shared_ptr<const BodyModel> compile(ModelSpec spec) {
  return std::make_shared<const BodyModel>(BodyModel::compile(std::move(spec)));
}

Pose make_pose(const BodyModel& model, const py::object& q, const py::object& root_position, const py::object& root_orientation) {
  Pose p = reference_pose(model);
  if (!q.is_none()) {
    const auto a = as_array(q, {model.dof_count()}, "pose q (one angle per DOF, rad)");
    p.q = Eigen::Map<const Eigen::VectorXd>(a.data(), model.dof_count());
  }
  if (!root_position.is_none()) {
    const auto a = as_array(root_position, {3}, "root_position (m)");
    p.root_position_W = Vec3(a.at(0), a.at(1), a.at(2));
  }
  if (!root_orientation.is_none()) p.root_orientation_W = quat_from(root_orientation, "root_orientation (w, x, y, z)");
  if (!p.q.allFinite() || !p.root_position_W.allFinite()) throw InputError("pose: every angle and the root position must be finite");
  return p;
}

py::list names_of(const auto& items) {
  py::list out;
  for (const auto& i : items) out.append(i.name);
  return out;
}

// Segment poses of one pose, as (segments x 3, segments x 3 x 3) arrays.
void place(const BodyModel& model, const Pose& pose, double* p, double* R) {
  const SegmentPoses sp = forward_kinematics(model, pose);
  for (std::size_t s = 0; s < sp.p_W.size(); ++s) {
    for (int i = 0; i < 3; ++i) {
      p[3 * s + i] = sp.p_W[s][i];
      for (int j = 0; j < 3; ++j) R[9 * s + 3 * i + j] = sp.R_W[s](i, j);
    }
  }
}

}  // namespace

void bind_model(py::module_& module) {
  py::class_<Pose>(
      module, "Pose",
      "A body pose: the root (pelvis) position (m) and orientation (quaternion w, x, y, z) in the world, and one angle per DOF (rad).")
      .def_property_readonly(
          "q", [](const Pose& p) { return copy(p.q); }, "DOF angles (rad), in Model.dof_names order")
      .def_property_readonly(
          "root_position", [](const Pose& p) { return copy(p.root_position_W); }, "pelvis position (m, world, z up)")
      .def_property_readonly(
          "root_orientation", [](const Pose& p) { return quat_wxyz(p.root_orientation_W); }, "pelvis orientation (w, x, y, z)")
      .def("__repr__", [](const Pose& p) {
        return fmt::format("<hdm.Pose root at ({:.3f}, {:.3f}, {:.3f}) m, {} DOF>", p.root_position_W.x(), p.root_position_W.y(),
                           p.root_position_W.z(), p.q.size());
      });

  py::class_<PyModel>(module, "Model",
                      "A compiled body model: segments, joints with their DOF, markers and mass properties. Immutable; "
                      "Model.default() is the paper's 21-segment, 48-DOF body.")
      .def_static(
          "default",
          [](std::optional<double> mass_kg, std::optional<std::string> markerset) {
            ModelSpec spec = default_model_spec();
            if (mass_kg) spec.subject.mass_kg = *mass_kg;
            if (markerset) apply_markerset(spec, load_markerset(*markerset));
            return PyModel{compile(std::move(spec)), ""};
          },
          py::kw_only(), py::arg("mass_kg") = py::none(), py::arg("markerset") = py::none(),
          "The paper's Fig. 1 body (markers: the built-in cmu41 set), its segment masses rescaled to `mass_kg` when given; "
          "`markerset` names a built-in set (cmu41, plug-in-gait, opensim-gait2354) or an hdm-markerset file.")
      .def_static(
          "load",
          [](const std::string& path, std::optional<double> mass_kg, std::optional<std::string> markerset) {
            ModelSpec spec = read_model_file(path);
            if (mass_kg) spec.subject.mass_kg = *mass_kg;
            if (markerset) apply_markerset(spec, load_markerset(*markerset));
            return PyModel{compile(std::move(spec)), path};
          },
          py::arg("path"), py::kw_only(), py::arg("mass_kg") = py::none(), py::arg("markerset") = py::none(),
          "A model file (TOML, hdm-model format: hdm model write-default, hdm calibrate -o). Raises hdm.ModelError.")
      .def(
          "save", [](const PyModel& m, const std::string& path) { write_model_file(m.model->spec(), path); }, py::arg("path"),
          "Writes the model file (TOML), whole, through a temporary file.")
      .def_property_readonly("name", [](const PyModel& m) { return m.model->name(); })
      .def_property_readonly(
          "path", [](const PyModel& m) { return m.path; }, "the file it was loaded from ('' otherwise)")
      .def_property_readonly("segments", [](const PyModel& m) { return names_of(m.model->segments()); })
      .def_property_readonly("joints", [](const PyModel& m) { return names_of(m.model->joints()); })
      .def_property_readonly("dof_names", [](const PyModel& m) { return names_of(m.model->dofs()); })
      .def_property_readonly("markers", [](const PyModel& m) { return names_of(m.model->markers()); })
      .def_property_readonly("dof_count", [](const PyModel& m) { return m.model->dof_count(); })
      .def_property_readonly("mass_kg", [](const PyModel& m) { return m.model->total_mass_kg(); })
      .def_property_readonly(
          "segment_masses",
          [](const PyModel& m) {
            std::vector<double> out;
            for (const Segment& s : m.model->segments()) out.push_back(s.mass.mass_kg);
            return copy(out);
          },
          "kg, in segments order")
      .def_property_readonly(
          "dof_ranges",
          [](const PyModel& m) {
            py::array_t<double> a({static_cast<py::ssize_t>(m.model->dof_count()), py::ssize_t{2}});
            auto r = a.mutable_unchecked<2>();
            for (int i = 0; i < m.model->dof_count(); ++i) r(i, 0) = m.model->dofs()[i].lo_rad, r(i, 1) = m.model->dofs()[i].hi_rad;
            return a;
          },
          "DOF x 2: lower and upper stop (rad)")
      .def_property_readonly(
          "joint_dofs",
          [](const PyModel& m) {
            std::vector<std::vector<int>> out;
            for (const Joint& j : m.model->joints()) {
              std::vector<int> d;
              for (int i = 0; i < j.dof_count; ++i) d.push_back(j.first_dof + i);
              out.push_back(d);
            }
            return out;
          },
          "per joint: its DOF indices")
      .def(
          "reference_pose", [](const PyModel& m) { return reference_pose(*m.model); }, "All DOF zero, standing on the floor.")
      .def(
          "pose",
          [](const PyModel& m, const py::object& q, const py::object& root_position, const py::object& root_orientation) {
            return make_pose(*m.model, q, root_position, root_orientation);
          },
          py::arg("q") = py::none(), py::arg("root_position") = py::none(), py::arg("root_orientation") = py::none(),
          "A pose of this model; what is not given is the reference pose's.")
      .def(
          "forward_kinematics",
          [](const PyModel& pm, const py::object& q, const py::object& root_position, const py::object& root_orientation) {
            const BodyModel& model = *pm.model;
            const Pose pose = make_pose(model, q, root_position, root_orientation);
            const auto S = static_cast<py::ssize_t>(model.segments().size());
            py::array_t<double> p({S, py::ssize_t{3}});
            py::array_t<double> R({S, py::ssize_t{3}, py::ssize_t{3}});
            place(model, pose, p.mutable_data(), R.mutable_data());
            return py::make_tuple(p, R);
          },
          py::arg("q"), py::arg("root_position") = py::none(), py::arg("root_orientation") = py::none(),
          "Segment poses of one pose: (positions, rotations), segments x 3 (m, world) and segments x 3 x 3 (segment to "
          "world), in Model.segments order. The root defaults to the reference pose's.")
      .def(
          "marker_positions",
          [](const PyModel& pm, const Pose& pose) {
            if (pose.q.size() != pm.model->dof_count()) throw InputError("marker_positions: the pose is not of this model (DOF count)");
            return copy(marker_positions(*pm.model, forward_kinematics(*pm.model, pose)));
          },
          py::arg("pose"), "The model's markers placed by a pose: markers x 3 (m, world), in Model.markers order.")
      .def(
          "forward_kinematics_track",
          [](const PyModel& pm, py::object track_obj) {
            const PyTrack& t = track_obj.cast<const PyTrack&>();
            const BodyModel& model = *pm.model;
            if (t.model->dof_count() != model.dof_count())
              throw InputError("forward_kinematics_track: the track is of a model with another DOF count");
            const auto S = static_cast<py::ssize_t>(model.segments().size());
            const auto F = static_cast<py::ssize_t>(t.track->frames());
            py::array_t<double> p({F, S, py::ssize_t{3}});
            py::array_t<double> R({F, S, py::ssize_t{3}, py::ssize_t{3}});
            double* pp = p.mutable_data();
            double* rr = R.mutable_data();
            without_gil([&] {
              for (py::ssize_t k = 0; k < F; ++k) place(model, t.track->poses[k], pp + 3 * S * k, rr + 9 * S * k);
            });
            return py::make_tuple(p, R);
          },
          py::arg("track"), "Segment poses of every frame of a PoseTrack: frames x segments x 3 and frames x segments x 3 x 3.")
      .def("__repr__", [](const PyModel& m) {
        return fmt::format("<hdm.Model '{}': {} segments, {} joints, {} DOF, {} markers, {:.1f} kg>", m.model->name(),
                           m.model->segments().size(), m.model->joints().size(), m.model->dof_count(), m.model->markers().size(),
                           m.model->total_mass_kg());
      });

  py::class_<PyTrack>(module, "PoseTrack",
                      "Poses in time, as pose fitting gives them: q (frames x DOF, rad), root (frames x 7: position m, "
                      "quaternion w, x, y, z), their clock and, from a fit, the marker figures. Arrays are read-only views.")
      .def_static(
          "from_arrays",
          [](const PyModel& pm, const py::object& q, const py::object& root, double rate_hz, double start_s) {
            const BodyModel& model = *pm.model;
            const auto qa = as_array(q, {-1, model.dof_count()}, "PoseTrack.from_arrays: q (frames x DOF, rad)");
            const auto ra = as_array(root, {qa.shape(0), 7}, "PoseTrack.from_arrays: root (frames x 7: x, y, z (m), qw, qx, qy, qz)");
            auto track = std::make_shared<PoseTrack>();
            track->rate_hz = rate_hz;
            track->start_s = start_s;
            for (py::ssize_t k = 0; k < qa.shape(0); ++k) {
              Pose p;
              p.q = Eigen::Map<const Eigen::VectorXd>(qa.data(k, 0), model.dof_count());
              p.root_position_W = Vec3(ra.at(k, 0), ra.at(k, 1), ra.at(k, 2));
              p.root_orientation_W = Quat(ra.at(k, 3), ra.at(k, 4), ra.at(k, 5), ra.at(k, 6)).normalized();
              track->poses.push_back(std::move(p));
            }
            check_track(model, *track, "PoseTrack.from_arrays");
            return make_track(track, nullptr, pm.model, "<arrays>");
          },
          py::arg("model"), py::arg("q"), py::arg("root"), py::arg("rate_hz"), py::arg("start_s") = 0.0,
          "A track of `model` from arrays (copied): q frames x DOF (rad), root frames x 7 (x, y, z in m, then the "
          "orientation quaternion w, x, y, z), at rate_hz; pose 0 at start_s (s).")
      .def_property_readonly(
          "q", [](py::object self) { return view(self.cast<const PyTrack&>().q, self); }, "frames x DOF (rad)")
      .def_property_readonly(
          "root", [](py::object self) { return view(self.cast<const PyTrack&>().root, self); },
          "frames x 7: pelvis position (m) and orientation quaternion (w, x, y, z)")
      .def_property_readonly("dof_names", [](const PyTrack& t) { return names_of(t.model->dofs()); })
      .def_property_readonly(
          "time_s", [](const PyTrack& t) { return copy(t.track->times_s()); }, "frames (s), on the trial's clock")
      .def_property_readonly("rate_hz", [](const PyTrack& t) { return t.track->rate_hz; })
      .def_property_readonly("frames", [](const PyTrack& t) { return t.track->frames(); })
      .def_property_readonly(
          "first_frame", [](const PyTrack& t) { return t.track->first_frame; }, "index of pose 0 among the trial's frames")
      .def("__len__", [](const PyTrack& t) { return t.track->frames(); })
      .def(
          "pose",
          [](const PyTrack& t, int k) {
            if (k < 0) k += t.track->frames();
            if (k < 0 || k >= t.track->frames())
              throw py::index_error(fmt::format("pose {}: the track has {} frames", k, t.track->frames()));
            return t.track->poses[k];
          },
          py::arg("k"))
      .def(
          "pelvis_velocity",
          [](const PyTrack& t, int k) {
            if (k < 0 || k >= t.track->frames())
              throw py::index_error(fmt::format("frame {}: the track has {} frames", k, t.track->frames()));
            Vec3 v, w;
            pelvis_velocity(*t.track, k, v, w);
            return py::make_tuple(copy(v), copy(w));
          },
          py::arg("k"),
          "The pelvis's (velocity m/s, angular velocity rad/s) at frame k, world: the central difference of its neighbours "
          "(one-sided at the ends), as the whole-trial inverse dynamics gives InverseDynamicsSolver.step.")
      .def_property_readonly(
          "flags", [](const PyTrack& t) { return std::vector<int>(t.track->flags.begin(), t.track->flags.end()); },
          "per frame: pose fitting's flags (1 marker jump, 2 segment unmarked, 4 marker missing)")
      // The fit's figures (None for a track not made by pose fitting).
      .def_property_readonly(
          "marker_names",
          [](const PyTrack& t) -> py::object {
            if (!t.fit) return py::none();
            return py::cast(t.fit->marker_names);
          },
          "markers used, in model order (None unless fitted)")
      .def_property_readonly(
          "marker_rms_m",
          [](const PyTrack& t) -> py::object {
            if (!t.fit) return py::none();
            return py::float_(t.fit->marker_rms_m);
          },
          "RMS model-to-measured marker distance over every tied sample (m; None unless fitted)")
      .def_property_readonly(
          "marker_distance",
          [](py::object self) -> py::object {
            const PyTrack& t = self.cast<const PyTrack&>();
            if (!t.fit) return py::none();
            return view(t.fit->marker_distance_m, self);
          },
          "frames x markers (m), NaN where released (None unless fitted)")
      .def_property_readonly(
          "model_markers",
          [](py::object self) -> py::object {
            const PyTrack& t = self.cast<const PyTrack&>();
            if (!t.fit) return py::none();
            return view_rows(t.fit->model_markers_W, t.fit->frames(), t.fit->markers(), self);
          },
          "frames x markers x 3 (m): the model's marker points (None unless fitted)")
      .def_property_readonly("diagnostics", [](const PyTrack& t) { return t.fit ? diagnostics_list(t.fit->diagnostics) : py::list(); })
      .def("__repr__", [](const PyTrack& t) {
        return fmt::format("<hdm.PoseTrack {} frames at {} Hz{}>", t.track->frames(), t.track->rate_hz,
                           t.fit ? fmt::format(", marker RMS {:.1f} mm", 1000 * t.fit->marker_rms_m) : std::string());
      });
}

}  // namespace hdm::python
