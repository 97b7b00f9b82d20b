#pragma once
// Reduced marker sets (paper Fig. 11/12): `--markers` takes marker names and named groups. A group is
// the set of markers on a list of segments: head, neck, torso (neck, upper and lower torso), pelvis,
// trunk (torso and pelvis), arms, hands, legs, feet, left, right, all.
#include <string>
#include <vector>

#include "hdm/model/body_model.h"

namespace hdm {

// Indices into model.markers() of the selected markers, in model order, without duplicates. An item
// that is neither a marker of the model nor a group is an error listing both.
std::vector<int> select_markers(const BodyModel& model, const std::vector<std::string>& items);

// Names of the marker groups `select_markers` understands.
std::vector<std::string> marker_group_names();

// Splits "head,hands, feet" into {"head", "hands", "feet"}.
std::vector<std::string> split_list(const std::string& text);

}  // namespace hdm
