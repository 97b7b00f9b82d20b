#include "hdm/synth/rom_plan.h"

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "hdm/core/error.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Move {
  std::vector<std::pair<std::string, double>> dofs;  // DOF and amplitude (deg)
  bool two_sided = false;                            // swing to +amplitude and -amplitude
  std::vector<std::pair<std::string, double>> hold;  // held at this angle (deg) during the move
};

// The movements, right side (left mirrored by name). Holds keep a limb out of the way: a leg is
// lifted before its ankle moves, an elbow is bent before the forearm rotates.
std::vector<Move> moves_for(const char* side) {
  auto n = [side](const char* base) { return std::string(base) + side; };
  return {
      {{{(n("shoulder_flexion")), 100}, {(n("elbow_flexion")), 20}}, false, {}},
      {{{(n("shoulder_abduction")), 90}}, false, {}},
      {{{(n("shoulder_rotation")), 45}}, true, {{(n("elbow_flexion")), 90}}},
      {{{(n("elbow_flexion")), 125}}, false, {}},
      {{{(n("elbow_pronation")), 60}}, true, {{(n("elbow_flexion")), 90}}},
      {{{(n("wrist_flexion")), 55}}, true, {{(n("elbow_flexion")), 60}}},
      {{{(n("wrist_deviation")), 25}}, true, {{(n("elbow_flexion")), 60}}},
      {{{(n("clavicle_elevation")), 25}, {(n("clavicle_protraction")), 20}}, false, {}},
      {{{(n("hip_flexion")), 60}, {(n("knee_flexion")), 75}}, false, {}},
      {{{(n("hip_adduction")), -30}}, false, {}},
      {{{(n("hip_rotation")), 30}}, true, {{(n("hip_flexion")), 40}, {(n("knee_flexion")), 60}}},
      {{{(n("knee_rotation")), 20}}, true, {{(n("hip_flexion")), 40}, {(n("knee_flexion")), 80}}},
      {{{(n("ankle_dorsiflexion")), 25}}, true, {{(n("hip_flexion")), 40}, {(n("knee_flexion")), 60}}},
      {{{(n("ankle_inversion")), 20}}, true, {{(n("hip_flexion")), 40}, {(n("knee_flexion")), 60}}},
      {{{(n("tarsal_dorsiflexion")), 10}}, true, {{(n("hip_flexion")), 40}, {(n("knee_flexion")), 60}}},
  };
}

std::vector<Move> all_moves() {
  std::vector<Move> m{
      {{{"cervical_flexion", 35}}, true, {}},
      {{{"cervical_rotation", 40}}, true, {}},
      {{{"cervical_bending", 25}}, true, {}},
      // Each spine joint alone, so that calibration can tell their centres apart.
      {{{"thoracic_flexion", 20}}, true, {}},
      {{{"thoracic_rotation", 25}}, true, {}},
      {{{"thoracic_bending", 15}}, true, {}},
      {{{"lumbar_flexion", 30}}, true, {}},
      {{{"lumbar_rotation", 25}}, true, {}},
      {{{"lumbar_bending", 20}}, true, {}},
      {{{"sacral_flexion", 25}}, true, {}},
      {{{"sacral_rotation", 25}}, true, {}},
      {{{"sacral_bending", 20}}, true, {}},
  };
  for (const char* side : {"_r", "_l"})
    for (auto& mv : moves_for(side)) m.push_back(mv);
  return m;
}

}  // namespace

JointAngleSequence rom_plan(const BodyModel& model, const RomOptions& o) {
  if (!(o.move_time_s >= 0.3 && o.move_time_s <= 10.0)) fail("range-of-motion plan: move time must be 0.3..10 s, got {}", o.move_time_s);
  if (!(o.rate_hz >= 10.0 && o.rate_hz <= 2000.0)) fail("range-of-motion plan: rate must be 10..2000 Hz, got {}", o.rate_hz);
  const std::vector<Move> moves = all_moves();
  auto dof = [&](const std::string& name) {
    auto i = model.find_dof(name);
    if (!i) fail("range-of-motion plan: model '{}' has no DOF '{}'; the built-in plan needs the default model's DOF names", model.name(), name);
    return *i;
  };
  const int per_move = static_cast<int>(std::lround(o.move_time_s * o.rate_hz));
  const int settle = static_cast<int>(std::lround(0.3 * o.rate_hz));  // a quiet stand before and after
  JointAngleSequence seq;
  seq.rate_hz = o.rate_hz;
  const Eigen::VectorXd rest = preferred_pose(model).q;
  auto push = [&](const Eigen::VectorXd& q) {
    seq.time_s.push_back(static_cast<double>(seq.q.size()) / o.rate_hz);
    seq.q.push_back(q);
    seq.root_orientation_W.push_back(Quat::Identity());
  };
  for (int i = 0; i < settle; ++i) push(rest);
  for (const Move& mv : moves) {
    for (int i = 0; i < per_move; ++i) {
      const double u = static_cast<double>(i) / per_move;  // 0..1
      Eigen::VectorXd q = rest;
      // Holds ramp in over the first fifth and out over the last fifth of the move.
      const double ramp = std::min({1.0, 5.0 * u, 5.0 * (1.0 - u)});
      const double hold_w = 0.5 - 0.5 * std::cos(std::numbers::pi * ramp);
      for (const auto& [name, deg] : mv.hold) q[dof(name)] = rest[dof(name)] + hold_w * deg * kDeg;
      const double inner = std::clamp((u - 0.2) / 0.6, 0.0, 1.0);  // the move itself, inside the hold
      const double shape = mv.hold.empty() ? (mv.two_sided ? std::sin(2 * std::numbers::pi * u) : std::pow(std::sin(std::numbers::pi * u), 2))
                                           : (mv.two_sided ? std::sin(2 * std::numbers::pi * inner) : std::pow(std::sin(std::numbers::pi * inner), 2));
      for (const auto& [name, deg] : mv.dofs) {
        const int d = dof(name);
        const Dof& info = model.dofs()[static_cast<std::size_t>(d)];
        q[d] = std::clamp(q[d] + shape * deg * kDeg, info.lo_rad, info.hi_rad);
      }
      push(q);
    }
  }
  for (int i = 0; i < settle; ++i) push(rest);
  return seq;
}

}  // namespace hdm
