#pragma once
// Where a placed body can touch the floor: the lowest points of its contact shapes and the sole points
// a foot may push on. Pure geometry of a BodyModel and its segment poses (kinematics.h), no physics.
#include <vector>

#include "hdm/model/body_model.h"
#include "hdm/model/kinematics.h"

namespace hdm {

// Lowest point of one shape whose segment frame is turned by R_WS, in the segment frame.
Vec3 lowest_point_S(const ShapeSpec& shape, const Mat3& R_WS);

// Lowest point of all contact segments (those with a contact group) of a placed body: the segment and
// the point in its frame. `contact_group` >= 0 restricts the search to that group (foot).
struct LowestPoint {
  int segment = -1;
  Vec3 point_S = Vec3::Zero();
  Vec3 point_W = Vec3::Zero();
};
LowestPoint lowest_contact_point(const BodyModel& model, const SegmentPoses& segments, int contact_group = -1);

// The bottom points (world) of a shape placed at (p_W, R_WS) where it can touch a floor below it,
// appended to `out`: a sphere's bottom; a capsule's two bottoms and the two bottom edges of its front
// half (segment +y, the plantar surface of a forefoot); a box's four lowest corners.
void sole_points(const ShapeSpec& shape, const Vec3& p_W, const Mat3& R_WS, std::vector<Vec3>& out);

// The centre (world) of a contact group's sole (a foot): the mean of its shapes' sole points, so that
// a left and a right foot placed as mirror images have mirrored centres.
Vec3 sole_centre_W(const BodyModel& model, const SegmentPoses& segments, int contact_group);

}  // namespace hdm
