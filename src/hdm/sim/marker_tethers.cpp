#include "hdm/sim/marker_tethers.h"

#include "hdm/core/error.h"
#include "hdm/model/kinematics.h"
#include "hdm/sim/ode_world_internal.h"
#include "hdm/sim/world.h"

namespace hdm {

using detail::rotation_of;
using detail::vec_of;

namespace {

// [v]x^T [v]x = |v|^2 I - v v^T: a point's part of an inertia about the origin, per unit mass.
Mat3 point_inertia(const Vec3& v) {
  return v.squaredNorm() * Mat3::Identity() - v * v.transpose();
}

}  // namespace

struct MarkerTethers::Impl {
  TetherRows rows = TetherRows::kFolded;
  detail::OdeWorld* ode = nullptr;
  double cfm = 0.0, erp = 0.0;
  // kBallJoints: the kinematic marker bodies and their links.
  std::vector<dBodyID> bodies;
  std::vector<dJointID> joints;
  // kFolded: per tether, its segment, offset and where it is this step; per segment, its tethers.
  struct Tether {
    std::size_t segment = 0;
    Vec3 offset_S = Vec3::Zero();
    Vec3 target_W = Vec3::Zero(), velocity_W = Vec3::Zero();
    bool tied = false;
  };
  struct Carrier {
    std::size_t segment = 0;
    std::vector<std::size_t> tethers;
    double mass_kg = 0.0;
    Mat3 inertia_S = Mat3::Zero();     // about the centre of mass, segment frame
    Mat3 inertia_O_S = Mat3::Zero();   // the segment's own, about the body's origin
    bool changed = true;               // a tether was tied or released since its mass was set
  };
  std::vector<Tether> tethers;
  std::vector<Carrier> carriers;
  std::vector<int> carrier_of;  // per segment, its index in carriers or -1
  double mass_dt = 0.0;         // the step the folded masses are for
  Vec3 gravity = Vec3::Zero();

  void fold(Carrier& c, double dt);
  void before_step(double dt);
};

MarkerTethers::MarkerTethers(World& world, const std::vector<int>& model_markers, double cfm, double erp, TetherRows rows)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const BodyModel& model = world.model();
  detail::OdeWorld& ode = world.ode();
  m.rows = rows;
  m.ode = &ode;
  m.cfm = cfm;
  m.erp = erp;
  for (int mi : model_markers)
    if (mi < 0 || mi >= static_cast<int>(model.markers().size())) fail("marker tethers: no model marker {}", mi);
  if (rows == TetherRows::kFolded) {
    if (ode.before_step) fail("marker tethers: this world already carries a set of folded tethers");
    if (!(cfm > 0.0)) fail("marker tethers: folding the links needs a soft link (CFM > 0), got {}", cfm);
    m.carrier_of.assign(model.segments().size(), -1);
    for (int mi : model_markers) {
      const Marker& mk = model.markers()[static_cast<std::size_t>(mi)];
      const auto s = static_cast<std::size_t>(mk.segment);
      if (m.carrier_of[s] < 0) {
        m.carrier_of[s] = static_cast<int>(m.carriers.size());
        Impl::Carrier c;
        c.segment = s;
        c.mass_kg = model.segments()[s].mass.mass_kg;
        c.inertia_S = model.segments()[s].mass.inertia_kg_m2;
        m.carriers.push_back(c);
      }
      m.carriers[static_cast<std::size_t>(m.carrier_of[s])].tethers.push_back(m.tethers.size());
      m.tethers.push_back(Impl::Tether{s, mk.offset_S, Vec3::Zero(), Vec3::Zero(), false});
    }
    // These bodies take their weight and their velocity terms from the tethers, about their moved
    // origins; ODE's own would use the folded mass.
    for (const Impl::Carrier& c : m.carriers) {
      dBodySetGravityMode(ode.bodies[c.segment], 0);
      dBodySetGyroscopicMode(ode.bodies[c.segment], 0);
    }
    dVector3 g;
    dWorldGetGravity(ode.world, g);
    m.gravity = vec_of(g);
    ode.before_step = [&m](double dt) { m.before_step(dt); };
    return;
  }
  const SegmentPoses sp = world.segment_poses();
  m.bodies.resize(model_markers.size());
  m.joints.resize(model_markers.size());
  for (std::size_t i = 0; i < model_markers.size(); ++i) {
    const Marker& mk = model.markers()[static_cast<std::size_t>(model_markers[i])];
    const auto s = static_cast<std::size_t>(mk.segment);
    const Vec3 p = sp.p_W[s] + sp.R_W[s] * mk.offset_S;
    dBodyID b = dBodyCreate(ode.world);
    dMass mass;
    dMassSetSphereTotal(&mass, 1.0, 0.01);
    dBodySetMass(b, &mass);
    dBodySetKinematic(b);  // after the mass (brief §3)
    dBodySetPosition(b, p.x(), p.y(), p.z());
    dJointID j = dJointCreateBall(ode.world, nullptr);
    dJointAttach(j, b, ode.bodies[s]);
    dJointSetBallAnchor(j, p.x(), p.y(), p.z());  // marker origin on the marker body, offset on the segment
    dJointSetBallParam(j, dParamCFM, cfm);
    dJointSetBallParam(j, dParamERP, erp);
    m.bodies[i] = b;
    m.joints[i] = j;
  }
}

MarkerTethers::~MarkerTethers() {
  Impl& m = *impl_;
  for (dJointID j : m.joints) dJointDestroy(j);
  for (dBodyID b : m.bodies) dBodyDestroy(b);
  if (m.rows != TetherRows::kFolded) return;
  // The bodies as the world made them: origin at the centre of mass, their own mass, ODE's weight.
  m.ode->before_step = nullptr;
  for (const Impl::Carrier& c : m.carriers) {
    dBodyID b = m.ode->bodies[c.segment];
    detail::move_body_origin(*m.ode, c.segment, Vec3::Zero());
    detail::set_body_mass(b, c.mass_kg, c.inertia_S);
    dBodySetGravityMode(b, 1);
    dBodySetGyroscopicMode(b, 1);
  }
}

int MarkerTethers::size() const {
  return static_cast<int>(impl_->rows == TetherRows::kFolded ? impl_->tethers.size() : impl_->bodies.size());
}

void MarkerTethers::move(int i, const Vec3& from, const Vec3& to, double dt) {
  Impl& m = *impl_;
  const auto k = static_cast<std::size_t>(i);
  const Vec3 v = (to - from) / dt;
  if (m.rows == TetherRows::kFolded) {
    Impl::Tether& t = m.tethers.at(k);
    t.target_W = from;
    t.velocity_W = v;
    if (!t.tied) m.carriers[static_cast<std::size_t>(m.carrier_of[t.segment])].changed = true;
    t.tied = true;
    return;
  }
  dBodySetPosition(m.bodies[k], from.x(), from.y(), from.z());
  dBodySetLinearVel(m.bodies[k], v.x(), v.y(), v.z());
  if (!dJointIsEnabled(m.joints[k])) dJointEnable(m.joints[k]);
}

void MarkerTethers::release(int i) {
  Impl& m = *impl_;
  const auto k = static_cast<std::size_t>(i);
  if (m.rows == TetherRows::kFolded) {
    Impl::Tether& t = m.tethers.at(k);
    if (t.tied) m.carriers[static_cast<std::size_t>(m.carrier_of[t.segment])].changed = true;
    t.tied = false;
    return;
  }
  if (dJointIsEnabled(m.joints[k])) dJointDisable(m.joints[k]);
  dBodySetLinearVel(m.bodies[k], 0, 0, 0);
}

// A tied link of weight w = h / CFM (kg) at offset r adds w [I, -[r]x; [r]x, [r]x^T [r]x] to its
// body's 6x6 mass about the body's origin. About the centre of the segment's mass and its links'
// together, the off-diagonal blocks of the segment and its links cancel, so the sum is a mass and an
// inertia as ODE keeps them.
void MarkerTethers::Impl::fold(Carrier& c, double dt) {
  const double w = dt / cfm;
  double mass = c.mass_kg;
  Vec3 moment = Vec3::Zero();  // the segment's centre of mass is its frame's origin
  for (std::size_t t : c.tethers)
    if (tethers[t].tied) {
      mass += w;
      moment += w * tethers[t].offset_S;
    }
  const Vec3 origin_S = moment / mass;
  c.inertia_O_S = c.inertia_S + c.mass_kg * point_inertia(origin_S);
  Mat3 I = c.inertia_O_S;
  for (std::size_t t : c.tethers)
    if (tethers[t].tied) I += w * point_inertia(tethers[t].offset_S - origin_S);
  detail::set_body_mass(ode->bodies[c.segment], mass, I);
  detail::move_body_origin(*ode, c.segment, origin_S);
  c.changed = false;
}

void MarkerTethers::Impl::before_step(double dt) {
  const bool new_dt = dt != mass_dt;
  mass_dt = dt;
  for (Carrier& c : carriers) {
    if (c.changed || new_dt) fold(c, dt);
    dBodyID b = ode->bodies[c.segment];
    const Mat3 R = rotation_of(b);
    const Vec3 p = vec_of(dBodyGetPosition(b));
    const Vec3 v = vec_of(dBodyGetLinearVel(b));
    const Vec3 omega = vec_of(dBodyGetAngularVel(b));
    const Vec3 r = -(R * ode->origin_S[c.segment]);  // origin to the centre of mass
    // The segment's weight at its centre of mass; the centripetal force of that centre about the
    // origin and the gyroscopic torque about it (ODE's explicit form).
    const Vec3 weight = c.mass_kg * gravity;
    const Vec3 com = p + r;
    dBodyAddForceAtPos(b, weight.x(), weight.y(), weight.z(), com.x(), com.y(), com.z());
    const Vec3 centripetal = -c.mass_kg * omega.cross(omega.cross(r));
    dBodyAddForce(b, centripetal.x(), centripetal.y(), centripetal.z());
    const Vec3 gyro = -omega.cross(R * (c.inertia_O_S * (R.transpose() * omega)));
    dBodyAddTorque(b, gyro.x(), gyro.y(), gyro.z());
    // Each tied link's force at the current state: (ERP e / h - relative velocity) / CFM.
    for (std::size_t k : c.tethers) {
      const Tether& t = tethers[k];
      if (!t.tied) continue;
      const Vec3 d = R * (t.offset_S - ode->origin_S[c.segment]);
      const Vec3 x = p + d;
      const Vec3 xdot = v + omega.cross(d);
      const Vec3 f = (erp * (t.target_W - x) / dt - (xdot - t.velocity_W)) / cfm;
      dBodyAddForceAtPos(b, f.x(), f.y(), f.z(), x.x(), x.y(), x.z());
    }
  }
}

}  // namespace hdm
