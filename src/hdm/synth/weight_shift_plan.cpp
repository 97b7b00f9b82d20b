#include "hdm/synth/weight_shift_plan.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/rotation.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

void check_range(const char* name, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) fail("weight shift: {} must be within [{}, {}], got {}", name, lo, hi, v);
}

int dof(const BodyModel& model, const char* name) {
  const auto d = model.find_dof(name);
  if (!d) fail("weight shift: model '{}' has no DOF {} (the plan needs the default model's DOF names)", model.name(), name);
  return *d;
}

}  // namespace

WeightShiftPlan weight_shift_plan(const BodyModel& model, const WeightShiftOptions& o) {
  check_range("the duration (s)", o.seconds, 2.0, 60.0);
  check_range("the quiet standing (s)", o.quiet_s, 0.0, 10.0);
  if (2.0 * o.quiet_s >= o.seconds) fail("weight shift: the quiet standing ({} s before and after) leaves no time to shift in {} s", o.quiet_s, o.seconds);
  check_range("the hip angle (deg)", o.hip_angle_deg, 0.0, 20.0);
  check_range("the rate (Hz)", o.rate_hz, 60.0, 2000.0);
  if (model.contact_groups().size() != 2) fail("weight shift: model '{}' has {} contact groups; the plan needs two feet", model.name(), model.contact_groups().size());
  const int hip_r = dof(model, "hip_adduction_r"), hip_l = dof(model, "hip_adduction_l");
  const int ankle_r = dof(model, "ankle_inversion_r"), ankle_l = dof(model, "ankle_inversion_l");

  WeightShiftPlan r;
  r.options = o;
  r.mass_kg = model.total_mass_kg();
  r.weight_n = r.mass_kg * o.gravity_m_s2;
  for (const ContactGroup& g : model.contact_groups()) r.foot_names.push_back(g.name);
  const Pose reference = reference_pose(model);
  SegmentPoses sp;
  forward_kinematics(model, reference, sp);
  const Vec3 right_foot = sole_centre_W(model, sp, 0);

  // The ankles turn the feet back flat: the sign of inversion that undoes a hip's adduction, found on
  // the model (its axes need not be exactly parallel, so the feet's tilt is measured below).
  auto heel_tilt = [&](double hip, double ankle) {
    Pose p = reference;
    p.q[hip_r] = hip;
    p.q[ankle_r] = ankle;
    SegmentPoses s;
    forward_kinematics(model, p, s);
    const int seg = model.contact_groups()[0].segments.front();
    return log_so3(s.R_W[static_cast<std::size_t>(seg)] * sp.R_W[static_cast<std::size_t>(seg)].transpose()).norm();
  };
  const double ankle_sign = heel_tilt(0.1, 0.1) < heel_tilt(0.1, -0.1) ? 1.0 : -1.0;

  const double theta_max = o.hip_angle_deg * std::numbers::pi / 180.0;
  const int frames = static_cast<int>(std::lround(o.seconds * o.rate_hz));
  r.track.rate_hz = o.rate_hz;
  std::vector<SegmentPoses> placed(static_cast<std::size_t>(frames));
  for (int k = 0; k < frames; ++k) {
    const double t = k / o.rate_hz;
    const double s = std::clamp((t - o.quiet_s) / (o.seconds - 2.0 * o.quiet_s), 0.0, 1.0);
    const double theta = theta_max * std::sin(2.0 * std::numbers::pi * s) * std::pow(std::sin(std::numbers::pi * s), 2);
    Pose p = reference;
    // Right hip adducting and left abducting by theta moves the pelvis towards the right foot (+x).
    p.q[hip_r] = theta;
    p.q[hip_l] = -theta;
    p.q[ankle_r] = ankle_sign * theta;
    p.q[ankle_l] = -ankle_sign * theta;
    SegmentPoses& seg = placed[static_cast<std::size_t>(k)];
    forward_kinematics(model, p, seg);
    // The right foot stays where it stands.
    const Vec3 move = right_foot - sole_centre_W(model, seg, 0);
    p.root_position_W += move;
    forward_kinematics(model, p, seg);
    r.track.poses.push_back(p);
    r.com_W.push_back(center_of_mass_W(model, seg));
  }
  // The feet's sole points against where they stand (the left foot rides on the parallelogram).
  auto soles = [&](const SegmentPoses& seg, std::vector<Vec3>& out) {
    out.clear();
    for (const ContactGroup& g : model.contact_groups())
      for (int k : g.segments)
        sole_points(model.segments()[static_cast<std::size_t>(k)].shape, seg.p_W[static_cast<std::size_t>(k)], seg.R_W[static_cast<std::size_t>(k)], out);
  };
  std::vector<Vec3> sole0, sole;
  soles(placed.front(), sole0);
  for (const SegmentPoses& seg : placed) {
    soles(seg, sole);
    for (std::size_t i = 0; i < sole.size() && i < sole0.size(); ++i) r.max_foot_slip_m = std::max(r.max_foot_slip_m, (sole[i] - sole0[i]).norm());
  }

  // The known loads.
  const Vec3 g(0.0, 0.0, -o.gravity_m_s2);
  r.ground.assign(2, unloaded_plate(frames, o.rate_hz));
  const double dt = 1.0 / o.rate_hz;
  for (int k = 0; k < frames; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const std::size_t a = k > 0 ? i - 1 : i, b = k + 1 < frames ? i + 1 : i;
    const Vec3 acc = (a == i || b == i) ? Vec3::Zero() : Vec3((r.com_W[b] - 2.0 * r.com_W[i] + r.com_W[a]) / (dt * dt));
    const Vec3 F = r.mass_kg * (acc - g);
    const Vec3& c = r.com_W[i];
    // The centre of pressure on the floor (z = 0) where F's moment about c vanishes.
    const Vec3 cop(c.x() - c.z() * F.x() / F.z(), c.y() - c.z() * F.y() / F.z(), 0.0);
    const Vec3 fr = sole_centre_W(model, placed[i], 0), fl = sole_centre_W(model, placed[i], 1);
    const double share_l = std::clamp((cop.x() - fr.x()) / (fl.x() - fr.x()), 0.0, 1.0);
    r.min_foot_share = std::min({r.min_foot_share, share_l, 1.0 - share_l});
    r.max_com_shift_m = std::max(r.max_com_shift_m, std::abs(c.x() - r.com_W.front().x()));
    for (int foot = 0; foot < 2; ++foot) {
      const double share = foot == 0 ? 1.0 - share_l : share_l;
      PlateSample sample;
      sample.force_W = share * F;
      sample.cop_W = Vec3(foot == 0 ? fr.x() : fl.x(), cop.y(), 0.0);
      if (share <= 0.0) sample.cop_W = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
      set_plate_sample(r.ground[static_cast<std::size_t>(foot)], k, sample);
      if (sample.cop_W.allFinite()) r.ground[static_cast<std::size_t>(foot)].moment_W[i] = sample.cop_W.cross(sample.force_W);
    }
  }
  // How far the angular momentum's rate would move the centre of pressure: |dH/dt|_horizontal / F_z.
  const std::vector<Vec3> h = angular_momentum_W(model, placed, dt);
  for (int k = 2; k + 2 < frames; ++k) {
    const auto i = static_cast<std::size_t>(k);
    const Vec3 h_dot = (h[i + 1] - h[i - 1]) / (2.0 * dt);
    const double fz = r.ground[0].force_W[i].z() + r.ground[1].force_W[i].z();
    r.max_cop_offset_m = std::max(r.max_cop_offset_m, std::hypot(h_dot.x(), h_dot.y()) / fz);
  }
  return r;
}

}  // namespace hdm
