#pragma once
// Putting fitted poses on the floor that contact-mode inverse dynamics stands on: the recording's floor
// found under the stance feet and moved to z = 0, optionally the soles flattened, the lower foot kept on it.
#include <string>
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/pose_track.h"

namespace hdm {

struct FloorAlignment {
  Vec3 normal_W = Vec3::UnitZ();  // the fitted floor's normal before alignment
  double height_m = 0.0;          // its height under the pelvis's mean position before alignment
  double tilt_rad = 0.0;
  double rms_m = 0.0;  // stance points' scatter about the fitted plane
  int stance_samples = 0;
};

// Contact-mode inverse dynamics needs the feet to meet the floor where the recording put the floor.
// The lower foot of every frame (its lowest contact point) is taken as standing; a plane is fitted to
// those points (robustly: points well above it are swing), and every pose is moved by the rigid
// motion that puts that plane at z = 0 with a vertical normal. A horizontal direction along which
// those points spread less than 3 cm (standard deviation: a subject standing still on the same few
// points) fixes no tilt, and the plane gets none about it. A tilt over 5 degrees is refused
// (hdm::Error), since that is not a floor.
FloorAlignment align_to_floor(const BodyModel& model, PoseTrack& track);

// After align_to_floor: moves the whole body vertically, frame by frame, so that its lower foot
// touches z = 0, the correction being low-passed at cutoff_hz (zero lag) so that it adds no jerk.
// Returns the RMS of the correction (m). Pose fitting leaves a few millimetres of scatter in the stance
// foot's height, which stiff contact would otherwise turn into kicks of the whole body.
double snap_to_floor(const BodyModel& model, PoseTrack& track, double cutoff_hz = 4.0);

struct FootFlattening {
  std::string foot;
  double offset_rad = 0.0;       // added to the foot's first ankle DOF over the whole trial
  double tilt_before_rad = 0.0;  // median heel-to-toe tilt of the sole over the stance frames
  double tilt_after_rad = 0.0;
  double roll_offset_rad = 0.0;  // added to its second ankle DOF (inversion), levelling the sole across
  double roll_before_rad = 0.0;
  double roll_after_rad = 0.0;
  int stance_frames = 0;
};

// Pose fitting places the feet by their markers, and a marker set without a static trial cannot tell
// where the sole is: a fitted stance foot can stand on its heel with its toes centimetres above the
// floor, and contact-mode inverse dynamics then balances the body on a point. For each contact group
// this finds its stance frames (its lowest point within 1 cm of z = 0, the foot nearly still) and turns
// the foot about its ankle by the constant angles (both ankle DOF) that make the median tilt of the
// sole over those frames zero, along the foot (the lowest points of its first and last segments) and
// across it (the ends of a capsule last segment). Call before snap_to_floor.
std::vector<FootFlattening> flatten_feet(const BodyModel& model, PoseTrack& track);

// Everything contact-mode inverse dynamics needs done to fitted poses, in order: align_to_floor,
// optionally flatten_feet (then align again, the feet having moved), snap_to_floor.
struct ContactPreparation {
  FloorAlignment floor;
  std::vector<FootFlattening> feet;  // empty unless flattened
  double snap_rms_m = 0.0;
};
ContactPreparation prepare_for_contact(const BodyModel& model, PoseTrack& track, bool flatten = false);

}  // namespace hdm
