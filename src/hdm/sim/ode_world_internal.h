#pragma once
// The ODE objects behind a World, shared by the sim/ sources that build on it (residual, ground
// contact, marker tethers). Private to sim/: no header outside sim/ includes ODE (not installed).
#include <ode/ode.h>

#include <functional>
#include <vector>

#include "hdm/core/rotation.h"

namespace hdm::detail {

struct OdeWorld {
  dWorldID world = nullptr;
  dThreadingImplementationID threading = nullptr;
  std::vector<dBodyID> bodies;  // one per segment, BodyModel::segments() order
  // Where each body's origin sits in its segment's frame. Zero (the segment's centre of mass) but
  // where the marker tethers fold their links into the bodies (marker_tethers.h): there a body's
  // origin is the centre of its mass and its markers' implicit mass together. Every World reading
  // and placement of a segment goes through it; contact geoms follow it.
  std::vector<Vec3> origin_S;
  // Called at the start of every World::step, after the motors are set and before the residual and
  // the contacts: the folded marker tethers apply their loads there.
  std::function<void(double)> before_step;
};

// Moves segment i's body origin to origin_S (its segment's frame) without moving the segment or
// pulling its joints apart: the segment's pose and velocity stay, and every structural joint on the
// body keeps the anchors it had, separation included. Defined in world.cpp.
void move_body_origin(OdeWorld& ode, std::size_t i, const Vec3& origin_S);

// ODE's parameter id of `base` (dParamVel, dParamFMax, ...) for the motor axis `axis` (0-2).
inline int param_id(int base, int axis) {
  return base + dParamGroup * axis;
}

inline Vec3 vec_of(const dReal* v) {
  return {v[0], v[1], v[2]};
}

inline Quat quat_of(dBodyID b) {
  const dReal* q = dBodyGetQuaternion(b);
  return {q[0], q[1], q[2], q[3]};
}

inline Mat3 rotation_of(dBodyID b) {
  return quat_of(b).normalized().toRotationMatrix();
}

// A body's mass and its inertia about its origin (body frame).
inline void set_body_mass(dBodyID b, double mass_kg, const Mat3& I) {
  dMass m;
  dMassSetParameters(&m, mass_kg, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
  dBodySetMass(b, &m);
}

}  // namespace hdm::detail
