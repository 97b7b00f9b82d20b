#include "hdm/synth/walk_plan.h"

#include <cmath>
#include <numbers>

#include "hdm/core/error.h"

namespace hdm {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Knots = std::vector<std::pair<double, double>>;

// Right side, degrees, gait cycle from right heel strike (0 %); toe off at about 62 %.
const Knots kHipFlexion{{0, 30}, {10, 27}, {20, 19}, {30, 10}, {40, 1}, {50, -7}, {56, -9}, {62, -3}, {70, 14}, {80, 27}, {88, 33}, {95, 31}};
const Knots kKneeFlexion{{0, 4}, {6, 12}, {15, 18}, {25, 12}, {35, 6}, {45, 5}, {55, 20}, {62, 38}, {72, 60}, {80, 50}, {90, 22}, {96, 6}};
const Knots kAnkleDorsiflexion{{0, 0}, {7, -6}, {15, 1}, {30, 7}, {45, 10}, {54, 2}, {62, -15}, {70, -8}, {80, 1}, {90, 1}};
const Knots kHipAdduction{{0, 2}, {15, 6}, {30, 4}, {50, 0}, {65, -6}, {80, -3}};
const Knots kHipRotation{{0, 3}, {25, 0}, {50, -3}, {75, 0}};
const Knots kTarsal{{0, 0}, {40, 2}, {55, 10}, {62, 6}, {72, 0}};
// Pelvis, degrees: rotation (positive turns the pelvis to the left: right side forward), obliquity
// (positive lifts the right side), anterior tilt.
const Knots kPelvisRotation{{0, 5}, {25, 0}, {50, -5}, {75, 0}};
const Knots kPelvisObliquity{{0, 0}, {15, 4}, {35, 1}, {50, 0}, {65, -4}, {85, -1}};
const Knots kPelvisTilt{{0, 10}, {15, 11.5}, {30, 10}, {50, 10}, {65, 11.5}, {80, 10}};

// 1 while the foot is flat (about 12-38 % of the cycle), 0 outside 6-46 %, smooth in between.
double foot_flat_weight(double phase_percent) {
  double p = std::fmod(phase_percent, 100.0);
  if (p < 0) p += 100.0;
  auto smooth = [](double x) { return x <= 0 ? 0.0 : x >= 1 ? 1.0 : x * x * (3 - 2 * x); };
  return smooth((p - 6.0) / 6.0) * (1.0 - smooth((p - 38.0) / 8.0));
}

}  // namespace

double periodic_curve(const std::vector<std::pair<double, double>>& knots, double phase_percent) {
  const std::size_t n = knots.size();
  if (n == 0) return 0.0;
  if (n == 1) return knots[0].second;
  double p = std::fmod(phase_percent, 100.0);
  if (p < 0) p += 100.0;
  // Knot i with t_i <= p < t_{i+1}, wrapping.
  std::size_t i = n - 1;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (p >= knots[k].first && p < knots[k + 1].first) {
      i = k;
      break;
    }
  }
  if (p < knots[0].first) i = n - 1;
  auto t_at = [&](long k) {
    const long m = static_cast<long>(n);
    const long wrap = (k < 0) ? -1 : (k >= m ? 1 : 0);
    return knots[static_cast<std::size_t>((k % m + m) % m)].first + 100.0 * static_cast<double>(wrap);
  };
  auto v_at = [&](long k) {
    const long m = static_cast<long>(n);
    return knots[static_cast<std::size_t>((k % m + m) % m)].second;
  };
  const long a = static_cast<long>(i), b = a + 1;
  double t0 = t_at(a), t1 = t_at(b);
  if (p < t0) p += 100.0;
  const double h = t1 - t0;
  const double m0 = (v_at(a + 1) - v_at(a - 1)) / (t_at(a + 1) - t_at(a - 1)) * h;
  const double m1 = (v_at(b + 1) - v_at(b - 1)) / (t_at(b + 1) - t_at(b - 1)) * h;
  const double s = (p - t0) / h, s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v_at(a) + (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * v_at(b) + (s3 - s2) * m1;
}

JointAngleSequence walk_plan(const BodyModel& model, const WalkOptions& o) {
  if (o.strides < 1 || o.strides > 100) fail("walk plan: strides must be 1..100, got {}", o.strides);
  if (!(o.stride_time_s > 0.3 && o.stride_time_s < 5.0)) fail("walk plan: stride time must be 0.3..5 s, got {}", o.stride_time_s);
  if (!(o.rate_hz >= 10.0 && o.rate_hz <= 2000.0)) fail("walk plan: rate must be 10..2000 Hz, got {}", o.rate_hz);
  auto need = [&](const char* name) {
    auto i = model.find_dof(name);
    if (!i) fail("walk plan: model '{}' has no DOF '{}'; the built-in walk needs the default model's DOF names", model.name(), name);
    return *i;
  };
  const int hip_flex[2] = {need("hip_flexion_r"), need("hip_flexion_l")};
  const int hip_add[2] = {need("hip_adduction_r"), need("hip_adduction_l")};
  const int hip_rot[2] = {need("hip_rotation_r"), need("hip_rotation_l")};
  const int knee[2] = {need("knee_flexion_r"), need("knee_flexion_l")};
  const int ankle[2] = {need("ankle_dorsiflexion_r"), need("ankle_dorsiflexion_l")};
  const int tarsal[2] = {need("tarsal_dorsiflexion_r"), need("tarsal_dorsiflexion_l")};
  const int sh_flex[2] = {need("shoulder_flexion_r"), need("shoulder_flexion_l")};
  const int sh_abd[2] = {need("shoulder_abduction_r"), need("shoulder_abduction_l")};
  const int elbow[2] = {need("elbow_flexion_r"), need("elbow_flexion_l")};
  const int lumbar_rot = need("lumbar_rotation"), thoracic_rot = need("thoracic_rotation");
  const int sacral_flex = need("sacral_flexion"), lumbar_flex = need("lumbar_flexion");

  JointAngleSequence seq;
  seq.rate_hz = o.rate_hz;
  const int frames = static_cast<int>(std::lround(o.strides * o.stride_time_s * o.rate_hz)) + 1;
  for (int f = 0; f < frames; ++f) {
    const double t = f / o.rate_hz;
    const double phase = 100.0 * (o.start_phase + t / o.stride_time_s);
    Eigen::VectorXd q = preferred_pose(model).q;
    for (int side = 0; side < 2; ++side) {
      const double p = phase + (side == 0 ? 0.0 : 50.0);
      q[hip_flex[side]] = periodic_curve(kHipFlexion, p) * kDeg;
      q[hip_add[side]] = periodic_curve(kHipAdduction, p) * kDeg;
      q[hip_rot[side]] = periodic_curve(kHipRotation, p) * kDeg;
      q[knee[side]] = periodic_curve(kKneeFlexion, p) * kDeg;
      // Foot flat in mid-stance: there the ankle takes the angle that keeps the sole level in the
      // sagittal plane (foot pitch = -tilt + hip - knee + ankle = 0), blended into the curve.
      const double tilt_now = periodic_curve(kPelvisTilt, phase);
      const double flat = tilt_now - periodic_curve(kHipFlexion, p) + periodic_curve(kKneeFlexion, p);
      const double w = foot_flat_weight(p);
      q[ankle[side]] = ((1 - w) * periodic_curve(kAnkleDorsiflexion, p) + w * flat) * kDeg;
      q[tarsal[side]] = periodic_curve(kTarsal, p) * kDeg;
      // The arm swings against the leg of its own side.
      const double hip = periodic_curve(kHipFlexion, p);
      q[sh_flex[side]] = (5.0 - 0.5 * (hip - 12.0)) * kDeg;
      q[sh_abd[side]] = 6.0 * kDeg;
      q[elbow[side]] = (22.0 + 0.4 * (5.0 - 0.5 * (hip - 12.0))) * kDeg;
    }
    // Left pelvis motion mirrors the right half a cycle later, so the curves below are odd in phase.
    const double rot = periodic_curve(kPelvisRotation, phase);
    const double obl = periodic_curve(kPelvisObliquity, phase);
    const double tilt = periodic_curve(kPelvisTilt, phase);
    q[lumbar_rot] = -0.7 * rot * kDeg;  // the trunk counter-rotates
    q[thoracic_rot] = -0.5 * rot * kDeg;
    q[sacral_flex] = -0.6 * tilt * kDeg;  // and stays upright over the anteriorly tilted pelvis
    q[lumbar_flex] = -0.3 * tilt * kDeg;
    const Mat3 R = (Eigen::AngleAxisd(rot * kDeg, Vec3::UnitZ()) * Eigen::AngleAxisd(-obl * kDeg, Vec3::UnitY()) *
                    Eigen::AngleAxisd(-tilt * kDeg, Vec3::UnitX()))
                       .toRotationMatrix();
    seq.time_s.push_back(t);
    seq.q.push_back(std::move(q));
    seq.root_orientation_W.emplace_back(R);
  }
  return seq;
}

}  // namespace hdm
