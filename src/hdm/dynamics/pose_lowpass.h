#pragma once
// Conditioning of a fitted pose sequence before inverse dynamics, which differentiates it twice.
#include <vector>

#include "hdm/model/pose_track.h"

namespace hdm {

// Zero-lag 4th-order Butterworth low-pass (filters.h) of every joint angle, the root position and the
// root orientation (quaternion components made continuous in sign, filtered, renormalized), the ends
// keeping their curvature (lowpass_zero_lag's keep_edge_curvature). cutoff_hz <= 0 returns the poses
// unchanged. Throws hdm::Error when the cutoff is not below the Nyquist limit.
PoseTrack lowpass_poses(const PoseTrack& track, double cutoff_hz);

}  // namespace hdm
