// Force-plate maths: plate axes, the wrench moved to the surface and the COP, channel layouts per type.
#include "hdm/io/force_plates.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace hdm {
namespace {

ForcePlate walking2_plate1() {
  // walking2.c3d plate 1 (m): its x axis is lab -y, its z axis points into the floor.
  ForcePlate p;
  p.type = 2;
  p.corners_W = {Vec3(0.6646, 0.37932, 0), Vec3(0.6646, 0.84287, 0), Vec3(1.1726, 0.84287, 0), Vec3(1.1726, 0.37932, 0)};
  p.origin_P = Vec3(0, 0, 0.03784);
  set_plate_geometry(p);
  return p;
}

TEST(ForcePlates, AxesFromCorners) {
  const ForcePlate p = walking2_plate1();
  Mat3 expected;
  expected << 0, -1, 0,  //
      -1, 0, 0,          //
      0, 0, -1;
  EXPECT_LT((p.R_WP - expected).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(p.R_WP.determinant(), 1.0);
  EXPECT_LT((p.centre_W - Vec3(0.9186, 0.611095, 0)).norm(), 1e-12);
}

TEST(ForcePlates, OriginDirectionFollowsBtk) {
  EXPECT_EQ(sensor_to_surface_P(Vec3(1, 2, 30), 2), Vec3(-1, -2, -30));  // positive z: C -> S, negated
  EXPECT_EQ(sensor_to_surface_P(Vec3(1, 2, -30), 4), Vec3(1, 2, -30));
  EXPECT_EQ(sensor_to_surface_P(Vec3(0.2, 0.3, 40), 3), Vec3(0, 0, -40));  // Kistler: only az0
}

TEST(ForcePlates, WalkingTwoRowZeroByHand) {
  // walking2 row 0, plate 1, in SI: Fx Fy Fz (N), Mx My Mz (N.m) about the sensor.
  ForcePlate p = walking2_plate1();
  const Vec3 F(0.88972, -2.27511, 14.2064);
  const Vec3 M(1.24656, -0.481856, 0.480052);
  set_plate_wrench(p, {F}, {M});
  EXPECT_LT((p.force_W[0] - Vec3(2.27511, -0.88972, -14.2064)).norm(), 1e-12);
  // Moment about the surface centre: M + F x (0, 0, -0.03784), rotated.
  const Vec3 Mc = M + F.cross(Vec3(0, 0, -0.03784));
  EXPECT_LT((p.moment_W[0] - p.R_WP * Mc).norm(), 1e-12);
  EXPECT_NEAR(p.moment_W[0].x(), 0.448189, 1e-5);
  // The COP is on the surface, the moment about it is a pure free moment about the vertical.
  const Vec3 d = p.cop_W[0] - p.centre_W;
  EXPECT_NEAR(d.z(), 0.0, 1e-15);
  const Vec3 M_cop = p.moment_W[0] - d.cross(p.force_W[0]);
  EXPECT_NEAR(M_cop.x(), 0.0, 1e-12);
  EXPECT_NEAR(M_cop.y(), 0.0, 1e-12);
  EXPECT_NEAR(M_cop.z(), p.free_moment_nm[0], 1e-12);
  EXPECT_NEAR(p.free_moment_nm[0], -0.635289, 1e-5);
}

TEST(ForcePlates, WrenchRoundTripAndCopHelperAgree) {
  ForcePlate p = walking2_plate1();
  std::vector<Vec3> F{Vec3(10, -20, 700), Vec3(0, 0, 0), Vec3(-5, 3, 40)}, M{Vec3(30, -12, 4), Vec3(1, 2, 3), Vec3(0, 0, 0)};
  set_plate_wrench(p, F, M);
  EXPECT_FALSE(p.cop_W[1].allFinite());  // no normal force, no COP
  std::vector<Vec3> F2, M2;
  plate_frame_wrench(p, F2, M2);
  for (std::size_t i = 0; i < F.size(); ++i) {
    EXPECT_LT((F2[i] - F[i]).norm(), 1e-12);
    EXPECT_LT((M2[i] - M[i]).norm(), 1e-12);
  }
  for (std::size_t i : {std::size_t{0}, std::size_t{2}}) {
    Vec3 cop;
    double tz = 0;
    ASSERT_TRUE(centre_of_pressure(p.force_W[i], p.moment_W[i], p.centre_W, p.R_WP.col(2), cop, tz));
    EXPECT_LT((cop - p.cop_W[i]).norm(), 1e-12);
    EXPECT_NEAR(tz * p.R_WP(2, 2), p.free_moment_nm[i], 1e-12);
  }
}

TEST(ForcePlates, Type1ChannelsGiveTheSameWrench) {
  // Fx Fy Fz, COP x y (plate frame, from the surface centre), Tz.
  const Vec3 F(3, -4, 600), cop(0.05, -0.1, 0);
  const double tz = 2.5;
  const std::array<double, 6> ch{F.x(), F.y(), F.z(), cop.x(), cop.y(), tz};
  Vec3 F1, M1;
  wrench_from_channels(1, ch.data(), Vec3(0, 0, 0.02), {}, F1, M1);
  ForcePlate p = walking2_plate1();
  p.type = 1;
  p.origin_P = Vec3(0, 0, 0.02);
  set_plate_wrench(p, {F1}, {M1});
  EXPECT_LT((p.cop_W[0] - (p.centre_W + p.R_WP * cop)).norm(), 1e-12);
  EXPECT_NEAR(p.free_moment_nm[0], p.R_WP(2, 2) * tz, 1e-12);
}

TEST(ForcePlates, Type3KistlerIsTheSumOfItsSensors) {
  const double a = 0.12, b = 0.2, az0 = -0.045;
  // fx12 fx34 fy14 fy23 fz1 fz2 fz3 fz4; sensors 1..4 at (a, b), (-a, b), (-a, -b), (a, -b).
  const std::array<double, 8> ch{5, -3, 2, 7, 100, 150, 200, 120};
  Vec3 F, M;
  wrench_from_channels(3, ch.data(), Vec3(a, b, az0), {}, F, M);
  const std::array<Vec3, 4> at{Vec3(a, b, 0), Vec3(-a, b, 0), Vec3(-a, -b, 0), Vec3(a, -b, 0)};
  const std::array<Vec3, 4> f{Vec3(ch[0] / 2, ch[2] / 2, ch[4]), Vec3(ch[0] / 2, ch[3] / 2, ch[5]), Vec3(ch[1] / 2, ch[3] / 2, ch[6]),
                              Vec3(ch[1] / 2, ch[2] / 2, ch[7])};
  Vec3 Fs = Vec3::Zero(), Ms = Vec3::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    Fs += f[i];
    Ms += at[i].cross(f[i]);
  }
  EXPECT_LT((F - Fs).norm(), 1e-12);
  EXPECT_LT((M - Ms).norm(), 1e-12);
}

TEST(ForcePlates, Type4AppliesTheCalibrationMatrix) {
  const std::array<double, 6> ch{1, 2, 3, 4, 5, 6};
  Eigen::MatrixXd cal = Eigen::MatrixXd::Identity(6, 6) * 2.0;
  cal(2, 0) = 0.5;  // Fz picks up a little of channel 1
  Vec3 F, M;
  wrench_from_channels(4, ch.data(), Vec3::Zero(), cal, F, M);
  EXPECT_EQ(F, Vec3(2, 4, 6.5));
  EXPECT_EQ(M, Vec3(8, 10, 12));
}

TEST(ForcePlates, GivenCopPlateKeepsTheWholeTorque) {
  const ForcePlate p = force_plate_from_cop({Vec3(1, 2, 700)}, {Vec3(0.3, 0.4, 0)}, {Vec3(0.2, -0.1, 1.5)}, 600);
  EXPECT_EQ(p.type, 0);
  EXPECT_DOUBLE_EQ(p.rate_hz, 600);
  EXPECT_LT((p.moment_W[0] - (Vec3(0.3, 0.4, 0).cross(Vec3(1, 2, 700)) + Vec3(0.2, -0.1, 1.5))).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(p.free_moment_nm[0], 1.5);
  EXPECT_FALSE(p.corners_W[0].allFinite());
}

// The plates as a scale: a steady load is the weight; a walk, a plate nobody stands on, no plates or a
// plate without values is none.
TEST(ForcePlates, StandingWeightOnlyFromASteadyLoad) {
  const auto plate = [](std::vector<double> fz) {
    ForcePlate p;
    for (double f : fz) p.force_W.emplace_back(0.0, 0.0, f);
    return p;
  };
  std::vector<double> left(200), right(200), walk(200);
  for (int k = 0; k < 200; ++k) {
    left[k] = 300.0 + 3.0 * std::sin(0.3 * k);
    right[k] = 400.0 - 2.0 * std::cos(0.2 * k);
    walk[k] = k < 100 ? 700.0 : 0.0;
  }
  const std::optional<double> w = standing_weight_n({plate(left), plate(right)});
  ASSERT_TRUE(w.has_value());
  EXPECT_NEAR(*w, 700.0, 0.5);
  EXPECT_FALSE(standing_weight_n({plate(walk)}).has_value());
  EXPECT_FALSE(standing_weight_n({plate(std::vector<double>(200, 2.0))}).has_value());
  EXPECT_FALSE(standing_weight_n({}).has_value());
  EXPECT_FALSE(standing_weight_n({plate(std::vector<double>(200, std::nan("")))}).has_value());
  std::vector<double> gappy = left;
  for (int k = 0; k < 50; ++k) gappy[k] = std::nan("");
  EXPECT_NEAR(standing_weight_n({plate(gappy)}).value_or(0.0), 300.0, 1.0);
}

}  // namespace
}  // namespace hdm
