// hdm model show | write-default: inspect and export body models.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <numbers>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/output_folder.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/model/model_json.h"

namespace hdm::cli {

namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string shape_text(const Segment& s) {
  switch (s.shape.type) {
    case ShapeType::kSphere: return fmt::format("sphere r {:.3f}", s.shape.radius_m);
    case ShapeType::kCapsule: return fmt::format("capsule r {:.3f} L {:.3f} ({})", s.shape.radius_m, s.shape.length_m, "xyz"[s.shape.axis]);
    case ShapeType::kBox: return fmt::format("box {:.3f} x {:.3f} x {:.3f}", s.shape.size_m.x(), s.shape.size_m.y(), s.shape.size_m.z());
  }
  return "?";
}

void print_model(const BodyModel& m) {
  fmt::print("model '{}': {} segments, {} joints, {} internal DOF + 6 root DOF, {} markers\n", m.name(), m.segments().size(),
             m.joints().size(), m.dof_count(), m.markers().size());
  fmt::print("total mass {:.2f} kg ({} mass model), reference height {:.3f} m\n\n", m.total_mass_kg(), to_string(m.spec().mass_model),
             m.reference_height_m());
  fmt::print("{:<14} {:<30} {:>9}\n", "segment", "shape (m)", "mass (kg)");
  for (const auto& s : m.segments()) fmt::print("{:<14} {:<30} {:>9.3f}\n", s.name, shape_text(s), s.mass.mass_kg);
  fmt::print("\n{:<12} {:<10} {:<12} {:<12} {:<24} {}\n", "joint", "type", "parent", "child", "dof", "limits (deg)");
  for (const auto& j : m.joints()) {
    for (int k = 0; k < j.dof_count; ++k) {
      const Dof& d = m.dofs()[static_cast<std::size_t>(j.first_dof + k)];
      if (k == 0) {
        fmt::print("{:<12} {:<10} {:<12} {:<12} ", j.name, to_string(j.type), m.segments()[static_cast<std::size_t>(j.parent)].name,
                   m.segments()[static_cast<std::size_t>(j.child)].name);
      } else {
        fmt::print("{:<12} {:<10} {:<12} {:<12} ", "", "", "", "");
      }
      fmt::print("{:<24} [{:.1f}, {:.1f}]\n", d.name, d.lo_rad * kRadToDeg, d.hi_rad * kRadToDeg);
    }
  }
  fmt::print("\n{:<8} {:<14} {}\n", "marker", "segment", "offset (m)");
  for (const auto& mk : m.markers())
    fmt::print("{:<8} {:<14} [{:.3f}, {:.3f}, {:.3f}]\n", mk.name, m.segments()[static_cast<std::size_t>(mk.segment)].name, mk.offset_S.x(),
               mk.offset_S.y(), mk.offset_S.z());
}

}  // namespace

void register_model_command(CLI::App& app) {
  auto* model = app.add_subcommand("model", "inspect and export body models");
  model->require_subcommand(1);

  struct ShowOpts {
    ModelOptions model;
    bool json = false;
  };
  auto show_opts = std::make_shared<ShowOpts>();
  auto* show = model->add_subcommand("show", "print a model's segments (shape, size in m, mass in kg), joints (type, DOF, limits in deg) and markers");
  add_model_options(show, show_opts->model);
  show->add_flag("--json", show_opts->json, "print JSON (keys carry units: mass_kg, radius_m, lo_deg, ...)");
  show->callback([show_opts] {
    const BodyModel m = load_model(show_opts->model);
    if (show_opts->json) print_json(model_to_json(m));
    else print_model(m);
  });

  struct WriteOpts {
    std::string path;
    ModelOptions model;
  };
  auto write_opts = std::make_shared<WriteOpts>();
  auto* write = model->add_subcommand("write-default", "write the built-in default model (paper Fig. 1, CMU 41 markers) to a TOML file");
  write->add_option("FILE", write_opts->path, "output model file (.toml)")->required();
  write->add_option("--mass", write_opts->model.mass_kg, "subject body mass to record in the file (kg)")->check(CLI::Range(1.0, 500.0));
  write->add_option("--height", write_opts->model.height_m, "subject height to record in the file (m)")->check(CLI::Range(0.3, 3.0));
  write->add_option("--markerset", write_opts->model.markerset, "marker set to embed: built-in name or marker-set file");
  write->callback([write_opts] {
    check_output_files({write_opts->path}, input_files(write_opts->model, {}));
    const ModelSpec spec = load_model_spec(write_opts->model);
    (void)BodyModel::compile(spec);  // never write a model that does not compile
    write_model_file(spec, write_opts->path);
    fmt::print("wrote {} ({} segments, {} joints, {} markers)\n", write_opts->path, spec.segments.size(), spec.joints.size(), spec.markers.size());
  });
}

}  // namespace hdm::cli
