#pragma once
// The body-model file format (TOML, "hdm-model" version 1, documented in docs/model-format.md) and the
// marker-set file format ("hdm-markerset" version 1). Readers are strict: unknown keys, wrong types and
// missing required keys are errors naming the file and line. Writers emit every number in its shortest
// exact form, so writing and reading back gives an identical spec.
#include <string>
#include <string_view>
#include <vector>

#include "hdm/model/model_spec.h"

namespace hdm {

inline constexpr int kModelFormatVersion = 1;
inline constexpr int kMarkerSetFormatVersion = 1;

ModelSpec parse_model(std::string_view text, const std::string& file_name);
ModelSpec read_model_file(const std::string& path);
std::string format_model(const ModelSpec& spec);
void write_model_file(const ModelSpec& spec, const std::string& path);

struct MarkerSet {
  std::string name;
  std::string description;
  std::vector<MarkerSpec> markers;
  std::vector<JointCentreSpec> joint_centres;  // [[joint_centres]]: static-trial joint-centre rules
};

MarkerSet parse_markerset(std::string_view text, const std::string& file_name);
MarkerSet read_markerset_file(const std::string& path);
std::string format_markerset(const MarkerSet& set);
// Puts a set on a model: its markers and its joint-centre rules replace the model's.
void apply_markerset(ModelSpec& spec, const MarkerSet& set);

// A marker set by name of a built-in set ("cmu41") or by path to a marker-set file.
MarkerSet load_markerset(const std::string& name_or_path);
// Names of the built-in marker sets.
std::vector<std::string> builtin_markersets();

}  // namespace hdm
