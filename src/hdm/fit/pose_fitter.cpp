#include "hdm/fit/pose_fitter.h"

#include "hdm/fit/pose_subspace.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "hdm/core/error.h"
#include "hdm/core/geometry.h"
#include "hdm/fit/marker_selection.h"
#include "hdm/sim/marker_tethers.h"
#include "hdm/sim/world.h"

namespace hdm {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Largest speed of any segment's centre or of the ends of its inertia (m/s): the settling measure.
double max_segment_speed(const World& world) {
  double worst = 0.0;
  for (std::size_t i = 0; i < world.model().segments().size(); ++i) {
    const Vec3 v = world.linear_velocity_W(static_cast<int>(i));
    const Vec3 w = world.angular_velocity_W(static_cast<int>(i));
    const double speed = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + 0.2 * std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    worst = std::max(worst, speed);
  }
  return worst;
}

// Frames at which something happened, kept as a count, the first few and the run count, so that a long
// fit or a stream never grows them.
struct FrameLog {
  static constexpr std::size_t kShown = 8;
  int count = 0;
  int runs = 0;  // maximal runs of consecutive frames
  int last = std::numeric_limits<int>::min();
  std::array<int, kShown> first{};

  void add(int frame) {
    if (count < static_cast<int>(kShown)) first[static_cast<std::size_t>(count)] = frame;
    runs += frame != last + 1;
    last = frame;
    ++count;
  }
  [[nodiscard]] std::string list() const {
    std::string out;
    for (int i = 0; i < count && i < static_cast<int>(kShown); ++i)
      out += (i ? ", " : "") + std::to_string(first[static_cast<std::size_t>(i)]);
    if (count > static_cast<int>(kShown)) out += fmt::format(", ... ({} in all)", count);
    return out;
  }
};

// How many of its child's markers fix a joint's DOF: one marker off the axis fixes a hinge, and a
// universal joint's two angles (a point on a sphere about the joint centre); a ball joint's spin
// about the line to a single marker stays free, so it takes two.
int markers_fixing(const Joint& j) {
  return j.type == JointType::kBall ? kObservedBallJointMarkers : 1;
}

}  // namespace

struct PoseFitter::Impl {
  Impl(const BodyModel& m, const Params& p, const FitOptions& o) : model(m), params(p), options(o), world(m, p, SimMode::kFit) {}

  const BodyModel& model;
  Params params;
  FitOptions options;
  double dt = 0.0;
  int first_frame = 0;
  std::size_t labels = 0;
  std::vector<std::string> names;
  std::vector<int> model_marker, column;
  World world;
  std::unique_ptr<MarkerTethers> tethers;

  // Per used marker: the last tied sample (frame index since the start, position) and the previous frame.
  std::vector<int> last_tied_k;
  std::vector<Vec3> last_tied_p, previous_p;
  std::vector<std::uint8_t> previous_tied;
  // Per used marker, the segment it sits on; per marked segment, its markers.
  std::map<int, std::vector<std::size_t>> by_segment;

  FitFrame frame;
  SegmentPoses sp, fk;          // the ODE bodies, and the forward kinematics of the angles read from them
  std::vector<FrameLog> at_stop;  // per DOF: frames at (or past) a stop of its range
  int frames = 0;
  int settle_steps = 0;
  bool settled = false;
  double settle_seconds = 0.0;

  Diagnostics setup, start_notes;  // in the order a whole-trial fit lists them: set-up, per marker and segment, start
  std::vector<FrameLog> jumps, missing;
  std::map<int, FrameLog> unmarked;

  // The pose prior's subspace: per model DOF its index among the prior's DOF, and the springs' targets.
  std::vector<int> prior_dof;
  Eigen::VectorXd prior_q, prior_c, prior_target;
  Pose settle_pose;
  // Aims the prior's springs at the subspace point nearest to q (the model's DOF order).
  void aim_prior(const Eigen::VectorXd& q);

  void tie(std::span<const Vec3> markers_W, int k);
  void read_frame(std::span<const Vec3> markers_W, int k);
};

PoseFitter::PoseFitter(const BodyModel& model, const Params& params, const FitOptions& options, const std::vector<std::string>& labels,
                       double rate_hz, int first_frame)
    : impl_(std::make_unique<Impl>(model, params, options)) {
  Impl& m = *impl_;
  m.setup.set_strict(options.strict);
  if (!(rate_hz > 0.0 && std::isfinite(rate_hz)))
    fail("pose fitting: the trial's frame rate is {} Hz; give the file a valid rate", rate_hz);
  if (options.substeps < 1 || options.substeps > 100) fail("pose fitting: substeps must be 1..100, got {}", options.substeps);
  m.dt = 1.0 / rate_hz;
  m.first_frame = first_frame;
  m.labels = labels.size();

  // Which model markers take part, and where they are among the labels.
  std::vector<int> candidates;
  if (options.markers.empty()) {
    for (int i = 0; i < static_cast<int>(model.markers().size()); ++i) candidates.push_back(i);
  } else {
    candidates = select_markers(model, options.markers);
  }
  std::vector<std::string> absent;
  for (int mi : candidates) {
    const std::string& name = model.markers()[static_cast<std::size_t>(mi)].name;
    const auto it = std::find(labels.begin(), labels.end(), name);
    if (it != labels.end()) {
      m.names.push_back(name);
      m.model_marker.push_back(mi);
      m.column.push_back(static_cast<int>(it - labels.begin()));
    } else {
      absent.push_back(name);
    }
  }
  if (m.names.empty()) {
    std::string shown;
    for (std::size_t i = 0; i < labels.size() && i < 12; ++i) shown += (i ? " " : "") + labels[i];
    fail(
        "pose fitting: none of the model's markers is in the trial (trial labels: {}{}); give a marker set that maps the "
        "file's labels (--markerset)",
        shown, labels.size() > 12 ? " ..." : "");
  }
  if (!absent.empty())
    m.setup.warn("marker_absent",
                 fmt::format("{} model marker(s) are not in the trial and are not used: {}", absent.size(), fmt::join(absent, ", ")));
  {
    std::vector<std::string> extra;
    for (const auto& l : labels)
      if (!model.find_marker(l)) extra.push_back(l);
    if (!extra.empty())
      m.setup.info("label_unused",
                   fmt::format("{} trial label(s) match no model marker and are ignored: {}", extra.size(), fmt::join(extra, ", ")));
  }
  const std::size_t nm = m.names.size();
  for (std::size_t i = 0; i < nm; ++i) m.by_segment[model.markers()[static_cast<std::size_t>(m.model_marker[i])].segment].push_back(i);
  for (const auto& entry : m.by_segment) m.unmarked[entry.first];  // every log made now: a step never allocates
  m.last_tied_k.assign(nm, -1);
  m.last_tied_p.assign(nm, Vec3::Zero());
  m.previous_p.assign(nm, Vec3::Zero());
  m.previous_tied.assign(nm, 0);
  m.jumps.resize(nm);
  m.missing.resize(nm);
  m.frame.model_markers_W.resize(nm);
  m.frame.distance_m.resize(nm);
  m.frame.tied.resize(nm);
  m.frame.pose.q.resize(model.dof_count());
  m.at_stop.resize(static_cast<std::size_t>(model.dof_count()));

  m.start_notes.set_strict(options.strict);
  m.world.ground().set_enabled(options.contacts);
  if (options.prior == PosePrior::kUnmarkedSprings) {
    std::vector<int> marked(model.segments().size(), 0);
    for (int mi : m.model_marker) ++marked[static_cast<std::size_t>(model.markers()[static_cast<std::size_t>(mi)].segment)];
    Eigen::VectorXd k = Eigen::VectorXd::Zero(model.dof_count());
    std::vector<std::string> sprung;
    for (const Joint& j : model.joints()) {
      if (marked[static_cast<std::size_t>(j.child)] >= markers_fixing(j)) continue;
      // A DOF with a joint stiffness of its own (DofSpec::stiffness_nm_per_rad) is held that firmly,
      // toward its preferred angle as every pose spring is.
      for (int d = j.first_dof; d < j.first_dof + j.dof_count; ++d)
        k[d] = std::max(params.fit.pose_spring_nm_per_rad, model.dofs()[static_cast<std::size_t>(d)].stiffness_nm_per_rad);
      sprung.push_back(j.name);
    }
    if (!options.subspace) m.world.set_pose_springs(k);
    if (!sprung.empty())
      m.start_notes.info("pose_prior", fmt::format("pose springs ({} N m/rad) hold the joints whose child segment has too few markers to fix them ({} for a ball joint, 1 otherwise): {}",
                                                   params.fit.pose_spring_nm_per_rad, kObservedBallJointMarkers, fmt::join(sprung, ", ")));
  }
  if (options.subspace) {
    const PoseSubspace& prior = *options.subspace;
    if (!(options.subspace_stiffness_nm_per_rad > 0.0 && std::isfinite(options.subspace_stiffness_nm_per_rad)))
      fail("pose fitting: the pose prior's stiffness must be > 0 N m/rad, got {}", options.subspace_stiffness_nm_per_rad);
    std::vector<std::string> lacking;
    for (const Dof& d : model.dofs()) {
      const auto it = std::find(prior.dof_names.begin(), prior.dof_names.end(), d.name);
      if (it == prior.dof_names.end()) lacking.push_back(d.name);
      m.prior_dof.push_back(static_cast<int>(it - prior.dof_names.begin()));
    }
    if (!lacking.empty())
      fail("pose fitting: the pose prior has no {} of this model (it was built from fits of another model); build it from fits of "
           "this one (hdm prior build)",
           fmt::join(lacking, ", "));
    m.prior_q = prior.mean_rad;
    m.prior_c = Eigen::VectorXd::Zero(prior.dimension());
    m.prior_target = Eigen::VectorXd::Zero(model.dof_count());
    Eigen::VectorXd k = Eigen::VectorXd::Constant(model.dof_count(), options.subspace_stiffness_nm_per_rad);
    m.world.set_pose_springs(k);
    m.aim_prior(reference_pose(model).q);
    m.setup.info("pose_prior", fmt::format("a learned pose prior ({} components, {:.1f}% of the variance of {} fitted frames) holds every DOF "
                                           "with {} N m/rad toward its subspace",
                                           prior.dimension(), 100.0 * prior.explained_fraction(), prior.frames,
                                           options.subspace_stiffness_nm_per_rad));
  }
}

void PoseFitter::Impl::aim_prior(const Eigen::VectorXd& q) {
  const PoseSubspace& prior = *options.subspace;
  for (std::size_t i = 0; i < prior_dof.size(); ++i) prior_q[prior_dof[i]] = q[static_cast<Eigen::Index>(i)];
  // mean + U (Uᵀ (q - mean)), without a temporary the size of the DOF count on the heap each step.
  prior_q -= prior.mean_rad;
  prior_c.noalias() = prior.components.transpose() * prior_q;
  prior_q.noalias() = prior.components * prior_c;
  prior_q += prior.mean_rad;
  for (std::size_t i = 0; i < prior_dof.size(); ++i) {
    const Dof& d = model.dofs()[i];
    prior_target[static_cast<Eigen::Index>(i)] = std::clamp(prior_q[prior_dof[i]], d.lo_rad, d.hi_rad);
  }
  world.set_motor_targets(prior_target);
}

PoseFitter::~PoseFitter() = default;

const std::vector<std::string>& PoseFitter::marker_names() const {
  return impl_->names;
}
const std::vector<int>& PoseFitter::model_markers() const {
  return impl_->model_marker;
}
const std::vector<int>& PoseFitter::label_columns() const {
  return impl_->column;
}
int PoseFitter::frames_done() const {
  return impl_->frames;
}
int PoseFitter::settle_steps() const {
  return impl_->settle_steps;
}
bool PoseFitter::settled() const {
  return impl_->settled;
}
double PoseFitter::settle_seconds() const {
  return impl_->settle_seconds;
}

// Which of this frame's markers hold the fit: valid, and not a jump from their last tied sample.
void PoseFitter::Impl::tie(std::span<const Vec3> markers_W, int k) {
  if (markers_W.size() != labels)
    fail("pose fitting: frame {} has {} marker positions for {} labels", first_frame + k, markers_W.size(), labels);
  const int f = first_frame + k;
  frame.frame = f;
  frame.flags = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Vec3& p = markers_W[static_cast<std::size_t>(column[i])];
    frame.tied[i] = 0;
    if (!p.allFinite()) {
      missing[i].add(f);
      frame.flags |= kFrameMarkerMissing;
      if (options.strict) fail("pose fitting: marker {} is missing at frame {} (--strict)", names[i], f);
      continue;
    }
    if (last_tied_k[i] >= 0) {
      const double gap_s = (k - last_tied_k[i]) * dt;
      const double speed = (p - last_tied_p[i]).norm() / gap_s;
      if (speed > options.jump_speed_m_s) {
        jumps[i].add(f);
        frame.flags |= kFrameMarkerJump;
        if (options.strict)
          fail("pose fitting: marker {} moved faster than {:.0f} m/s at frame {} (--strict)", names[i], options.jump_speed_m_s, f);
        // A jump to a new place that then stays is a relabel or a real move: accept it from the
        // next frame on, measured against this sample.
        last_tied_k[i] = k;
        last_tied_p[i] = p;
        continue;
      }
    }
    frame.tied[i] = 1;
    last_tied_k[i] = k;
    last_tied_p[i] = p;
  }
  // Segments that carry markers but have none tied.
  for (const auto& [seg, list] : by_segment) {
    const bool any = std::any_of(list.begin(), list.end(), [&](std::size_t i) { return frame.tied[i] != 0; });
    if (any) continue;
    unmarked.find(seg)->second.add(f);
    frame.flags |= kFrameSegmentUnmarked;
    if (options.strict)
      fail("pose fitting: segment {} has no marker at frame {} (--strict)", model.segments()[static_cast<std::size_t>(seg)].name, f);
  }
}

// The fitted pose and the model's markers of the frame just reached: the angles read from the bodies,
// each held inside its range, and the markers where the forward kinematics of those angles puts them.
void PoseFitter::Impl::read_frame(std::span<const Vec3> markers_W, int k) {
  world.segment_poses(sp);
  pose_from_segments(model, sp, frame.pose);
  const int f = first_frame + k;
  for (int i = 0; i < model.dof_count(); ++i) {
    const Dof& d = model.dofs()[static_cast<std::size_t>(i)];
    double& q = frame.pose.q[i];
    if (q <= d.lo_rad + kDofAtStopTolRad || q >= d.hi_rad - kDofAtStopTolRad) at_stop[static_cast<std::size_t>(i)].add(f);
    q = std::clamp(q, d.lo_rad, d.hi_rad);
  }
  forward_kinematics(model, frame.pose, fk);
  for (std::size_t i = 0; i < names.size(); ++i) {
    const Marker& mk = model.markers()[static_cast<std::size_t>(model_marker[i])];
    const auto s = static_cast<std::size_t>(mk.segment);
    const Vec3 p = fk.p_W[s] + fk.R_W[s] * mk.offset_S;
    frame.model_markers_W[i] = p;
    frame.distance_m[i] = frame.tied[i] ? (p - markers_W[static_cast<std::size_t>(column[i])]).norm() : kNaN;
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    previous_p[i] = markers_W[static_cast<std::size_t>(column[i])];
    previous_tied[i] = frame.tied[i];
  }
  ++frames;
}

const FitFrame& PoseFitter::start(std::span<const Vec3> markers_W) {
  Impl& m = *impl_;
  if (m.frames > 0 || m.tethers) fail("pose fitting: start() is the first frame only");
  m.tie(markers_W, 0);
  const std::size_t nm = m.names.size();
  const int first = m.first_frame;

  // Initial placement: the reference pose moved rigidly onto the first frame's markers.
  {
    const SegmentPoses ref = forward_kinematics(m.model, reference_pose(m.model));
    const std::vector<Vec3> ref_markers = marker_positions(m.model, ref);
    std::vector<Vec3> from, to;
    for (std::size_t i = 0; i < nm; ++i) {
      if (!m.frame.tied[i]) continue;
      from.push_back(ref_markers[static_cast<std::size_t>(m.model_marker[i])]);
      to.push_back(markers_W[static_cast<std::size_t>(m.column[i])]);
    }
    if (from.size() < 3)
      m.start_notes.warn(
          "few_markers",
          fmt::format("only {} marker(s) visible in the first fitted frame {}; the start pose is a guess", from.size(), first), first);
    const RigidTransform T = fit_rigid_transform(from, to);
    Pose start = reference_pose(m.model);
    start.root_position_W = T.R * start.root_position_W + T.t;
    start.root_orientation_W = Quat(T.R * start.root_orientation_W.toRotationMatrix());
    m.world.set_pose(start);
  }
  m.tethers = std::make_unique<MarkerTethers>(m.world, m.model_marker, m.params.fit.marker_cfm, m.params.world.erp,
                                              m.options.fold_marker_links ? TetherRows::kFolded : TetherRows::kBallJoints);

  // Settle onto the first frame: markers held still until the body stops moving. The dense solver
  // settles exactly; an iterative one keeps a small jitter that never quite stops.
  const auto t_settle = Clock::now();
  m.world.set_solver(0);
  for (std::size_t i = 0; i < nm; ++i) {
    if (m.frame.tied[i]) {
      const Vec3& p = markers_W[static_cast<std::size_t>(m.column[i])];
      m.tethers->move(static_cast<int>(i), p, p, m.dt);
    } else {
      m.tethers->release(static_cast<int>(i));
    }
  }
  int calm = 0;
  while (m.settle_steps < m.options.settle_max_steps) {
    if (m.options.subspace && m.settle_steps % 5 == 0) {
      m.world.segment_poses(m.sp);
      pose_from_segments(m.model, m.sp, m.settle_pose);
      m.aim_prior(m.settle_pose.q);
    }
    m.world.step(m.dt);
    ++m.settle_steps;
    calm = max_segment_speed(m.world) < m.options.settle_speed_m_s ? calm + 1 : 0;
    if (calm >= 3) {
      m.settled = true;
      break;
    }
  }
  m.settle_seconds = seconds_since(t_settle);
  if (!m.settled)
    m.start_notes.warn("not_settled",
                       fmt::format("the model did not come to rest on frame {} within {} steps (still moving at {:.3g} m/s); the first "
                                   "frames may be off",
                                   first, m.options.settle_max_steps, max_segment_speed(m.world)),
                       first);
  m.world.set_solver(m.options.solver_iterations, m.options.over_relaxation);
  m.read_frame(markers_W, 0);
  return m.frame;
}

const FitFrame& PoseFitter::step(std::span<const Vec3> markers_W) {
  Impl& m = *impl_;
  if (!m.tethers) fail("pose fitting: call start() with the first frame before step()");
  const int k = m.frames;
  m.tie(markers_W, k);
  if (m.options.subspace) m.aim_prior(m.frame.pose.q);
  const int substeps = m.options.substeps;
  const double sub_dt = m.dt / substeps;
  for (int s = 0; s < substeps; ++s) {
    const double a0 = static_cast<double>(s) / substeps, a1 = static_cast<double>(s + 1) / substeps;
    for (std::size_t i = 0; i < m.names.size(); ++i) {
      if (!m.frame.tied[i]) {
        m.tethers->release(static_cast<int>(i));
        continue;
      }
      const Vec3& to = markers_W[static_cast<std::size_t>(m.column[i])];
      const Vec3 from = m.previous_tied[i] ? m.previous_p[i] : to;
      m.tethers->move(static_cast<int>(i), from + a0 * (to - from), from + a1 * (to - from), sub_dt);
    }
    m.world.step(sub_dt);
  }
  m.read_frame(markers_W, k);
  return m.frame;
}

Diagnostics PoseFitter::diagnostics() const {
  const Impl& m = *impl_;
  Diagnostics d = m.setup;
  d.set_strict(false);  // a strict fitter has thrown already
  for (std::size_t i = 0; i < m.names.size(); ++i) {
    if (m.jumps[i].count > 0)
      d.warn("marker_jump",
             fmt::format("marker {} moved faster than {:.0f} m/s at frame(s) {}; released there", m.names[i], m.options.jump_speed_m_s,
                         m.jumps[i].list()),
             m.jumps[i].first[0], m.names[i]);
    if (m.missing[i].count > 0)
      d.warn("marker_gap",
             fmt::format("marker {} is missing in {} frame(s) ({} gap(s), first at frame {}); released there, not tied to a made-up point",
                         m.names[i], m.missing[i].count, m.missing[i].runs, m.missing[i].first[0]),
             m.missing[i].first[0], m.names[i]);
  }
  for (const auto& [seg, log] : m.unmarked) {
    if (log.count == 0) continue;
    const std::string& name = m.model.segments()[static_cast<std::size_t>(seg)].name;
    d.warn("segment_unmarked",
           fmt::format("segment {} has no marker in {} frame(s) (first at frame {}); its pose there comes from the joints and the pose "
                       "prior alone",
                       name, log.count, log.first[0]),
           log.first[0], name);
  }
  for (std::size_t i = 0; i < m.at_stop.size(); ++i) {
    const FrameLog& log = m.at_stop[i];
    if (m.frames == 0 || log.count <= kDofAtStopWarnFraction * m.frames) continue;
    const Dof& dof = m.model.dofs()[i];
    d.warn("dof_at_stop",
           fmt::format("{} is at a stop of its range ({:.1f} .. {:.1f} deg) in {} of {} frames ({:.0f}%, first at frame {}); the markers "
                       "pull it past where the model lets it go, or none observes it: check the marker set's offsets for its segments",
                       dof.name, dof.lo_rad * 180.0 / kPi, dof.hi_rad * 180.0 / kPi, log.count, m.frames, 100.0 * log.count / m.frames,
                       log.first[0]),
           log.first[0], dof.name);
  }
  d.append(m.start_notes);
  d.set_strict(m.options.strict);
  return d;
}

FitResult fit_poses(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& options,
                    const std::function<void(int, int)>& progress) {
  if (!(trial.rate_hz > 0.0 && std::isfinite(trial.rate_hz)))
    fail("pose fitting: the trial's frame rate is {} Hz; give the file a valid rate", trial.rate_hz);
  if (trial.frames() < 1) fail("pose fitting: the trial has no frames");
  const int first = options.first_frame;
  const int last = options.last_frame < 0 ? trial.frames() - 1 : options.last_frame;
  if (first < 0 || last >= trial.frames() || first > last)
    fail("pose fitting: frame range {}..{} is outside the trial's 0..{}", first, last, trial.frames() - 1);
  const int nf = last - first + 1;
  const auto nl = static_cast<std::size_t>(trial.markers());
  auto frame_markers = [&](int f) { return std::span<const Vec3>(trial.positions_W.data() + static_cast<std::size_t>(f) * nl, nl); };

  PoseFitter fitter(model, params, options, trial.labels, trial.rate_hz, first);
  FitResult r;
  r.marker_names = fitter.marker_names();
  r.model_marker = fitter.model_markers();
  r.trial_marker = fitter.label_columns();
  const std::size_t nm = r.marker_names.size();
  PoseTrack& track = r.track;
  track.rate_hz = trial.rate_hz;
  track.first_frame = first;
  track.start_s = trial.time_s(first);
  track.file_first_frame = trial.first_frame + first;
  track.markers = static_cast<int>(nm);
  track.poses.reserve(static_cast<std::size_t>(nf));
  track.flags.reserve(static_cast<std::size_t>(nf));
  track.tied.reserve(static_cast<std::size_t>(nf) * nm);
  r.model_markers_W.reserve(static_cast<std::size_t>(nf) * nm);
  r.marker_distance_m.setConstant(nf, static_cast<Eigen::Index>(nm), kNaN);
  auto keep = [&](const FitFrame& fr, int k) {
    track.poses.push_back(fr.pose);
    track.flags.push_back(fr.flags);
    track.tied.insert(track.tied.end(), fr.tied.begin(), fr.tied.end());
    r.model_markers_W.insert(r.model_markers_W.end(), fr.model_markers_W.begin(), fr.model_markers_W.end());
    for (std::size_t i = 0; i < nm; ++i) r.marker_distance_m(k, static_cast<Eigen::Index>(i)) = fr.distance_m[i];
    if (progress && (k % 32 == 0 || k + 1 == nf)) progress(k + 1, nf);
  };
  keep(fitter.start(frame_markers(first)), 0);
  const auto t_fit = Clock::now();
  for (int k = 1; k < nf; ++k) keep(fitter.step(frame_markers(first + k)), k);
  r.fit_seconds = seconds_since(t_fit);
  r.fps = r.fit_seconds > 0 ? nf / r.fit_seconds : 0.0;
  r.settle_steps = fitter.settle_steps();
  r.settled = fitter.settled();
  r.settle_seconds = fitter.settle_seconds();
  r.diagnostics = fitter.diagnostics();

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
  r.frames_flagged = static_cast<int>(std::count_if(track.flags.begin(), track.flags.end(), [](std::uint8_t f) { return f != 0; }));
  return r;
}

}  // namespace hdm
