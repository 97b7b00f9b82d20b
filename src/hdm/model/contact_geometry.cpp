#include "hdm/model/contact_geometry.h"

#include <algorithm>
#include <array>

namespace hdm {

Vec3 lowest_point_S(const ShapeSpec& shape, const Mat3& R_WS) {
  const Vec3 down_S = R_WS.transpose() * -Vec3::UnitZ();
  switch (shape.type) {
    case ShapeType::kSphere:
      return shape.radius_m * down_S;
    case ShapeType::kCapsule: {
      Vec3 half = Vec3::Zero();
      half[shape.axis] = 0.5 * shape.length_m;
      const Vec3 end = half.dot(down_S) >= 0 ? half : Vec3(-half);
      return end + shape.radius_m * down_S;
    }
    case ShapeType::kBox: {
      Vec3 c;
      for (int i = 0; i < 3; ++i) c[i] = (down_S[i] >= 0 ? 0.5 : -0.5) * shape.size_m[i];
      return c;
    }
  }
  return Vec3::Zero();
}

LowestPoint lowest_contact_point(const BodyModel& model, const SegmentPoses& segments, int contact_group) {
  LowestPoint best;
  double z = 1e300;
  for (std::size_t i = 0; i < model.segments().size(); ++i) {
    const Segment& s = model.segments()[i];
    if (s.contact_group < 0 || (contact_group >= 0 && s.contact_group != contact_group)) continue;
    const Vec3 l = lowest_point_S(s.shape, segments.R_W[i]);
    const Vec3 w = segments.p_W[i] + segments.R_W[i] * l;
    if (w.z() < z) {
      z = w.z();
      best = {static_cast<int>(i), l, w};
    }
  }
  return best;
}

void sole_points(const ShapeSpec& shape, const Vec3& p, const Mat3& R, std::vector<Vec3>& out) {
  const Vec3 down(0.0, 0.0, -1.0);
  switch (shape.type) {
    case ShapeType::kSphere:
      out.push_back(p + shape.radius_m * down);
      break;
    case ShapeType::kCapsule: {
      const Vec3 half = 0.5 * shape.length_m * R.col(shape.axis);
      out.push_back(p + half + shape.radius_m * down);
      out.push_back(p - half + shape.radius_m * down);
      // The sole under its front half: the plantar surface of a forefoot reaches the front of the
      // capsule (segment +y, anterior), a toe-off pivot that the round bottom alone would not have.
      const Vec3 front = R * Vec3(0.0, shape.radius_m, -shape.radius_m);
      out.push_back(p + half + front);
      out.push_back(p - half + front);
      break;
    }
    case ShapeType::kBox: {
      std::array<Vec3, 8> corners;
      for (int i = 0; i < 8; ++i) {
        const Vec3 s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
        corners[static_cast<std::size_t>(i)] = p + R * s.cwiseProduct(shape.size_m);
      }
      std::sort(corners.begin(), corners.end(), [](const Vec3& a, const Vec3& b) { return a.z() < b.z(); });
      for (int i = 0; i < 4; ++i) out.push_back(corners[static_cast<std::size_t>(i)]);
      break;
    }
  }
}

Vec3 sole_centre_W(const BodyModel& model, const SegmentPoses& segments, int contact_group) {
  std::vector<Vec3> points;
  for (int s : model.contact_groups()[static_cast<std::size_t>(contact_group)].segments) {
    const auto k = static_cast<std::size_t>(s);
    sole_points(model.segments()[k].shape, segments.p_W[k], segments.R_W[k], points);
  }
  Vec3 sum = Vec3::Zero();
  for (const Vec3& p : points) sum += p;
  return points.empty() ? sum : Vec3(sum / static_cast<double>(points.size()));
}

}  // namespace hdm
