#pragma once
// A built-in range-of-motion plan: the standing body moves one joint group at a time through a
// large part of its range (neck, trunk, shoulders, elbows, wrists, hips, knees, ankles, toes, first
// right then left), as a functional calibration trial does. Subject calibration needs such motion to
// find joint centres that walking barely moves (neck, elbows, wrists).
#include "hdm/model/body_model.h"
#include "hdm/synth/walk_plan.h"

namespace hdm {

struct RomOptions {
  double move_time_s = 1.2;  // duration of each movement
  double rate_hz = 120.0;
};

// Joint angles and pelvis orientation per frame (the pelvis position is left to place_on_ground()).
JointAngleSequence rom_plan(const BodyModel& model, const RomOptions& options);

}  // namespace hdm
