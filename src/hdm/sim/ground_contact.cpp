#include "hdm/sim/ground_contact.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "hdm/model/body_model.h"
#include "hdm/sim/ode_world_internal.h"
#include "hdm/sim/params.h"
#include "hdm/sim/world.h"

namespace hdm {

using detail::vec_of;

struct GroundContact::Impl {
  Impl(detail::OdeWorld& o, const BodyModel& m, const Params& p, SimMode s) : ode(o), model(m), params(p), mode(s) {}

  detail::OdeWorld& ode;
  const BodyModel& model;
  const Params& params;
  SimMode mode;
  bool enabled = true;
  dGeomID ground = nullptr;
  std::vector<dGeomID> geoms;  // per segment, null for segments without contact
  dJointGroupID joints = nullptr;
  double ground_offset = 0.0;
  std::vector<std::pair<int, dContactGeom>> scratch, chosen_scratch;
  std::vector<char> used;
  std::vector<ContactPoint> points;
  std::vector<dJointID> ids;
  std::vector<dJointFeedback> feedback;
  std::vector<Vec3> geom_origin_S;  // the body origins the geoms were last placed for (OdeWorld::origin_S)
};

GroundContact::GroundContact(detail::OdeWorld& ode, const BodyModel& model, const Params& params, SimMode mode)
    : impl_(std::make_unique<Impl>(ode, model, params, mode)) {
  Impl& m = *impl_;
  const auto& segs = model.segments();
  m.geoms.assign(segs.size(), nullptr);
  m.geom_origin_S.assign(segs.size(), Vec3::Zero());
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    if (s.contact_group < 0) continue;
    dGeomID geom = nullptr;
    switch (s.shape.type) {
      case ShapeType::kSphere:
        geom = dCreateSphere(nullptr, s.shape.radius_m);
        break;
      case ShapeType::kBox:
        geom = dCreateBox(nullptr, s.shape.size_m.x(), s.shape.size_m.y(), s.shape.size_m.z());
        break;
      case ShapeType::kCapsule:
        geom = dCreateCapsule(nullptr, s.shape.radius_m, s.shape.length_m);
        break;
    }
    dGeomSetBody(geom, ode.bodies[i]);
    if (s.shape.type == ShapeType::kCapsule && s.shape.axis != 2) {
      dMatrix3 R;
      if (s.shape.axis == 0)
        dRFromAxisAndAngle(R, 0, 1, 0, M_PI / 2);  // capsule z -> segment x
      else
        dRFromAxisAndAngle(R, 1, 0, 0, -M_PI / 2);  // capsule z -> segment y
      dGeomSetOffsetRotation(geom, R);
    }
    m.geoms[i] = geom;
  }
  m.ground = dCreatePlane(nullptr, 0, 0, 1, 0);
  m.joints = dJointGroupCreate(0);
  const std::size_t max_contacts = model.contact_groups().size() * static_cast<std::size_t>(params.contact.max_points_per_foot);
  m.feedback.resize(max_contacts);
  m.points.reserve(max_contacts);
  m.ids.reserve(max_contacts);
  // The scratch of a step's collision, at its largest (8 points per segment), so that a step never allocates.
  std::size_t candidates = 0;
  for (const ContactGroup& g : model.contact_groups()) candidates = std::max(candidates, 8 * g.segments.size());
  m.scratch.reserve(candidates);
  m.chosen_scratch.reserve(candidates);
  m.used.reserve(candidates);
}

GroundContact::~GroundContact() {
  Impl& m = *impl_;
  if (m.joints) dJointGroupDestroy(m.joints);
  for (dGeomID g : m.geoms)
    if (g) dGeomDestroy(g);
  if (m.ground) dGeomDestroy(m.ground);
}

void GroundContact::set_enabled(bool enabled) {
  impl_->enabled = enabled;
}
bool GroundContact::enabled() const {
  return impl_->enabled;
}
const std::vector<ContactPoint>& GroundContact::points() const {
  return impl_->points;
}

Vec3 GroundContact::total_force_W() const {
  Vec3 f = Vec3::Zero();
  for (const auto& c : impl_->points) f += c.force_W;
  return f;
}

void GroundContact::before_step(double dt) {
  Impl& m = *impl_;
  const BodyModel& model = m.model;
  const Params& params = m.params;
  const SimMode mode = m.mode;
  auto [points, ids, used, feedback] = std::tie(m.points, m.ids, m.used, m.feedback);
  dJointGroupEmpty(m.joints);
  points.clear();
  ids.clear();
  // A segment's shape stays centred on its frame when its body's origin moves (marker tethers).
  for (std::size_t i = 0; i < m.geoms.size(); ++i) {
    if (!m.geoms[i] || m.geom_origin_S[i] == m.ode.origin_S[i]) continue;
    const Vec3 o = -m.ode.origin_S[i];
    dGeomSetOffsetPosition(m.geoms[i], o.x(), o.y(), o.z());
    m.geom_origin_S[i] = m.ode.origin_S[i];
  }
  if (!m.enabled) return;
  const int max_points = params.contact.max_points_per_foot;
  // In dynamics the floor is probed a margin higher: a point within the margin gets a contact of
  // depth 0 (ODE clamps negative depth), which only stops it from moving further down.
  const double margin = mode == SimMode::kDynamics ? params.contact.margin_m : 0.0;
  if (margin != m.ground_offset) {
    dGeomPlaneSetParams(m.ground, 0, 0, 1, margin);
    m.ground_offset = margin;
  }
  std::vector<std::pair<int, dContactGeom>>& found = m.scratch;
  std::vector<std::pair<int, dContactGeom>>& chosen = m.chosen_scratch;
  for (std::size_t g = 0; g < model.contact_groups().size(); ++g) {
    found.clear();
    for (int s : model.contact_groups()[g].segments) {
      dContactGeom cg[8];
      const int n = dCollide(m.geoms[static_cast<std::size_t>(s)], m.ground, 8, cg, sizeof(dContactGeom));
      for (int k = 0; k < n; ++k) {
        cg[k].depth -= margin;
        found.emplace_back(s, cg[k]);
      }
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.second.depth > b.second.depth; });
    // Keep the points that span the largest support: the deepest, the farthest from it, then the one
    // making the largest triangle with those two, then (beyond 3) the farthest from all chosen.
    chosen.clear();
    auto xy = [](const dContactGeom& c) { return Eigen::Vector2d(c.pos[0], c.pos[1]); };
    used.assign(found.size(), 0);
    while (static_cast<int>(chosen.size()) < max_points && chosen.size() < found.size()) {
      std::size_t best = 0;
      double best_score = -1.0;
      for (std::size_t i = 0; i < found.size(); ++i) {
        if (used[i]) continue;
        double score = 0.0;
        const Eigen::Vector2d p = xy(found[i].second);
        if (chosen.empty()) {
          score = found.size() - i;  // the deepest (sorted)
        } else if (chosen.size() == 1) {
          score = (p - xy(chosen[0].second)).norm();
        } else if (chosen.size() == 2) {
          const Eigen::Vector2d a = xy(chosen[0].second), b = xy(chosen[1].second);
          const Eigen::Vector2d u = b - a, v = p - a;
          score = std::abs(u.x() * v.y() - u.y() * v.x());
          if (score < 1e-9) score = 1e-9 * (p - a).norm();  // collinear: prefer the farther
        } else {
          score = std::numeric_limits<double>::infinity();
          for (const auto& c : chosen) score = std::min(score, (p - xy(c.second)).norm());
        }
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
      used[best] = 1;
      chosen.push_back(found[best]);
    }
    for (const auto& [s, cg] : chosen) {
      dContact c{};
      c.surface.mode = dContactSoftCFM | dContactSoftERP | dContactApprox1;
      c.surface.mu = mode == SimMode::kFit ? params.fit.contact_friction : params.contact.friction;
      c.surface.soft_cfm = params.contact.cfm;
      c.surface.soft_erp = params.contact.erp;
      if (mode == SimMode::kDynamics && params.contact.stiffness_n_per_m > 0.0) {
        // A spring-damper per point whose stiffness grows with the depth (a heel pad stiffens as it
        // is loaded): kp = k0 + k1 depth, kd = damping; implicit in the step (ERP/CFM of kp and kd).
        const double depth = std::max(0.0, cg.depth);
        const double kp = params.contact.stiffness_n_per_m + params.contact.stiffening_n_per_m2 * depth;
        const double kd = params.contact.damping_n_s_per_m;
        c.surface.soft_cfm = 1.0 / (dt * kp + kd);
        c.surface.soft_erp = dt * kp / (dt * kp + kd);
      }
      if (params.contact.slip_m_s_per_n > 0.0) {
        c.surface.mode |= dContactSlip1 | dContactSlip2;
        c.surface.slip1 = c.surface.slip2 = params.contact.slip_m_s_per_n;
      }
      if (mode == SimMode::kDynamics && (params.contact.rolling_friction_m > 0.0 || params.contact.spinning_friction_m > 0.0)) {
        // A foot touches over an area, not at a point: up to rho x normal force of torque about the
        // tangent axes (the pressure moving within rho of the point) and rhoN x normal force about the
        // normal (the free moment an area can hold).
        // (dContactAxisDep: without it ODE uses rho for all three axes; mu2 then must be given too.)
        c.surface.mode |= dContactRolling | dContactAxisDep;
        c.surface.mu2 = c.surface.mu;
        c.surface.rho = c.surface.rho2 = params.contact.rolling_friction_m;
        c.surface.rhoN = params.contact.spinning_friction_m;
      }
      c.geom = cg;
      dJointID id = dJointCreateContact(m.ode.world, m.joints, &c);
      dJointAttach(id, m.ode.bodies[static_cast<std::size_t>(s)], nullptr);
      dJointSetFeedback(id, &feedback[ids.size()]);
      ids.push_back(id);
      ContactPoint cp;
      cp.segment = s;
      cp.group = static_cast<int>(g);
      cp.position_W = vec_of(cg.pos);
      cp.normal_W = vec_of(cg.normal);
      cp.depth_m = cg.depth;
      points.push_back(cp);
    }
  }
}

void GroundContact::after_step() {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    m.points[i].force_W = vec_of(m.feedback[i].f1);
    m.points[i].torque_W = vec_of(m.feedback[i].t1);
  }
}

}  // namespace hdm
