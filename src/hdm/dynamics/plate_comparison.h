#pragma once
// Ground forces estimated without plates (the contact and distributed supports) against force plates
// that were recorded but not used.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/io/motion_data.h"
#include "hdm/model/body_model.h"
#include "hdm/model/pose_track.h"

namespace hdm {

// Plates already at the track's frames (sample k = frame k = step k). Each plate sample carrying more
// than min_force_n is given to the foot whose segments, in the fitted pose of that frame, stand
// nearest its centre of pressure (the recording's feet, not the model's, which may walk a few cm
// beside them).
struct PlateComparison {
  int samples = 0;               // plate samples compared
  double vertical_rmse_n = 0.0;  // per-foot vertical force, estimate minus plate
  double vertical_rmse_over_weight = 0.0;
  double vertical_r = 0.0;  // Pearson correlation of the per-foot vertical forces compared
  // The floor the recording sets: the RMSE of the best split of the same total vertical force (the
  // whole body's, which the motion fixes), i.e. the total's error shared evenly by the loaded feet,
  // over the same samples. No split of the estimated total can score better.
  double floor_rmse_over_weight = 0.0;
  std::vector<Eigen::VectorXd> measured_vertical_n;  // per foot: steps, the plates' vertical force given to it
};
// With `only_steps`, only the steps marked 1 are compared (plate_coverage's window).
PlateComparison compare_with_plates(const BodyModel& model, const PoseTrack& track, const IdResult& id,
                                    const std::vector<ForcePlate>& plates, double min_force_n = 20.0,
                                    const std::vector<std::uint8_t>* only_steps = nullptr);

}  // namespace hdm
