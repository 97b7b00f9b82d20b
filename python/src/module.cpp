// The Python module hdm._hdm: errors, version, parameters, diagnostics, and the shared helpers of
// common.h. The package hdm (python/hdm/__init__.py) re-exports it.
#include <fmt/format.h>

#include <cmath>
#include <cstring>

#include "common.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/core/version.h"

namespace hdm::python {

// --- arrays ----------------------------------------------------------------------------------------

py::array view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides, py::handle base) {
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, base);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array view(const Eigen::MatrixXd& m, py::handle base) {
  constexpr py::ssize_t d = sizeof(double);
  return view(m.data(), {m.rows(), m.cols()}, {d, d * m.rows()}, base);
}

py::array view_joints(const Eigen::MatrixXd& m, py::handle base) {
  constexpr py::ssize_t d = sizeof(double);
  return view(m.data(), {m.rows(), m.cols() / 3, 3}, {d, 3 * d * m.rows(), d * m.rows()}, base);
}

py::array view(const Eigen::VectorXd& v, py::handle base) {
  return view(v.data(), {v.size()}, {static_cast<py::ssize_t>(sizeof(double))}, base);
}

py::array view(const std::vector<Vec3>& v, py::handle base) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  constexpr py::ssize_t d = sizeof(double);
  return view(v.empty() ? nullptr : v.front().data(), {static_cast<py::ssize_t>(v.size()), 3}, {3 * d, d}, base);
}

py::array view(const std::vector<double>& v, py::handle base) {
  return view(v.data(), {static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(double))}, base);
}

py::array view_rows(const std::vector<Vec3>& v, int rows, int cols, py::handle base) {
  constexpr py::ssize_t d = sizeof(double);
  return view(v.empty() ? nullptr : v.front().data(), {rows, cols, 3}, {3 * d * cols, 3 * d, d}, base);
}

py::array view(const RowMatrix& m, py::handle base) {
  constexpr py::ssize_t d = sizeof(double);
  return view(m.data(), {m.rows(), m.cols()}, {d * m.cols(), d}, base);
}

py::array copy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  if (v.size()) std::memcpy(a.mutable_data(), v.data(), sizeof(double) * v.size());
  return a;
}

py::array copy(const Vec3& v) {
  py::array_t<double> a(3);
  std::memcpy(a.mutable_data(), v.data(), sizeof(double) * 3);
  return a;
}

py::array copy(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  if (!v.empty()) std::memcpy(a.mutable_data(), v.front().data(), sizeof(double) * 3 * v.size());
  return a;
}

py::array copy(const std::vector<double>& v) {
  py::array_t<double> a(static_cast<py::ssize_t>(v.size()));
  if (!v.empty()) std::memcpy(a.mutable_data(), v.data(), sizeof(double) * v.size());
  return a;
}

py::array_t<double, py::array::c_style | py::array::forcecast> as_array(const py::object& value, std::vector<py::ssize_t> shape,
                                                                        const std::string& what) {
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  Array a;
  try {
    a = Array::ensure(value);
  } catch (const py::error_already_set&) {
    a = Array();
  }
  if (!a) throw InputError(fmt::format("{}: expected an array of numbers, got {}", what, std::string(py::str(py::type::of(value)))));
  auto describe = [](const std::vector<py::ssize_t>& s) {
    std::string out = "(";
    for (std::size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + (s[i] < 0 ? std::string("n") : std::to_string(s[i]));
    return out + (s.size() == 1 ? ",)" : ")");
  };
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (std::size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(i) == shape[i];
  if (!ok) {
    std::vector<py::ssize_t> got(a.shape(), a.shape() + a.ndim());
    throw InputError(fmt::format("{}: expected shape {}, got {}", what, describe(shape), describe(got)));
  }
  return a;
}

// --- poses -----------------------------------------------------------------------------------------

py::array quat_wxyz(const Quat& q) {
  py::array_t<double> a(4);
  double* p = a.mutable_data();
  p[0] = q.w(), p[1] = q.x(), p[2] = q.y(), p[3] = q.z();
  return a;
}

Quat quat_from(const py::object& wxyz, const std::string& what) {
  const auto a = as_array(wxyz, {4}, what);
  const double* p = a.data();
  Quat q(p[0], p[1], p[2], p[3]);
  const double n = q.norm();
  if (!(std::isfinite(n) && n > 1e-12)) throw InputError(fmt::format("{}: a quaternion (w, x, y, z) needs a finite, non-zero norm", what));
  return q.normalized();
}

// --- JSON and diagnostics --------------------------------------------------------------------------

py::object to_python(const nlohmann::json& j) {
  // The module's JSON is the library's, parsed by Python's own json (so dicts, lists, floats, None are
  // exactly what json.load of the file written gives).
  // Kept for the process's life and never destroyed: a static py::object would be released after the
  // interpreter has shut down.
  static py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(j.dump());
}

py::list diagnostics_list(const Diagnostics& d) {
  py::list out;
  for (const Diagnostic& item : d.items()) out.append(py::cast(item));
  return out;
}

std::function<void(const std::string&, int, int)> stage_progress(py::object callback) {
  auto held = std::make_shared<py::object>(std::move(callback));
  // The shared_ptr is released with the GIL held by the caller of the analysis (the std::function is
  // destroyed after the computation, inside the binding, where the GIL was acquired again).
  return [held](const std::string& stage, int done, int total) {
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    if (!held->is_none()) (*held)(stage, done, total);
  };
}

std::function<void(int, int)> frame_progress(py::object callback, const std::string& stage) {
  auto p = stage_progress(std::move(callback));
  return [p, stage](int done, int total) { p(stage, done, total); };
}

Params params_or_default(const py::object& params) {
  if (params.is_none()) return Params{};
  return params.cast<Params>();
}

// --- parameters ------------------------------------------------------------------------------------
namespace {

std::vector<std::string> param_keys() {
  std::vector<std::string> keys;
  for (const ParamInfo& p : param_table()) keys.push_back(p.key);
  return keys;
}

const ParamInfo& param_info(const std::string& key) {
  for (const ParamInfo& p : param_table())
    if (p.key == key) return p;
  throw py::key_error(fmt::format("unknown parameter '{}' (hdm.Params.default().keys() lists them)", key));
}

py::object param_get(const Params& p, const std::string& key) {
  param_info(key);
  const nlohmann::json j = params_to_json(p);
  const auto dot = key.find('.');
  return to_python(j.at(key.substr(0, dot)).at(key.substr(dot + 1)));
}

std::string number_text(double v) {
  return fmt::format("{}", v);
}

void param_set(Params& p, const std::string& key, const py::object& value) {
  param_info(key);
  std::string text;
  if (py::isinstance<py::bool_>(value)) {
    text = value.cast<bool>() ? "true" : "false";
  } else if (py::isinstance<py::str>(value)) {
    text = value.cast<std::string>();
  } else if (py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) || py::hasattr(value, "__float__")) {
    if (py::isinstance<py::int_>(value))
      text = std::to_string(value.cast<long long>());
    else
      text = number_text(value.cast<double>());
  } else {
    const auto a = as_array(value, {3}, "parameter " + key);
    text = fmt::format("{},{},{}", number_text(a.at(0)), number_text(a.at(1)), number_text(a.at(2)));
  }
  apply_param_override(p, key + "=" + text);  // validates; `p` is unchanged when it throws
}

}  // namespace

void bind_core(py::module_& m) {
  m.attr("__version__") = version();

  auto error = py::register_exception<Error>(m, "Error", PyExc_Exception);
  error.doc() =
      "An error a user can cause (a bad file, an unknown marker, a model that does not compile, a diverging solver). "
      "The message names the file, line, frame or marker and says what would fix it.";
  auto input = py::register_exception<InputError>(m, "InputError", error.ptr());
  input.doc() = "A file or data that cannot be read, written or used (hdm.read, hdm.write, Trial.from_arrays, a wrong array shape).";
  auto model = py::register_exception<ModelError>(m, "ModelError", error.ptr());
  model.doc() = "A model or marker set that cannot be read or does not compile.";
  auto convergence = py::register_exception<ConvergenceError>(m, "ConvergenceError", error.ptr());
  convergence.doc() = "A solver that diverged (a non-finite state in the ODE world): try softer CFM or a smaller step.";

  py::class_<Diagnostic>(m, "Diagnostic", "A non-fatal problem found by a stage: a warning or a note, with a stable code.")
      .def_property_readonly(
          "severity", [](const Diagnostic& d) { return d.severity == Severity::kWarning ? "warning" : "info"; }, "'warning' or 'info'")
      .def_readonly("code", &Diagnostic::code, "stable machine-readable identifier, e.g. 'marker_gap'")
      .def_readonly("message", &Diagnostic::message, "human-readable; names the frame, marker or file concerned")
      .def_readonly("frame", &Diagnostic::frame, "first frame concerned, -1 when not tied to a frame")
      .def_readonly("subject", &Diagnostic::subject, "marker, segment, joint or file concerned (may be empty)")
      .def("__repr__", [](const Diagnostic& d) {
        return fmt::format("<hdm.Diagnostic {} {}: {}>", d.severity == Severity::kWarning ? "warning" : "info", d.code, d.message);
      });

  py::class_<Params>(m, "Params",
                     "Every softness and strength of the simulation (CFM, ERP, friction, motor and residual limits) and the quality "
                     "gate's limits, by the keys of `hdm params show` and --set (e.g. p['contact.friction'] = 0.8). Assignments are "
                     "validated as the command line validates them.")
      .def(py::init<>(), "The defaults (the paper's values).")
      .def_static(
          "default", [] { return Params{}; }, "The defaults (the paper's values).")
      .def_static(
          "load",
          [](const std::string& path) {
            Params p;
            load_params_file(p, path);
            return p;
          },
          py::arg("path"), "The defaults with a TOML parameter file applied (unknown keys and wrong types are errors).")
      .def("__getitem__", &param_get, py::arg("key"))
      .def("__setitem__", &param_set, py::arg("key"), py::arg("value"))
      .def("__contains__",
           [](const Params&, const std::string& key) {
             for (const ParamInfo& p : param_table())
               if (p.key == key) return true;
             return false;
           })
      .def("__len__", [](const Params&) { return param_table().size(); })
      .def("__iter__", [](const Params&) { return py::iter(py::cast(param_keys())); })
      .def(
          "keys", [](const Params&) { return param_keys(); }, "Every key, 'section.name', in file order.")
      .def(
          "info",
          [](const Params&, const std::string& key) {
            const ParamInfo& i = param_info(key);
            return py::make_tuple(i.unit, i.help);
          },
          py::arg("key"), "(unit, meaning) of a key; unit '' when dimensionless.")
      .def(
          "to_dict", [](const Params& p) { return to_python(params_to_json(p)); }, "{'section': {'name': value}}")
      .def("to_toml", &format_params, "The TOML text of the parameters (loadable by Params.load).")
      .def(
          "save", [](const Params& p, const std::string& path) { write_text_file(path, format_params(p)); }, py::arg("path"),
          "Writes the TOML text to `path` (whole, through a temporary file).")
      .def("copy", [](const Params& p) { return Params(p); })
      .def("__copy__", [](const Params& p) { return Params(p); })
      .def(
          "__deepcopy__", [](const Params& p, py::dict) { return Params(p); }, py::arg("memo"))
      .def("__eq__", [](const Params& a, const Params& b) { return format_params(a) == format_params(b); })
      .def("__repr__", [](const Params& p) {
        const bool is_default = format_params(p) == format_params(Params{});
        return fmt::format("<hdm.Params: {} keys{}>", param_table().size(), is_default ? ", the defaults" : "");
      });
}

}  // namespace hdm::python

PYBIND11_MODULE(_hdm, m) {
  m.doc() = "hdm: the Human Dynamic Model (Liu, Cooper and Ballard 2021) in the Open Dynamics Engine. Import `hdm`, not this module.";
  hdm::python::bind_core(m);
  hdm::python::bind_io(m);
  hdm::python::bind_model(m);
  hdm::python::bind_solvers(m);
  hdm::python::bind_stages(m);
}
