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

// A flight found in a motion (hold_flights): frames first_frame..last_frame, and the centre of mass's
// vertical acceleration over them (m/s^2, the fitted parabola's; gravity is -9.81).
struct Flight {
  int first_frame = 0;
  int last_frame = 0;
  double fall_m_s2 = 0.0;
};

// A flight, as snap_to_floor tells it: a stretch of at least 3 frames whose lower foot is more than
// kAirborneHeightM up (correction[k] < -kAirborneHeightM, correction being minus the lower foot's
// height) and which is not the whole trial, over which the centre of mass's height (com_z, m) follows
// a parabola whose acceleration is gravity within kFlightFallToleranceM_s2 and which it leaves by less
// than kFlightPathToleranceM RMS. Each flight's frames take the corrections of the standing frames on
// either side, linear between them (at a trial's end, the one standing frame's), so that the body
// keeps its ballistic path. A body that only floats (its feet up, its centre of mass not falling
// freely: a fit or a made-up motion off the floor) is left to be put on the floor. Returns the flights.
inline constexpr double kAirborneHeightM = 0.01;
inline constexpr double kGravityM_s2 = 9.81;
inline constexpr double kFlightFallToleranceM_s2 = 0.5 * kGravityM_s2;
inline constexpr double kFlightPathToleranceM = 0.005;
std::vector<Flight> hold_flights(std::vector<double>& correction, const std::vector<double>& com_z, double rate_hz);

// After align_to_floor: moves the whole body vertically, frame by frame, so that its lower foot
// touches z = 0, the correction being low-passed at cutoff_hz (zero lag) so that it adds no jerk.
// Pose fitting leaves a few millimetres of scatter in the stance foot's height, which stiff contact
// would otherwise turn into kicks of the whole body. A flight is not pulled down (hold_flights):
// pulling a run's flights onto the floor bent its ballistic centre of mass, and the ground forces
// estimated from it then carried weight through the flights (docs/dynamics.md).
struct FloorSnap {
  double rms_m = 0.0;           // RMS of the correction (m)
  std::vector<Flight> flights;  // the flights left in the air
};
FloorSnap snap_to_floor(const BodyModel& model, PoseTrack& track, double cutoff_hz = 4.0);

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
  std::vector<Flight> flights;  // snap_to_floor's
};
ContactPreparation prepare_for_contact(const BodyModel& model, PoseTrack& track, bool flatten = false);

}  // namespace hdm
