// hdm.read, hdm.write and the Trial (markers, analog channels, force plates, events, metadata).
#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "common.h"
#include "hdm/core/error.h"
#include "hdm/io/axes.h"
#include "hdm/io/trial_io.h"

namespace hdm::python {
namespace {

ReadOptions read_options(const std::string& up, bool strict) {
  ReadOptions r;
  r.up = rethrow_as<InputError>([&] { return parse_up_axis(up); });
  r.strict = strict;
  return r;
}

std::shared_ptr<Trial> trial_from_arrays(const py::object& markers, const std::vector<std::string>& labels, double rate_hz,
                                         std::int64_t first_frame) {
  const auto a =
      as_array(markers, {-1, static_cast<py::ssize_t>(labels.size()), 3}, "Trial.from_arrays: markers (frames x markers x 3, m)");
  if (!(std::isfinite(rate_hz) && rate_hz > 0))
    throw InputError(fmt::format("Trial.from_arrays: rate_hz must be a positive number of frames per second, got {}", rate_hz));
  if (labels.empty()) throw InputError("Trial.from_arrays: no marker labels");
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i].empty()) throw InputError(fmt::format("Trial.from_arrays: label {} is empty", i));
    for (std::size_t k = 0; k < i; ++k)
      if (labels[k] == labels[i])
        throw InputError(fmt::format("Trial.from_arrays: label '{}' appears twice (columns {} and {})", labels[i], k, i));
  }
  auto t = std::make_shared<Trial>();
  t->source_path = "<arrays>";
  t->markers.labels = labels;
  t->markers.rate_hz = rate_hz;
  t->markers.first_frame = first_frame;
  const auto frames = static_cast<int>(a.shape(0));
  t->markers.resize(frames, static_cast<int>(labels.size()), false);
  const double* p = a.data();
  for (std::size_t i = 0; i < t->markers.positions_W.size(); ++i) {
    Vec3 v(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    // A sample with any coordinate missing is missing (as the readers store it).
    if (!v.allFinite()) v.setConstant(std::nan(""));
    t->markers.positions_W[i] = v;
  }
  t->metadata["format"] = "arrays";
  t->metadata["units"] = "m";
  t->metadata["up_axis"] = "z";
  return t;
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<Event>(m, "Event", "A trial's event (C3D EVENT): foot strike, foot off, ...")
      .def(py::init([](std::string label, std::string context, double time_s) {
             Event e;
             e.label = std::move(label), e.context = std::move(context), e.time_s = time_s;
             return e;
           }),
           py::arg("label"), py::arg("context"), py::arg("time_s"))
      .def_readonly("label", &Event::label, "'Foot Strike', 'Foot Off', ...")
      .def_readonly("context", &Event::context, "'Left', 'Right', 'General', ...")
      .def_readonly("time_s", &Event::time_s, "trial time (s): 0 = the first stored marker frame")
      .def_readonly("description", &Event::description)
      .def("__repr__", [](const Event& e) { return fmt::format("<hdm.Event {} {} at {:.3f} s>", e.context, e.label, e.time_s); });

  py::class_<ForcePlate>(m, "ForcePlate",
                         "A force plate and the ground reaction it measured, per analog sample, in the world frame (z up). "
                         "force is what the plate exerts on the subject (N), moment is about the plate's centre (N m), cop the "
                         "centre of pressure (m; NaN while unloaded), free_moment about the vertical through the COP (N m).")
      .def_readonly("type", &ForcePlate::type, "C3D FORCE_PLATFORM:TYPE (1-4); 0 for plates given as force, point and torque")
      .def_readonly("rate_hz", &ForcePlate::rate_hz)
      .def_property_readonly(
          "force", [](py::object self) { return view(self.cast<const ForcePlate&>().force_W, self); }, "samples x 3 (N)")
      .def_property_readonly(
          "moment", [](py::object self) { return view(self.cast<const ForcePlate&>().moment_W, self); },
          "samples x 3 (N m) about the plate's centre")
      .def_property_readonly(
          "cop", [](py::object self) { return view(self.cast<const ForcePlate&>().cop_W, self); }, "samples x 3 (m)")
      .def_property_readonly(
          "free_moment", [](py::object self) { return view(self.cast<const ForcePlate&>().free_moment_nm, self); }, "samples (N m)")
      .def_property_readonly(
          "corners", [](const ForcePlate& p) { return copy(std::vector<Vec3>(p.corners_W.begin(), p.corners_W.end())); },
          "4 x 3 (m), in the file's order")
      .def_property_readonly(
          "centre", [](const ForcePlate& p) { return copy(p.centre_W); }, "the working surface's centre (m)")
      .def("__repr__", [](const ForcePlate& p) {
        return fmt::format("<hdm.ForcePlate type {}: {} samples at {} Hz>", p.type, p.samples(), p.rate_hz);
      });

  py::class_<AnalogData>(m, "Analog", "Analog channels in SI where the unit is known (N, N m, m, V).")
      .def_readonly("labels", &AnalogData::labels)
      .def_readonly("units", &AnalogData::units)
      .def_readonly("rate_hz", &AnalogData::rate_hz)
      .def_property_readonly(
          "values", [](py::object self) { return view(self.cast<const AnalogData&>().values, self); },
          "samples x channels; sample s at time s / rate_hz")
      .def("__repr__", [](const AnalogData& a) {
        return fmt::format("<hdm.Analog {} channels, {} samples at {} Hz>", a.channels(), a.samples(), a.rate_hz);
      });

  py::class_<Trial, std::shared_ptr<Trial>>(
      m, "Trial",
      "One recorded trial: marker trajectories in metres in the z-up world frame (NaN = missing), analog channels, force "
      "plates, events and the file's metadata. Arrays are read-only views of the trial; Trial.from_arrays makes one from a lab's "
      "own data.")
      .def_static("from_arrays", &trial_from_arrays, py::arg("markers"), py::arg("labels"), py::arg("rate_hz"), py::arg("first_frame") = 1,
                  "A trial from markers (frames x markers x 3, m, z up; NaN = missing), their labels and the frame rate (Hz). "
                  "The data are copied.")
      .def_property_readonly(
          "markers",
          [](py::object self) {
            const MarkerData& md = self.cast<const Trial&>().markers;
            return view_rows(md.positions_W, md.frames(), md.markers(), self);
          },
          "frames x markers x 3 (m, world, z up); NaN = missing")
      .def_property_readonly("labels", [](const Trial& t) { return t.markers.labels; })
      .def_property_readonly("rate_hz", [](const Trial& t) { return t.markers.rate_hz; })
      .def_property_readonly("frames", [](const Trial& t) { return t.markers.frames(); })
      .def_property_readonly(
          "first_frame", [](const Trial& t) { return t.markers.first_frame; }, "the file's number of the first stored frame")
      .def_property_readonly(
          "time_s",
          [](const Trial& t) {
            std::vector<double> times(t.markers.frames());
            for (int f = 0; f < t.markers.frames(); ++f) times[f] = t.markers.time_s(f);
            return copy(times);
          },
          "frames (s): 0 = the first stored frame")
      .def_property_readonly("source_path", [](const Trial& t) { return t.source_path; })
      .def_property_readonly(
          "analog",
          [](py::object self) { return py::cast(&self.cast<Trial&>().analog, py::return_value_policy::reference_internal, self); })
      .def_property_readonly("force_plates",
                             [](py::object self) {
                               py::list out;
                               for (ForcePlate& p : self.cast<Trial&>().force_plates)
                                 out.append(py::cast(&p, py::return_value_policy::reference_internal, self));
                               return out;
                             })
      .def_property_readonly("events", [](const Trial& t) { return t.events; })
      .def_property_readonly(
          "metadata", [](const Trial& t) { return t.metadata; }, "format, units in the file, up axis and why, software, subject")
      .def_property_readonly(
          "diagnostics", [](const Trial& t) { return diagnostics_list(t.diagnostics); },
          "what the reader noticed (gaps, odd headers), as hdm.Diagnostic records")
      .def("__repr__", [](const Trial& t) {
        return fmt::format("<hdm.Trial '{}': {} frames x {} markers at {} Hz, {} force plates, {} events>", t.source_path,
                           t.markers.frames(), t.markers.markers(), t.markers.rate_hz, t.force_plates.size(), t.events.size());
      });

  m.def(
      "read",
      [](const std::string& path, const std::string& up, bool strict, const std::string& skeleton, double amc_rate_hz) {
        ReadOptions ro = read_options(up, strict);
        ro.skeleton = skeleton;
        ro.amc_rate_hz = amc_rate_hz;
        return without_gil([&] { return std::make_shared<Trial>(read_trial(path, ro)); });
      },
      py::arg("path"), py::kw_only(), py::arg("up") = "auto", py::arg("strict") = false, py::arg("skeleton") = "",
      py::arg("amc_rate_hz") = 120.0,
      "Reads a trial (.c3d, .trc, .csv; .mot/.sto: ground reaction forces; .amc and .bvh: the cmu41 markers placed on the "
      "skeleton) into SI units and the z-up world frame. `up`: the file's vertical axis, 'auto' (from its metadata or the "
      "markers), 'y' or 'z'. `strict`: data warnings become errors. `skeleton`: an .amc file's .asf (default: found beside it); "
      "`amc_rate_hz`: its rate (AMC files have none). Raises hdm.InputError naming the file and byte or line.");
  m.def(
      "write",
      [](const std::string& path, const Trial& trial, const std::string& up) {
        WriteOptions wo;
        wo.up = rethrow_as<InputError>([&] { return parse_up_axis(up); });
        without_gil([&] { write_trial(path, trial, wo); });
      },
      py::arg("path"), py::arg("trial"), py::kw_only(), py::arg("up") = "auto",
      "Writes a trial by extension (.c3d, .trc, .csv; .mot: the force plates as a GRF table), whole, through a temporary "
      "file. `up`: 'auto' is the format's convention (TRC and MOT y up, C3D and CSV z up).");
}

}  // namespace hdm::python
