#pragma once
// Which frames recorded force plates account for: a foot on the ground (in stance by the trial's foot
// events, or by events found from the motion) that no plate carries is a foot whose load the plates
// miss. On an overground walk the plates usually cover only part of the trial; measured-force inverse
// dynamics there is missing a foot's load, and energetics and comparisons belong to the window where
// every foot in stance stands on a plate.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "hdm/core/diagnostics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

struct PlateCoverage {
  // Per step (plates already at the track's frames, sample k = step k):
  std::vector<std::uint8_t> covered;  // 1: every foot in stance has a plate carrying more than the threshold
  std::vector<int> uncovered_steps;   // steps with a foot in stance that no plate carries
  // The longest run of covered steps with at least one foot in stance (track clock, s; step indices),
  // unset when there is none.
  std::optional<std::array<double, 2>> window_s;
  int window_first = -1;
  int window_last = -1;
  // 1 inside the window only (what the comparison with the plates and the energetics use).
  [[nodiscard]] std::vector<std::uint8_t> window_mask() const;
  // The plates' vertical force over the steps with a foot in stance, as a share of body weight (mean),
  // over the whole trial and over the uncovered steps.
  double plates_share_of_weight = 0.0;
  double plates_share_of_weight_uncovered = 0.0;
};

// Per foot (model contact groups) and step: 1 when the foot is in stance, from foot-strike and foot-off
// events (labels "Foot Strike"/"Foot Off", context "Left"/"Right" matching feet whose names end in
// "_l"/"_r"): from a strike to the next off of the same side. A stance open at the start (an off before
// any strike) or at the end counts from the first or to the last step. `edge_steps` leaves that many
// steps out at each end of a stance that the events place inside the trial: events found from the
// motion lie within a frame or two of the plates' own, and a plate only starts to carry a foot once
// it passes its threshold.
std::vector<std::vector<std::uint8_t>> stance_from_events(const BodyModel& model, const PoseTrack& track, int steps,
                                                          const std::vector<Event>& events, int edge_steps = 0);

// Each plate sample above min_force_n goes to the foot standing nearest its centre of pressure (as
// compare_with_plates does). Adds the warning "plates.foot_missed" naming the frames where a foot in
// stance has no plate, with the share of body weight the plates carry.
PlateCoverage plate_coverage(const BodyModel& model, const PoseTrack& track, const std::vector<ForcePlate>& plates,
                             const std::vector<std::vector<std::uint8_t>>& stance, double weight_n, bool plates_used,
                             Diagnostics& diagnostics, double min_force_n = 20.0);

}  // namespace hdm
