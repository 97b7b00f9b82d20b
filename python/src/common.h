#pragma once
// Shared pieces of the Python module: the holders that keep a result alive while numpy views of it
// exist, the array helpers (read-only views without copies where the layout allows), and the
// conversions of poses and JSON. The module is a thin layer over the library: every call here is one
// library call with its arguments converted.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/energetics/energetics.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/model_spec.h"
#include "hdm/model/pose_track.h"
#include "hdm/pipeline/analysis.h"
#include "hdm/sim/params.h"

namespace hdm::python {

namespace py = pybind11;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A compiled body model with the spec it came from.
struct PyModel {
  std::shared_ptr<const BodyModel> model;
  std::string path;  // the file it was read from ("" for the built-in or a calibrated model)
  [[nodiscard]] const BodyModel& get() const { return *model; }
};

// A pose track, with the fit that made it when it came from pose fitting. q and root are laid out once
// (poses are not contiguous in the library) and then viewed.
struct PyTrack {
  std::shared_ptr<const PoseTrack> track;
  std::shared_ptr<const FitResult> fit;  // null for a track made from arrays or a dynamics result
  std::shared_ptr<const BodyModel> model;
  RowMatrix q;     // frames x DOF (rad)
  RowMatrix root;  // frames x 7: position (m), orientation quaternion w, x, y, z
  std::string trial_path;
};
PyTrack make_track(std::shared_ptr<const PoseTrack> track, std::shared_ptr<const FitResult> fit, std::shared_ptr<const BodyModel> model,
                   std::string trial_path);

// Inverse dynamics of a whole track (run_dynamics).
struct PyDynamics {
  std::shared_ptr<const DynamicsResult> result;
  std::shared_ptr<const BodyModel> model;
  std::string trial_path;
  std::vector<double> grf, cop, free_moment;  // feet x steps x 3 (N, m), feet x steps (N m)
};
PyDynamics make_dynamics(std::shared_ptr<const DynamicsResult> result, std::shared_ptr<const BodyModel> model, std::string trial_path);

// Joint power and work.
struct PyEnergetics {
  std::shared_ptr<const EnergeticsResult> result;
  std::shared_ptr<const PowerInput> input;
};

// The whole analysis.
struct PyAnalysis {
  std::shared_ptr<const AnalysisResult> result;
  Params params;
  std::string trial_path, static_path;
};

// --- arrays ----------------------------------------------------------------------------------------
// A read-only float64 view of `data` with `shape` and byte `strides`, keeping `base` alive.
py::array view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, py::handle base);
// Views of the library's containers.
py::array view(const Eigen::MatrixXd& m, py::handle base);                             // rows x cols (column-major)
py::array view_joints(const Eigen::MatrixXd& m, py::handle base);                      // rows x 3J as rows x J x 3
py::array view(const Eigen::VectorXd& v, py::handle base);                             // n
py::array view(const std::vector<Vec3>& v, py::handle base);                           // n x 3
py::array view(const std::vector<double>& v, py::handle base);                         // n
py::array view_rows(const std::vector<Vec3>& v, int rows, int cols, py::handle base);  // rows x cols x 3
py::array view(const RowMatrix& m, py::handle base);
// Copies (small per-frame results).
py::array copy(const Eigen::VectorXd& v);
py::array copy(const Vec3& v);
py::array copy(const std::vector<Vec3>& v);
py::array copy(const std::vector<double>& v);

// A C-contiguous float64 array of `shape` (-1: any length), converted from any array-like; throws
// hdm::InputError naming `what` otherwise.
py::array_t<double, py::array::c_style | py::array::forcecast> as_array(const py::object& value, std::vector<py::ssize_t> shape,
                                                                        const std::string& what);

// --- poses -----------------------------------------------------------------------------------------
// Root orientation as (w, x, y, z).
py::array quat_wxyz(const Quat& q);
Quat quat_from(const py::object& wxyz, const std::string& what);

// --- JSON and diagnostics --------------------------------------------------------------------------
py::object to_python(const nlohmann::json& j);
py::list diagnostics_list(const Diagnostics& d);

// Calls `f` with the GIL released.
template <typename F>
auto without_gil(F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  return f();
}

// A stage progress callback for the library: calls `callback(stage, done, total)` (when not None) with
// the GIL held, and lets Ctrl-C interrupt a long computation (KeyboardInterrupt).
std::function<void(const std::string&, int, int)> stage_progress(py::object callback);
std::function<void(int, int)> frame_progress(py::object callback, const std::string& stage);

// Params from None (the defaults) or a Params object.
Params params_or_default(const py::object& params);

// Registration of each part of the module.
void bind_core(py::module_& m);
void bind_io(py::module_& m);
void bind_model(py::module_& m);
void bind_solvers(py::module_& m);
void bind_stages(py::module_& m);

}  // namespace hdm::python
