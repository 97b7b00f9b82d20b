#include "hdm/fit/pose_fitter.h"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <ode/ode.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "hdm/core/error.h"
#include "hdm/core/geometry.h"
#include "hdm/fit/marker_selection.h"
#include "hdm/sim/world.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// The kinematic marker bodies and their links to the segments, living in a World's ODE world.
class MarkerLinks {
 public:
  MarkerLinks(World& world, const BodyModel& model, const std::vector<int>& model_markers, double cfm, double erp)
      : world_(world), model_(model), markers_(model_markers) {
    const SegmentPoses sp = world.segment_poses();
    bodies_.resize(markers_.size());
    joints_.resize(markers_.size());
    for (std::size_t i = 0; i < markers_.size(); ++i) {
      const Marker& mk = model.markers()[static_cast<std::size_t>(markers_[i])];
      const auto s = static_cast<std::size_t>(mk.segment);
      const Vec3 p = sp.p_W[s] + sp.R_W[s] * mk.offset_S;
      dBodyID b = dBodyCreate(world.ode_world());
      dMass m;
      dMassSetSphereTotal(&m, 1.0, 0.01);
      dBodySetMass(b, &m);
      dBodySetKinematic(b);  // after the mass (brief §3)
      dBodySetPosition(b, p.x(), p.y(), p.z());
      dJointID j = dJointCreateBall(world.ode_world(), nullptr);
      dJointAttach(j, b, world.body(mk.segment));
      dJointSetBallAnchor(j, p.x(), p.y(), p.z());  // marker origin on the marker body, offset on the segment
      dJointSetBallParam(j, dParamCFM, cfm);
      dJointSetBallParam(j, dParamERP, erp);
      bodies_[i] = b;
      joints_[i] = j;
    }
  }
  ~MarkerLinks() {
    for (dJointID j : joints_) dJointDestroy(j);
    for (dBodyID b : bodies_) dBodyDestroy(b);
  }
  MarkerLinks(const MarkerLinks&) = delete;
  MarkerLinks& operator=(const MarkerLinks&) = delete;

  // Marker i moves from `from` to `to` over the coming step of dt seconds.
  void move(std::size_t i, const Vec3& from, const Vec3& to, double dt) {
    dBodySetPosition(bodies_[i], from.x(), from.y(), from.z());
    const Vec3 v = (to - from) / dt;
    dBodySetLinearVel(bodies_[i], v.x(), v.y(), v.z());
    if (!dJointIsEnabled(joints_[i])) dJointEnable(joints_[i]);
  }
  void release(std::size_t i) {
    if (dJointIsEnabled(joints_[i])) dJointDisable(joints_[i]);
    dBodySetLinearVel(bodies_[i], 0, 0, 0);
  }

 private:
  World& world_;
  const BodyModel& model_;
  std::vector<int> markers_;
  std::vector<dBodyID> bodies_;
  std::vector<dJointID> joints_;
};

// Largest speed of any segment's centre or of the ends of its inertia (m/s): the settling measure.
double max_segment_speed(const World& world) {
  double worst = 0.0;
  for (std::size_t i = 0; i < world.model().segments().size(); ++i) {
    dBodyID b = world.body(static_cast<int>(i));
    const dReal* v = dBodyGetLinearVel(b);
    const dReal* w = dBodyGetAngularVel(b);
    const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.2 * std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    worst = std::max(worst, speed);
  }
  return worst;
}

std::string frame_list(const std::vector<int>& frames, std::size_t max_count = 8) {
  std::string out;
  for (std::size_t i = 0; i < frames.size() && i < max_count; ++i) out += (i ? ", " : "") + std::to_string(frames[i]);
  if (frames.size() > max_count) out += fmt::format(", ... ({} in all)", frames.size());
  return out;
}

}  // namespace

FitResult fit_poses(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& options,
                    const std::function<void(int, int)>& progress) {
  FitResult r;
  r.diagnostics.set_strict(options.strict);
  if (!(trial.rate_hz > 0.0 && std::isfinite(trial.rate_hz)))
    fail("pose fitting: the trial's frame rate is {} Hz; give the file a valid rate", trial.rate_hz);
  if (trial.frames() < 1) fail("pose fitting: the trial has no frames");
  if (options.substeps < 1 || options.substeps > 100) fail("pose fitting: substeps must be 1..100, got {}", options.substeps);
  const int first = options.first_frame;
  const int last = options.last_frame < 0 ? trial.frames() - 1 : options.last_frame;
  if (first < 0 || last >= trial.frames() || first > last)
    fail("pose fitting: frame range {}..{} is outside the trial's 0..{}", first, last, trial.frames() - 1);
  const double dt = 1.0 / trial.rate_hz;

  // Which model markers take part, and where they are in the trial.
  std::vector<int> candidates;
  if (options.markers.empty()) {
    for (int i = 0; i < static_cast<int>(model.markers().size()); ++i) candidates.push_back(i);
  } else {
    candidates = select_markers(model, options.markers);
  }
  std::vector<std::string> absent;
  for (int mi : candidates) {
    const std::string& name = model.markers()[static_cast<std::size_t>(mi)].name;
    if (auto col = trial.find(name)) {
      r.marker_names.push_back(name);
      r.model_marker.push_back(mi);
      r.trial_marker.push_back(*col);
    } else {
      absent.push_back(name);
    }
  }
  if (r.marker_names.empty()) {
    std::string labels;
    for (std::size_t i = 0; i < trial.labels.size() && i < 12; ++i) labels += (i ? " " : "") + trial.labels[i];
    fail("pose fitting: none of the model's markers is in the trial (trial labels: {}{}); give a marker set that maps the "
         "file's labels (--markerset)", labels, trial.labels.size() > 12 ? " ..." : "");
  }
  if (!absent.empty())
    r.diagnostics.warn("marker_absent", fmt::format("{} model marker(s) are not in the trial and are not used: {}", absent.size(),
                                                    fmt::join(absent, ", ")));
  {
    std::vector<std::string> extra;
    for (const auto& l : trial.labels)
      if (!model.find_marker(l)) extra.push_back(l);
    if (!extra.empty()) {
      r.diagnostics.info("label_unused", fmt::format("{} trial label(s) match no model marker and are ignored: {}", extra.size(),
                                                     fmt::join(extra, ", ")));
    }
  }
  const std::size_t nm = r.marker_names.size();
  const int nf = last - first + 1;

  // Which samples are tied: valid, and not a jump from the last tied sample.
  std::vector<std::uint8_t> tied(static_cast<std::size_t>(nf) * nm, 0);
  r.frame_flags.assign(static_cast<std::size_t>(nf), 0);
  for (std::size_t i = 0; i < nm; ++i) {
    int last_tied = -1;
    std::vector<int> jumps, missing;
    for (int k = 0; k < nf; ++k) {
      const int f = first + k;
      if (!trial.valid(f, r.trial_marker[i])) {
        missing.push_back(f);
        r.frame_flags[static_cast<std::size_t>(k)] |= kFrameMarkerMissing;
        continue;
      }
      if (last_tied >= 0) {
        const double gap_s = (k - last_tied) * dt;
        const double speed = (trial.at(f, r.trial_marker[i]) - trial.at(first + last_tied, r.trial_marker[i])).norm() / gap_s;
        if (speed > options.jump_speed_m_s) {
          jumps.push_back(f);
          r.frame_flags[static_cast<std::size_t>(k)] |= kFrameMarkerJump;
          // A jump to a new place that then stays is a relabel or a real move: accept it from the
          // next frame on, measured against this sample.
          last_tied = k;
          continue;
        }
      }
      tied[static_cast<std::size_t>(k) * nm + i] = 1;
      last_tied = k;
    }
    if (!jumps.empty())
      r.diagnostics.warn("marker_jump",
                         fmt::format("marker {} moved faster than {:.0f} m/s at frame(s) {}; released there", r.marker_names[i],
                                     options.jump_speed_m_s, frame_list(jumps)),
                         jumps.front(), r.marker_names[i]);
    if (!missing.empty()) {
      int gaps = 0;
      for (std::size_t g = 0; g < missing.size(); ++g) gaps += (g == 0 || missing[g] != missing[g - 1] + 1);
      r.diagnostics.warn("marker_gap",
                         fmt::format("marker {} is missing in {} frame(s) ({} gap(s), first at frame {}); released there, not tied "
                                     "to a made-up point",
                                     r.marker_names[i], missing.size(), gaps, missing.front()),
                         missing.front(), r.marker_names[i]);
    }
  }
  // Segments that carry markers but have none tied in some frames.
  {
    std::map<int, std::vector<std::size_t>> by_segment;
    for (std::size_t i = 0; i < nm; ++i) by_segment[model.markers()[static_cast<std::size_t>(r.model_marker[i])].segment].push_back(i);
    for (const auto& [seg, list] : by_segment) {
      std::vector<int> bare;
      for (int k = 0; k < nf; ++k) {
        const bool any = std::any_of(list.begin(), list.end(), [&](std::size_t i) { return tied[static_cast<std::size_t>(k) * nm + i] != 0; });
        if (!any) {
          bare.push_back(first + k);
          r.frame_flags[static_cast<std::size_t>(k)] |= kFrameSegmentUnmarked;
        }
      }
      if (!bare.empty())
        r.diagnostics.warn("segment_unmarked",
                           fmt::format("segment {} has no marker in {} frame(s) (first at frame {}); its pose there comes from the joints "
                                       "and the pose prior alone",
                                       model.segments()[static_cast<std::size_t>(seg)].name, bare.size(), bare.front()),
                           bare.front(), model.segments()[static_cast<std::size_t>(seg)].name);
    }
  }

  // Initial placement: the reference pose moved rigidly onto the first frame's markers.
  World world(model, params, SimMode::kFit);
  world.set_contacts_enabled(options.contacts);
  if (options.prior == PosePrior::kUnmarkedSprings) {
    std::vector<bool> marked(model.segments().size(), false);
    for (int mi : r.model_marker) marked[static_cast<std::size_t>(model.markers()[static_cast<std::size_t>(mi)].segment)] = true;
    Eigen::VectorXd k = Eigen::VectorXd::Zero(model.dof_count());
    std::vector<std::string> sprung;
    for (const Joint& j : model.joints()) {
      if (marked[static_cast<std::size_t>(j.child)]) continue;
      k.segment(j.first_dof, j.dof_count).setConstant(params.fit.pose_spring_nm_per_rad);
      sprung.push_back(j.name);
    }
    world.set_pose_springs(k);
    if (!sprung.empty())
      r.diagnostics.info("pose_prior", fmt::format("pose springs ({} N m/rad) hold the joints whose child segment has no marker: {}",
                                                   params.fit.pose_spring_nm_per_rad, fmt::join(sprung, ", ")));
  }
  {
    const SegmentPoses ref = forward_kinematics(model, reference_pose(model));
    const std::vector<Vec3> ref_markers = marker_positions(model, ref);
    std::vector<Vec3> from, to;
    for (std::size_t i = 0; i < nm; ++i) {
      if (!tied[i]) continue;
      from.push_back(ref_markers[static_cast<std::size_t>(r.model_marker[i])]);
      to.push_back(trial.at(first, r.trial_marker[i]));
    }
    if (from.size() < 3)
      r.diagnostics.warn("few_markers", fmt::format("only {} marker(s) visible in the first fitted frame {}; the start pose is a guess",
                                                    from.size(), first), first);
    const RigidTransform T = fit_rigid_transform(from, to);
    Pose start = reference_pose(model);
    start.root_position_W = T.R * start.root_position_W + T.t;
    start.root_orientation_W = Quat(T.R * start.root_orientation_W.toRotationMatrix());
    world.set_pose(start);
  }
  MarkerLinks links(world, model, r.model_marker, params.fit.marker_cfm, params.world.erp);

  // Settle onto the first frame: markers held still until the body stops moving. The dense solver
  // settles exactly; an iterative one keeps a small jitter that never quite stops.
  const auto t_settle = Clock::now();
  world.set_solver(0);
  for (std::size_t i = 0; i < nm; ++i) {
    if (tied[i]) {
      const Vec3& p = trial.at(first, r.trial_marker[i]);
      links.move(i, p, p, dt);
    } else {
      links.release(i);
    }
  }
  int calm = 0;
  while (r.settle_steps < options.settle_max_steps) {
    world.step(dt);
    ++r.settle_steps;
    calm = max_segment_speed(world) < options.settle_speed_m_s ? calm + 1 : 0;
    if (calm >= 3) {
      r.settled = true;
      break;
    }
  }
  r.settle_seconds = seconds_since(t_settle);
  if (!r.settled)
    r.diagnostics.warn("not_settled",
                       fmt::format("the model did not come to rest on frame {} within {} steps (still moving at {:.3g} m/s); the first "
                                   "frames may be off",
                                   first, options.settle_max_steps, max_segment_speed(world)),
                       first);

  // The frame loop.
  world.set_solver(options.solver_iterations, options.over_relaxation);
  r.rate_hz = trial.rate_hz;
  r.first_frame = first;
  r.poses.reserve(static_cast<std::size_t>(nf));
  r.time_s.reserve(static_cast<std::size_t>(nf));
  r.model_markers_W.reserve(static_cast<std::size_t>(nf) * nm);
  r.marker_distance_m.setConstant(nf, static_cast<Eigen::Index>(nm), kNaN);
  const double sub_dt = dt / options.substeps;
  SegmentPoses sp;
  const auto t_fit = Clock::now();
  for (int k = 0; k < nf; ++k) {
    const int f = first + k;
    if (k > 0) {
      for (int s = 0; s < options.substeps; ++s) {
        const double a0 = static_cast<double>(s) / options.substeps, a1 = static_cast<double>(s + 1) / options.substeps;
        for (std::size_t i = 0; i < nm; ++i) {
          if (!tied[static_cast<std::size_t>(k) * nm + i]) {
            links.release(i);
            continue;
          }
          const Vec3& to = trial.at(f, r.trial_marker[i]);
          const bool prev = tied[static_cast<std::size_t>(k - 1) * nm + i] != 0;
          const Vec3 from = prev ? Vec3(trial.at(f - 1, r.trial_marker[i])) : to;
          links.move(i, from + a0 * (to - from), from + a1 * (to - from), sub_dt);
        }
        world.step(sub_dt);
      }
    }
    sp = world.segment_poses();
    r.poses.push_back(pose_from_segments(model, sp));
    r.time_s.push_back(trial.time_s(f));
    for (std::size_t i = 0; i < nm; ++i) {
      const Marker& mk = model.markers()[static_cast<std::size_t>(r.model_marker[i])];
      const auto s = static_cast<std::size_t>(mk.segment);
      const Vec3 p = sp.p_W[s] + sp.R_W[s] * mk.offset_S;
      r.model_markers_W.push_back(p);
      if (tied[static_cast<std::size_t>(k) * nm + i]) r.marker_distance_m(k, static_cast<Eigen::Index>(i)) = (p - trial.at(f, r.trial_marker[i])).norm();
    }
    if (progress && (k % 32 == 0 || k + 1 == nf)) progress(k + 1, nf);
  }
  r.fit_seconds = seconds_since(t_fit);
  r.fps = r.fit_seconds > 0 ? nf / r.fit_seconds : 0.0;

  // Summary figures.
  double sum2 = 0.0;
  long count = 0;
  r.per_marker_rms_m.assign(nm, kNaN);
  for (std::size_t i = 0; i < nm; ++i) {
    double s2 = 0.0;
    long c = 0;
    for (int k = 0; k < nf; ++k) {
      const double d = r.marker_distance_m(k, static_cast<Eigen::Index>(i));
      if (std::isnan(d)) continue;
      s2 += d * d;
      ++c;
      r.marker_max_m = std::max(r.marker_max_m, d);
    }
    if (c) r.per_marker_rms_m[i] = std::sqrt(s2 / c);
    sum2 += s2;
    count += c;
  }
  r.marker_rms_m = count ? std::sqrt(sum2 / count) : kNaN;
  r.frames_flagged = static_cast<int>(std::count_if(r.frame_flags.begin(), r.frame_flags.end(), [](std::uint8_t f) { return f != 0; }));
  return r;
}

}  // namespace hdm
