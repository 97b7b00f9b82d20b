// Axis conventions: the y-up rotation is proper, the guess finds the vertical, the precedence holds.
#include "hdm/io/axes.h"

#include <gtest/gtest.h>

#include "hdm/core/error.h"
#include "hdm/io/force_plates.h"
#include "hdm/io/motion_data.h"

namespace hdm {
namespace {

TEST(Axes, YUpRotationIsProperAndMapsYToZ) {
  const Mat3 R = R_world_from_file(UpAxis::kY);
  EXPECT_DOUBLE_EQ(R.determinant(), 1.0);  // never a mirror
  EXPECT_TRUE((R * R.transpose()).isIdentity(0.0));
  EXPECT_EQ(R * Vec3(0, 1, 0), Vec3(0, 0, 1));   // file up -> world up
  EXPECT_EQ(R * Vec3(1, 0, 0), Vec3(1, 0, 0));   // forward stays forward
  EXPECT_EQ(R * Vec3(0, 0, 1), Vec3(0, -1, 0));  // OpenSim's right (+z) -> world -y
  EXPECT_TRUE(R_world_from_file(UpAxis::kZ).isIdentity(0.0));
}

TEST(Axes, ParseUpAxis) {
  EXPECT_EQ(parse_up_axis("Y"), UpAxis::kY);
  EXPECT_EQ(parse_up_axis("+z"), UpAxis::kZ);
  EXPECT_EQ(parse_up_axis("auto"), UpAxis::kAuto);
  try {
    (void)parse_up_axis("x", "--up");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "--up: 'x' is not an up axis; use y, z or auto");
  }
}

// A standing body's markers: 1.7 m tall along `up`, 0.4 m wide, 0.25 m deep.
MarkerData body(int up_axis) {
  MarkerData m;
  m.labels = {"a", "b", "c", "d", "e", "f"};
  m.rate_hz = 100;
  m.resize(3, 6, false);
  const double heights[] = {0.05, 0.5, 0.9, 1.2, 1.45, 1.7};
  for (int f = 0; f < 3; ++f)
    for (int k = 0; k < 6; ++k) {
      Vec3 p(0.25 * (k % 2), 0.4 * ((k / 2) % 2), 0);
      const double side = p[up_axis];
      p[up_axis] = heights[k];
      p[up_axis == 1 ? 2 : 1] = side + 0.4 * (k % 3 == 0);
      m.at(f, k) = p;
    }
  return m;
}

TEST(Axes, GuessFindsTheVerticalOrSaysItCannot) {
  std::string why;
  EXPECT_EQ(guess_up_axis(body(2), &why), UpAxis::kZ) << why;
  EXPECT_EQ(guess_up_axis(body(1), &why), UpAxis::kY) << why;
  MarkerData few;
  few.labels = {"a", "b"};
  few.resize(2, 2, false);
  EXPECT_FALSE(guess_up_axis(few, &why).has_value());
  EXPECT_NE(why.find("too few markers"), std::string::npos);
  MarkerData cube = body(2);
  for (Vec3& p : cube.positions_W) p = p.cwiseProduct(Vec3(1, 1, 0.3));  // no axis clearly longest
  EXPECT_FALSE(guess_up_axis(cube, &why).has_value()) << why;
}

TEST(Axes, PrecedenceCommandLineThenMetadataThenGuessThenFormat) {
  std::string reason;
  const MarkerData y_body = body(1);
  EXPECT_EQ(resolve_up_axis(UpAxis::kZ, UpAxis::kY, &y_body, UpAxis::kY, reason), UpAxis::kZ);
  EXPECT_NE(reason.find("requested with --up"), std::string::npos);
  EXPECT_NE(reason.find("metadata says y"), std::string::npos);
  EXPECT_EQ(resolve_up_axis(UpAxis::kAuto, UpAxis::kZ, &y_body, UpAxis::kY, reason), UpAxis::kZ);
  EXPECT_NE(reason.find("metadata"), std::string::npos);
  EXPECT_EQ(resolve_up_axis(UpAxis::kAuto, std::nullopt, &y_body, UpAxis::kZ, reason), UpAxis::kY);
  EXPECT_NE(reason.find("guessed"), std::string::npos);
  EXPECT_EQ(resolve_up_axis(UpAxis::kAuto, std::nullopt, nullptr, UpAxis::kY, reason), UpAxis::kY);
  EXPECT_NE(reason.find("convention"), std::string::npos);
}

TEST(Axes, RotatingAPlateKeepsItsWrenchConsistent) {
  ForcePlate p;
  p.corners_W = {Vec3(0.5, 0, 0.5), Vec3(0, 0, 0.5), Vec3(0, 0, 0), Vec3(0.5, 0, 0)};  // y-up lab, plate z down (-y)
  set_plate_geometry(p);
  set_plate_wrench(p, {Vec3(1, 2, -700)}, {Vec3(10, -20, 3)});
  ForcePlate q = p;
  rotate_force_plate(q, R_world_from_file(UpAxis::kY));
  EXPECT_GT(q.force_W[0].z(), 699.0);  // the reaction now points up world z
  EXPECT_LT((q.R_WP - plate_axes_from_corners(q.corners_W)).norm(), 1e-12);
  // The COP rotates with the plate.
  EXPECT_LT((q.cop_W[0] - R_world_from_file(UpAxis::kY) * p.cop_W[0]).norm(), 1e-12);
}

}  // namespace
}  // namespace hdm
