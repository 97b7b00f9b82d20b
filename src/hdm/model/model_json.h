#pragma once
// A compiled model as JSON (for `hdm model show --json`, reports and any front end). Keys carry units.
#include <nlohmann/json_fwd.hpp>

#include "hdm/model/body_model.h"

namespace hdm {

// {"name", "mass_kg", "height_m", "dof" (internal DOF count), "root_dof" (6), "mass_model",
//  "segments": [{"name", "shape", size keys, "mass_kg", "inertia_kg_m2" [3x3], "parent_joint"}],
//  "joints": [{"name", "type", "parent", "child", "anchor_parent_m", "anchor_child_m",
//              "dofs": [{"name", "axis", "lo_deg", "hi_deg", "preferred_deg"}]}],
//  "markers": [{"name", "segment", "offset_m"}]}
nlohmann::json model_to_json(const BodyModel& model);

}  // namespace hdm
