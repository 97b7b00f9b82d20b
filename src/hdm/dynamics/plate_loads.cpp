#include "hdm/dynamics/plate_loads.h"

#include <cmath>
#include <limits>

#include "hdm/sim/world.h"

namespace hdm {

NearestFoot nearest_foot(const BodyModel& model, const SegmentPoses& segments, const Vec3& point_W) {
  NearestFoot out;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t g = 0; g < model.contact_groups().size(); ++g)
    for (int s : model.contact_groups()[g].segments) {
      const Vec3 d = segments.p_W[static_cast<std::size_t>(s)] - point_W;
      const double dist = std::hypot(d.x(), d.y());
      if (dist < best) {
        best = dist;
        out.foot = static_cast<int>(g);
        out.segment = s;
      }
    }
  return out;
}

void plate_loads(const BodyModel& model, std::span<const PlateSample> samples, const SegmentPoses& segments, double min_force_n,
                 std::vector<AppliedLoad>& out) {
  out.clear();
  for (const PlateSample& sample : samples) {
    const Vec3& f = sample.force_W;
    const Vec3& c = sample.cop_W;
    if (!f.allFinite() || !c.allFinite() || f.norm() < min_force_n) continue;
    AppliedLoad load;
    const NearestFoot near = nearest_foot(model, segments, c);
    if (near.foot < 0) continue;
    load.foot = near.foot;
    load.segment = near.segment;
    load.force_W = f;
    load.cop_W = c;
    load.free_moment_nm = std::isfinite(sample.free_moment_nm) ? sample.free_moment_nm : 0.0;
    out.push_back(load);
  }
}

void plate_samples(const std::vector<ForcePlate>& plates, int k, std::vector<PlateSample>& out) {
  out.clear();
  for (const ForcePlate& p : plates) out.push_back(plate_sample(p, k));
}

void apply_loads(World& w, const std::vector<AppliedLoad>& loads) {
  for (const AppliedLoad& l : loads) {
    w.add_force_at(l.segment, l.force_W, l.cop_W);
    w.add_torque(l.segment, Vec3(0.0, 0.0, l.free_moment_nm));
  }
}

}  // namespace hdm
