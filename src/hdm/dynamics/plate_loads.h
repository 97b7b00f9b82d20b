#pragma once
// How recorded or virtual plate loads are put on the model: each plate sample goes to the foot whose
// segments stand nearest its centre of pressure, as a force at that point plus its free moment.
#include <span>
#include <vector>

#include "hdm/io/ground_loads.h"
#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

class World;

struct AppliedLoad {
  int foot = -1;     // contact group
  int segment = -1;  // the foot's segment nearest the centre of pressure (horizontally)
  Vec3 force_W = Vec3::Zero();
  Vec3 cop_W = Vec3::Zero();
  double free_moment_nm = 0.0;
};

// The contact segment nearest `point_W` horizontally, among the feet of `segments` (the placed body),
// and its foot (contact group); -1 for both when the model has no feet.
struct NearestFoot {
  int foot = -1;
  int segment = -1;
};
NearestFoot nearest_foot(const BodyModel& model, const SegmentPoses& segments, const Vec3& point_W);

// The samples carrying at least min_force_n with a finite centre of pressure, each given to the foot
// segment (of `segments`, the placed body) nearest it; written into `out` (its memory reused).
void plate_loads(const BodyModel& model, std::span<const PlateSample> samples, const SegmentPoses& segments, double min_force_n,
                 std::vector<AppliedLoad>& out);
// Sample k of each plate (past a plate's end: none).
void plate_samples(const std::vector<ForcePlate>& plates, int k, std::vector<PlateSample>& out);
// Adds the loads to the world's next step.
void apply_loads(World& world, const std::vector<AppliedLoad>& loads);

}  // namespace hdm
