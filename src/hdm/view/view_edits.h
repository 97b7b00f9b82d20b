#pragma once
// hdm view's model edits (the markers, joints and segments panels, docs/view.md): each builds the
// edited model spec and compiles it, so BodyModel::compile checks it as it checks a model file; a bad
// edit throws that hdm::Error (or one naming the unknown marker, segment or DOF) and leaves the
// session as it was. The poses stay as fitted: the page draws the edited model at them, and a fit run
// (run_view_stage) fits them again.
#include <optional>
#include <string>
#include <vector>

#include "hdm/core/rotation.h"
#include "hdm/view/view_session.h"

namespace hdm {

// Puts `marker` on `segment` at `offset_m` (m, in the segment's frame). Without an offset the marker
// keeps where the model drew it at `frame`: its world point there, in the new segment's frame.
void set_view_marker(ViewSession& session, const std::string& marker, const std::string& segment, const std::optional<Vec3>& offset_m,
                     int frame);

// "Update anchor": moves each marker's offset on its segment so that the model's point lies on the
// measured marker at `frame`. `markers` empty: every model marker the trial saw at that frame. Throws
// naming a marker the trial did not see there, or when the trial's markers are not loaded.
// Returns the markers moved.
std::vector<std::string> anchor_view_markers(ViewSession& session, const std::vector<std::string>& markers, int frame);

// A DOF's range of motion (deg): the joint limit the fit and the replay hold it within.
void set_view_dof_range(ViewSession& session, const std::string& dof, double lo_deg, double hi_deg);

// A segment's length (m: the largest distance between its joint centres, as a calibration reports):
// the segment grows about its centre along the axes its joint centres lie apart on (segment_scaling.h),
// its shape, joint centres and markers with it. Throws for a segment with fewer than two joints.
void set_view_segment_length(ViewSession& session, const std::string& segment, double length_m);

}  // namespace hdm
