#pragma once
// Pose fitting's marker links (paper §2.3): each marker is an infinitely massive kinematic body placed
// at its measured position and tied to its segment at its body-local offset by a soft ball joint
// (fit.marker_cfm). A tethered marker drags its segment; a released one applies nothing.
//
// Two ways to put the same links into ODE's step:
// - kFolded (the default): a link to an infinitely heavy body is an implicit spring whose force the
//   step can eliminate exactly. Its rows' part of the step's system, J^T J h / CFM, goes into its
//   segment's mass and inertia (about the centre of the segment's mass and its markers' together, so
//   that the 6x6 block stays diagonal, as ODE's bodies need), and the rest of the link's force,
//   (ERP e / h - J v) / CFM at the current state, into the loads. The step's system then holds the
//   joints, stops and contacts only (about 100 rows instead of 220 on a 41-marker set), and solves the
//   same equations. The body's own weight and its gyroscopic and centripetal terms about the moved
//   origin are applied here, in the explicit form ODE gives them.
// - kBallJoints: one three-row ball joint per marker, as the paper built it. The reference the folded
//   form is tested against, and `hdm bench`'s baseline.
#include <memory>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm {

class World;

enum class TetherRows { kFolded, kBallJoints };

class MarkerTethers {
 public:
  // One tether per entry of `model_markers` (indices into world.model().markers()), created at the
  // markers' current model positions. The world must outlive the tethers; only one set of tethers
  // may be on a world at a time.
  MarkerTethers(World& world, const std::vector<int>& model_markers, double cfm, double erp, TetherRows rows = TetherRows::kFolded);
  ~MarkerTethers();
  MarkerTethers(const MarkerTethers&) = delete;
  MarkerTethers& operator=(const MarkerTethers&) = delete;

  [[nodiscard]] int size() const;
  // Tether i moves from `from` to `to` (m, world) over the coming step of dt seconds.
  void move(int i, const Vec3& from, const Vec3& to, double dt);
  // Tether i applies nothing until it is moved again.
  void release(int i);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hdm
