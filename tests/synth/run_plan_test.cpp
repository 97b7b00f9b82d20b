#include "hdm/synth/run_plan.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/default_model.h"

namespace hdm {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

const BodyModel& model() {
  static const BodyModel m = BodyModel::compile(default_model_spec());
  return m;
}

// The placed poses' centre of mass, computed here from forward kinematics.
std::vector<Vec3> com_of(const RunPlan& plan) {
  std::vector<Vec3> c;
  for (const Pose& p : plan.track.poses) c.push_back(center_of_mass_W(model(), forward_kinematics(model(), p)));
  return c;
}

// The foot in stance at t (contact group), or -1 in flight; from the plan's stance list.
int stance_foot(const RunPlan& plan, double t) {
  for (const FootStance& s : plan.stances)
    if (t >= s.touchdown_s && t < s.toe_off_s) return s.foot;
  return -1;
}

// A plan whose stride is a whole number of frames (0.8 s at 250 Hz), so whole strides can be summed.
RunOptions whole_frame_options() {
  RunOptions o;
  o.step_frequency_hz = 2.5;
  o.rate_hz = 250.0;
  return o;
}

TEST(RunPlan, TimingHasTwoFlightPhasesPerStrideAndNoDoubleSupport) {
  const RunOptions o;
  const RunTiming t = run_timing(o);
  EXPECT_NEAR(t.stride_s, 2.0 / 2.9, 1e-12);
  EXPECT_NEAR(t.stance_s, 0.35 * t.stride_s, 1e-12);
  EXPECT_LT(t.stance_s, 0.5 * t.stride_s);
  EXPECT_GT(t.flight_s, 0.0);
  const RunPlan plan = run_plan(model(), o);
  ASSERT_EQ(plan.stances.size(), 2u * static_cast<std::size_t>(o.strides));
  for (std::size_t i = 0; i < plan.stances.size(); ++i) {
    const FootStance& s = plan.stances[i];
    EXPECT_EQ(s.foot, model().segments()[static_cast<std::size_t>(*model().find_segment(i % 2 == 0 ? "heel_r" : "heel_l"))].contact_group);
    EXPECT_NEAR(s.toe_off_s - s.touchdown_s, t.stance_s, 1e-12);
    if (i > 0) EXPECT_NEAR(s.touchdown_s - plan.stances[i - 1].toe_off_s, t.flight_s, 1e-12);  // flight between every two stances
  }
  // Two flight phases per stride: between stances 2i, 2i + 1 and 2i + 1, 2i + 2, plus the halves at the ends.
  ASSERT_EQ(plan.flights.size(), plan.stances.size() + 1);
  int flights_between = 0;
  for (const auto& [a, b] : plan.flights) flights_between += (b - a) > t.flight_s - 1e-9;
  EXPECT_EQ(flights_between, 2 * o.strides - 1);
  // Frame by frame, never two feet loaded: the known forces of the two feet never overlap.
  const int n = plan.track.frames();
  int loaded_frames = 0, flight_frames = 0;
  for (int k = 0; k < n; ++k) {
    const bool r = plan.ground[0].force_W[static_cast<std::size_t>(k)].norm() > 0.0;
    const bool l = plan.ground[1].force_W[static_cast<std::size_t>(k)].norm() > 0.0;
    EXPECT_FALSE(r && l) << "frame " << k;
    loaded_frames += r || l;
    flight_frames += !r && !l;
  }
  EXPECT_NEAR(static_cast<double>(loaded_frames) / n, 2 * o.duty_factor, 0.03);
  EXPECT_GT(flight_frames, 0);
}

TEST(RunPlan, CentreOfMassIsOnThePlannedPathAndBallisticInFlight) {
  const RunPlan plan = run_plan(model(), RunOptions{});
  const std::vector<Vec3> c = com_of(plan);
  const double dt = plan.track.dt(), g = 9.81;
  double path = 0.0, flight_err = 0.0;
  int flight_frames = 0;
  for (int k = 0; k < plan.track.frames(); ++k) path = std::max(path, (c[static_cast<std::size_t>(k)] - plan.com_W[static_cast<std::size_t>(k)]).norm());
  EXPECT_LT(path, 1e-12);
  for (int k = 1; k + 1 < plan.track.frames(); ++k) {
    const double t = plan.track.time_s(k);
    // Only where the three frames of the difference are all in flight.
    if (stance_foot(plan, t - dt) >= 0 || stance_foot(plan, t) >= 0 || stance_foot(plan, t + dt) >= 0) continue;
    const auto i = static_cast<std::size_t>(k);
    const Vec3 a = (c[i + 1] - 2.0 * c[i] + c[i - 1]) / (dt * dt);
    flight_err = std::max(flight_err, (a - Vec3(0, 0, -g)).cwiseAbs().maxCoeff());
    ++flight_frames;
  }
  std::printf("flight frames %d, worst |a_com - g| from the placed poses %.2e m/s^2\n", flight_frames, flight_err);
  EXPECT_GT(flight_frames, 10);
  // An exact parabola: the second difference is exact but for round-off (1e-15 m / dt^2 ~ 1e-10 m/s^2).
  EXPECT_LT(flight_err, 1e-6);
}

TEST(RunPlan, KnownForceIsMassTimesCentreOfMassAccelerationMinusGravity) {
  for (double rate : {120.0, 1000.0}) {
    RunOptions o;
    o.rate_hz = rate;
    const RunPlan plan = run_plan(model(), o);
    const std::vector<Vec3> c = com_of(plan);
    const double dt = plan.track.dt(), m = model().total_mass_kg(), bw = plan.weight_n;
    const Vec3 g(0, 0, -9.81);
    double smooth_worst = 0.0, worst = 0.0, sq = 0.0;
    int count = 0;
    for (int k = 1; k + 1 < plan.track.frames(); ++k) {
      const auto i = static_cast<std::size_t>(k);
      const Vec3 fd = m * ((c[i + 1] - 2.0 * c[i] + c[i - 1]) / (dt * dt) - g);
      const Vec3 known = plan.ground[0].force_W[i] + plan.ground[1].force_W[i];
      const double e = (fd - known).norm();
      worst = std::max(worst, e);
      sq += e * e;
      ++count;
      const double t = plan.track.time_s(k);
      // The half-sine's slope changes at touchdown and toe off; the difference across them is first order.
      if (stance_foot(plan, t - dt) == stance_foot(plan, t) && stance_foot(plan, t + dt) == stance_foot(plan, t))
        smooth_worst = std::max(smooth_worst, e);
    }
    std::printf("%g Hz: known force vs m (a_com - g) of the placed poses: RMS %.3f %% BW, worst %.3f %% BW (%.3f %% BW away from "
                "touchdown and toe off)\n",
                rate, 100.0 * std::sqrt(sq / count) / bw, 100.0 * worst / bw, 100.0 * smooth_worst / bw);
    // Finite-difference error: dt^2 / 12 x'''' with x'''' = F'' / m, about 1.6 N at 120 Hz; across a
    // slope change about |dF'| dt / 6, 4 % BW at 120 Hz.
    EXPECT_LT(smooth_worst, (rate < 500 ? 0.005 : 1e-4) * bw);
    EXPECT_LT(worst, (rate < 500 ? 0.06 : 0.01) * bw);
  }
}

TEST(RunPlan, VerticalForceAveragesToTheWeightOverWholeStrides) {
  const RunOptions o = whole_frame_options();
  const RunPlan plan = run_plan(model(), o);
  const int stride_frames = static_cast<int>(std::lround(plan.timing.stride_s * o.rate_hz));
  ASSERT_EQ(stride_frames, 200);
  const std::vector<Vec3> c = com_of(plan);
  const double dt = plan.track.dt(), m = model().total_mass_kg();
  for (int start : {0, 37, 100}) {
    double known = 0.0, fd = 0.0;
    for (int k = start; k < start + stride_frames; ++k) {
      const auto i = static_cast<std::size_t>(k);
      known += plan.ground[0].force_W[i].z() + plan.ground[1].force_W[i].z();
      if (k > 0) fd += m * ((c[i + 1] - 2.0 * c[i] + c[i - 1]).z() / (dt * dt) + 9.81);
    }
    known /= stride_frames;
    fd /= stride_frames;
    std::printf("stride from frame %d: mean known vertical force / weight %.6f, from the poses' centre of mass %.6f\n", start,
                known / plan.weight_n, fd / plan.weight_n);
    // Sampling a half-sine 70 times per stance: a few 1e-4.
    EXPECT_NEAR(known / plan.weight_n, 1.0, 1e-3);
    if (start > 0) EXPECT_NEAR(fd / plan.weight_n, 1.0, 1e-3);
  }
  EXPECT_NEAR(plan.peak_vertical_force_n / plan.weight_n, std::numbers::pi * 0.5 / (2.0 * 0.35), 1e-9);
}

TEST(RunPlan, SpeedIsTheOneAskedWithZeroNetHorizontalImpulsePerStance) {
  RunOptions o = whole_frame_options();
  o.speed_m_s = 4.2;
  const RunPlan plan = run_plan(model(), o);
  const int stride_frames = 200;
  const std::vector<Vec3> c = com_of(plan);
  double worst = 0.0;
  for (int k = 0; k + stride_frames < plan.track.frames(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Vec3 d = c[i + stride_frames] - c[i];
    worst = std::max({worst, std::abs(d.y() / plan.timing.stride_s - o.speed_m_s), std::abs(d.x()), std::abs(d.z())});
  }
  EXPECT_LT(worst, 1e-9);  // each stride repeats, one stride length ahead
  double v_min = 1e9, v_max = -1e9;
  for (const Vec3& v : plan.com_velocity_W) {
    v_min = std::min(v_min, v.y());
    v_max = std::max(v_max, v.y());
  }
  std::printf("forward speed %.3f .. %.3f m/s about %.2f\n", v_min, v_max, o.speed_m_s);
  EXPECT_GT(v_min, 0.85 * o.speed_m_s);
  EXPECT_LT(v_max, 1.15 * o.speed_m_s);
  // Per stance: braking then propulsion, net impulse zero (to the sampling of the stance).
  const double dt = plan.track.dt();
  for (const FootStance& s : plan.stances) {
    double net = 0.0, braking = 0.0, fmin = 0.0, fmax = 0.0;
    for (int k = 0; k < plan.track.frames(); ++k) {
      const double t = plan.track.time_s(k);
      if (t < s.touchdown_s || t >= s.toe_off_s) continue;
      const double fy = plan.ground[static_cast<std::size_t>(s.foot)].force_W[static_cast<std::size_t>(k)].y();
      net += fy * dt;
      braking += std::min(fy, 0.0) * dt;
      fmin = std::min(fmin, fy);
      fmax = std::max(fmax, fy);
    }
    EXPECT_LT(std::abs(net), 0.02 * std::abs(braking));
    EXPECT_LT(fmin, -0.1 * plan.weight_n);
    EXPECT_GT(fmax, 0.1 * plan.weight_n);
  }
}

TEST(RunPlan, StanceFootNeitherSlidesNorPenetratesAndBothFeetClearTheFloorOutOfStance) {
  for (FootStrike strike : {FootStrike::kRearfoot, FootStrike::kForefoot}) {
    RunOptions o;
    o.strike = strike;
    const RunPlan plan = run_plan(model(), o);
    const int n = plan.track.frames();
    std::vector<SegmentPoses> sp;
    for (const Pose& p : plan.track.poses) sp.push_back(forward_kinematics(model(), p));
    double height = 0.0, slip = 0.0, clearance = 1e9, land = 0.0;
    for (int k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const double t = plan.track.time_s(k);
      const int foot = stance_foot(plan, t);
      for (int g = 0; g < 2; ++g) {
        const LowestPoint low = lowest_contact_point(model(), sp[i], g);
        if (g == foot) {
          height = std::max(height, std::abs(low.point_W.z()));
        } else {
          clearance = std::min(clearance, low.point_W.z());
        }
      }
      if (foot < 0) continue;
      const LowestPoint low = lowest_contact_point(model(), sp[i], foot);
      if (k > 0 && stance_foot(plan, t - plan.track.dt()) == foot) {
        // Last frame's contact point, where it is now.
        const LowestPoint before = lowest_contact_point(model(), sp[i - 1], foot);
        const auto s = static_cast<std::size_t>(before.segment);
        const Vec3 now = sp[i].p_W[s] + sp[i].R_W[s] * before.point_S;
        slip = std::max(slip, std::hypot(now.x() - before.point_W.x(), now.y() - before.point_W.y()));
      } else {
        // Touchdown: the first contact is the heel for a rearfoot strike, the toes for a forefoot strike.
        const std::string& seg = model().segments()[static_cast<std::size_t>(low.segment)].name;
        EXPECT_EQ(seg.substr(0, 4), strike == FootStrike::kRearfoot ? "heel" : "toes") << "t = " << t;
        land = std::max(land, std::abs(low.point_W.x()) - 0.5 * o.step_width_m);
      }
    }
    std::printf("%s: stance foot height %.1e m, slip %.1e m per frame, lowest foot out of stance %.2e m above the floor, report: "
                "clearance %.2e m, correction %.1f deg, %d rounds\n",
                std::string(foot_strike_name(strike)).c_str(), height, slip, clearance, plan.report.min_clearance_m,
                plan.report.max_correction_rad * kRadToDeg, plan.report.iterations);
    EXPECT_LT(height, 1e-9);
    EXPECT_LT(slip, 1e-9);
    EXPECT_GT(clearance, 0.0);
    EXPECT_LT(std::abs(land), 1e-6);  // the foot lands on its centre of pressure's side line
    EXPECT_NEAR(plan.report.max_stance_slip_m, slip, 1e-12);
    EXPECT_NEAR(plan.report.min_clearance_m, clearance, 1e-12);
  }
}

TEST(RunPlan, CentreOfPressureStaysUnderTheFootAndForcesWithinFriction) {
  for (FootStrike strike : {FootStrike::kRearfoot, FootStrike::kForefoot}) {
    RunOptions o;
    o.strike = strike;
    const RunPlan plan = run_plan(model(), o);
    double ratio = 0.0;
    for (int g = 0; g < 2; ++g)
      for (const Vec3& f : plan.ground[static_cast<std::size_t>(g)].force_W)
        if (f.z() > 0.05 * plan.weight_n) ratio = std::max(ratio, std::hypot(f.x(), f.y()) / f.z());
    std::printf("%s: peak vertical %.2f BW, horizontal/vertical up to %.2f, COP %.1f mm off its planned path and %.1f mm outside the "
                "foot at worst (vertical > 20 %% BW), flight dH/dt up to %.1f N m\n",
                std::string(foot_strike_name(strike)).c_str(), plan.peak_vertical_force_n / plan.weight_n, ratio,
                1e3 * plan.report.max_cop_offset_m, 1e3 * plan.report.max_cop_outside_foot_m, plan.report.max_flight_moment_nm);
    EXPECT_LT(ratio, 0.6);
    // The given centre of pressure is under the stance foot's sole (within the sole's rounding).
    EXPECT_LT(plan.report.max_cop_outside_foot_m, 0.02);
  }
}

// Newton-Euler about the centre of mass, computed here from the placed poses: the rate of change of
// the whole body's angular momentum (each segment's spin and its mass moving about the centre, by
// central differences) against the moment of the known ground forces at their centres of pressure,
// with their free moments (pitch and roll only in flight, where the curves' twist is left). Before the
// plan turned the body to keep its momentum, the literature curves left up to 458 N m unbalanced in
// flight and put the balancing centre of pressure 2.5 m off.
TEST(RunPlan, KnownForcesBalanceTheAngularMomentumAboutTheCentreOfMass) {
  for (FootStrike strike : {FootStrike::kRearfoot, FootStrike::kForefoot}) {
    RunOptions o;
    o.strike = strike;
    const RunPlan plan = run_plan(model(), o);
    const int n = plan.track.frames();
    const double dt = 1.0 / o.rate_hz;
    std::vector<SegmentPoses> seg;
    for (const Pose& p : plan.track.poses) seg.push_back(forward_kinematics(model(), p));
    const std::vector<Vec3> com = com_of(plan);
    std::vector<Vec3> h(static_cast<std::size_t>(n), Vec3::Zero());
    for (int k = 1; k + 1 < n; ++k) {
      const auto a = static_cast<std::size_t>(k - 1), b = static_cast<std::size_t>(k + 1), u = static_cast<std::size_t>(k);
      const Vec3 vc = (com[b] - com[a]) / (2 * dt);
      for (std::size_t i = 0; i < model().segments().size(); ++i) {
        const MassProperties& m = model().segments()[i].mass;
        const Eigen::AngleAxisd turn(seg[b].R_W[i] * seg[a].R_W[i].transpose());
        const Vec3 w = turn.angle() * turn.axis() / (2 * dt);
        h[u] += m.mass_kg * (seg[u].p_W[i] - com[u]).cross((seg[b].p_W[i] - seg[a].p_W[i]) / (2 * dt) - vc) +
                seg[u].R_W[i] * m.inertia_kg_m2 * seg[u].R_W[i].transpose() * w;
      }
    }
    double flight = 0.0, stance = 0.0, swing = 0.0;
    for (int k = 2; k + 2 < n; ++k) {
      const auto u = static_cast<std::size_t>(k);
      const Vec3 rate = (h[u + 1] - h[u - 1]) / (2 * dt);
      Vec3 moment = Vec3::Zero();
      for (const ForcePlate& g : plan.ground) {
        if (!(g.force_W[u].z() > 0.0)) continue;
        moment += (g.cop_W[u] - com[u]).cross(g.force_W[u]) + Vec3(0, 0, g.free_moment_nm[u]);
      }
      // About the vertical only in stance: in flight the curves' twist is left (documented).
      const bool in_flight = stance_foot(plan, plan.track.time_s(k)) < 0;
      const double off = in_flight ? (rate - moment).head<2>().norm() : (rate - moment).norm();
      double& worst = stance_foot(plan, plan.track.time_s(k)) < 0 ? flight : stance;
      worst = std::max(worst, off);
      swing = std::max(swing, (h[u] - h[2]).head<2>().norm());
    }
    std::printf("%s: unbalanced moment about the centre of mass up to %.2f N m in flight (pitch and roll), %.2f N m in stance; pitch "
                "and roll momentum within %.3f kg m^2/s of its first value; the body turned up to %.1f deg in %d rounds; free moment "
                "up to %.0f N m, %.0f N m of twist left in flight\n",
                std::string(foot_strike_name(strike)).c_str(), flight, stance, swing, plan.report.max_turn_rad * kRadToDeg,
                plan.report.turn_rounds, plan.report.max_free_moment_nm, plan.report.max_flight_moment_nm);
    // A centimetre of centre of pressure at body weight is about 9 N m.
    EXPECT_LT(flight, 5.0);
    EXPECT_LT(stance, 10.0);
    EXPECT_LT(plan.report.max_flight_tilt_moment_nm, 5.0);
    // The centre of pressure the pitch and roll momentum needs, within a sixth of the foot's length of
    // the planned one (the curves alone: 2.5 m).
    EXPECT_LT(plan.report.max_cop_offset_m, 0.05);
    EXPECT_LT(plan.report.max_turn_rad, 0.3);
  }
}

// Every joint inside the model's range on every plan, not only the default: a forefoot strike's
// stance leg leaves the floor nearly straight and fast, and carrying its rate into swing bent the knee
// 54 deg past straight (125 deg at 4 m/s) before the carry was limited to the ranges.
TEST(RunPlan, EveryJointStaysInItsRange) {
  for (const auto& [strike, speed] : {std::pair{FootStrike::kRearfoot, 3.5}, std::pair{FootStrike::kForefoot, 3.5},
                                      std::pair{FootStrike::kRearfoot, 4.0}, std::pair{FootStrike::kForefoot, 4.0}}) {
    RunOptions o;
    o.strike = strike;
    o.speed_m_s = speed;
    const RunPlan plan = run_plan(model(), o);
    const std::string name = fmt::format("{} at {} m/s", foot_strike_name(strike), speed);
    double knee_min = 1e9;
    const int knee = *model().find_dof("knee_flexion_r");
    for (const Pose& p : plan.track.poses) {
      knee_min = std::min(knee_min, p.q[knee] * kRadToDeg);
      for (int i = 0; i < model().dof_count(); ++i) {
        const Dof& d = model().dofs()[static_cast<std::size_t>(i)];
        EXPECT_GE(p.q[i], d.lo_rad - 1e-12) << name << ": " << d.name;
        EXPECT_LE(p.q[i], d.hi_rad + 1e-12) << name << ": " << d.name;
      }
    }
    std::printf("%s: right knee at least %.1f deg, toe off's rate carried into swing %.0f%% at least\n", name.c_str(), knee_min,
                100.0 * plan.report.min_swing_rate_carried);
    EXPECT_GT(plan.report.min_swing_rate_carried, 0.0) << name;
  }
}

TEST(RunPlan, LooksLikeRunning) {
  const RunPlan plan = run_plan(model(), RunOptions{});
  const int knee = *model().find_dof("knee_flexion_r"), hip = *model().find_dof("hip_flexion_r");
  double stance_knee = 0.0, swing_knee = 0.0, hip_min = 1e9, hip_max = -1e9;
  for (int k = 0; k < plan.track.frames(); ++k) {
    const Eigen::VectorXd& q = plan.track.poses[static_cast<std::size_t>(k)].q;
    const bool right_stance = stance_foot(plan, plan.track.time_s(k)) == 0;
    (right_stance ? stance_knee : swing_knee) = std::max(right_stance ? stance_knee : swing_knee, q[knee] * kRadToDeg);
    hip_min = std::min(hip_min, q[hip] * kRadToDeg);
    hip_max = std::max(hip_max, q[hip] * kRadToDeg);
    for (int i = 0; i < model().dof_count(); ++i) {
      const Dof& d = model().dofs()[static_cast<std::size_t>(i)];
      EXPECT_GE(q[i], d.lo_rad - 1e-12) << d.name;
      EXPECT_LE(q[i], d.hi_rad + 1e-12) << d.name;
    }
  }
  std::printf("right knee: stance peak %.1f deg, swing peak %.1f deg; right hip %.1f .. %.1f deg\n", stance_knee, swing_knee, hip_min,
              hip_max);
  // The literature's 40-45 deg at 3.5 m/s is exceeded: the stance corrections lower the body onto the
  // half-sine's centre of mass path with the knee (65 deg at the defaults).
  EXPECT_GT(stance_knee, 30.0);
  EXPECT_LT(stance_knee, 70.0);
  EXPECT_GT(swing_knee, 75.0);
  EXPECT_LT(swing_knee, 110.0);
  EXPECT_LT(hip_min, -3.0);
  EXPECT_GT(hip_max, 30.0);
  // The pelvis bobs about 6-10 cm per step.
  double z_min = 1e9, z_max = -1e9;
  for (const Vec3& c : plan.com_W) {
    z_min = std::min(z_min, c.z());
    z_max = std::max(z_max, c.z());
  }
  EXPECT_GT(z_max - z_min, 0.05);
  EXPECT_LT(z_max - z_min, 0.12);
}

TEST(RunPlan, RejectsOptionsOutOfRange) {
  RunOptions o;
  o.duty_factor = 0.5;
  try {
    run_plan(model(), o);
    FAIL() << "duty factor 0.5 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("duty factor"), std::string::npos) << e.what();
  }
  o = RunOptions{};
  o.speed_m_s = 0.0;
  EXPECT_THROW(run_timing(o), Error);
  EXPECT_EQ(parse_foot_strike("forefoot"), FootStrike::kForefoot);
  EXPECT_THROW(parse_foot_strike("midfoot"), Error);
}

}  // namespace
}  // namespace hdm
