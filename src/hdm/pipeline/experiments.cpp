#include "hdm/pipeline/experiments.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>
#include <tuple>
#include <utility>

#include "hdm/calibrate/calibrate.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/id_output.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/dynamics/run_dynamics.h"
#include "hdm/energetics/energetics.h"
#include "hdm/energetics/gait_events.h"
#include "hdm/energetics/joint_springs.h"
#include "hdm/fit/marker_selection.h"
#include "hdm/io/ground_loads.h"
#include "hdm/model/kinematics.h"
#include "hdm/pipeline/body_mass.h"
#include "hdm/report/svg_plot.h"
#include "hdm/synth/synthetic_trial.h"

namespace hdm {

namespace {

// Inverse dynamics as the experiments run it: the shared recipe, without the replay and the step checks.
// Support::Residual carries the ground by the pelvis residual (the noise experiment's truth is made
// without a floor); the floor supports stand on the floor prepared as hdm id prepares it.
DynamicsResult dynamics_of(const BodyModel& model, const Params& params, const PoseTrack& fitted, double filter_hz, Support support) {
  DynamicsOptions o;
  o.id.support = support;
  o.id.step_check_every = 0;
  o.filter_hz = filter_hz;
  o.replay = false;
  return run_dynamics(model, params, fitted, o);
}

// The whole body's angular momentum about the vertical through its centre of mass, per frame of the
// track (kg m^2/s).
std::vector<double> vertical_angular_momentum(const BodyModel& model, const PoseTrack& track) {
  std::vector<SegmentPoses> poses(static_cast<std::size_t>(track.frames()));
  for (int f = 0; f < track.frames(); ++f) forward_kinematics(model, track.poses[static_cast<std::size_t>(f)], poses[static_cast<std::size_t>(f)]);
  std::vector<double> out;
  for (const Vec3& h : angular_momentum_W(model, poses, track.dt())) out.push_back(h.z());
  return out;
}

// The paper's "integrated net torque": the sum over the joint DOFs of the integral of |tau| dt (N m s).
double torque_time_integral(const IdResult& id) {
  return id.tau_nm.cwiseAbs().sum() / id.rate_hz;
}

// The mean of DOF d's angle over a track (rad).
double mean_angle(const PoseTrack& track, int d) {
  double mean = 0.0;
  for (const Pose& p : track.poses) mean += p.q[d];
  return mean / static_cast<double>(track.poses.size());
}

double rms(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x * x;
  return v.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(v.size()));
}

double peak_abs(const std::vector<double>& v) {
  double peak = 0.0;
  for (double x : v) peak = std::max(peak, std::abs(x));
  return peak;
}

}  // namespace

NoiseResult run_noise_experiment(const BodyModel& model, const MarkerData& trial, const Params& params, const NoiseOptions& options) {
  if (options.seeds < 1) fail("noise experiment: at least one seed is needed, got {}", options.seeds);
  const FitResult fit = fit_poses(model, trial, params, options.fit);
  // Ground truth by physics: the body driven through the fitted (smoothed) motion; what it does is the truth.
  const IdResult truth = dynamics_of(model, params, fit.track, options.filter_hz, Support::Residual).id;
  const PoseTrack truth_track = with_poses(fit.track, truth.achieved);
  NoiseResult out;
  out.frames = static_cast<int>(truth.achieved.size());
  out.truth_torque_mean_abs_nm = truth.tau_nm.cwiseAbs().mean();
  FitOptions fo = options.fit;
  fo.first_frame = 0;
  fo.last_frame = -1;
  fo.contacts = false;  // the truth was made without a floor, so the recovery does without one too
  for (double sigma : options.sigmas_mm) {
    NoiseRow row;
    row.sigma_mm = sigma;
    double angle_sum = 0.0, torque_sum = 0.0, rms_sum = 0.0;
    for (int seed = 1; seed <= options.seeds; ++seed) {
      ++row.runs;
      try {
        const MarkerData noisy = markers_from_poses(model, truth_track, sigma * 1e-3, static_cast<std::uint64_t>(seed));
        const FitResult rec = fit_poses(model, noisy, params, fo);
        const DynamicsResult dyn = dynamics_of(model, params, rec.track, options.filter_hz, Support::Residual);
        const std::vector<Pose>& smooth = dyn.track.poses;
        const IdResult& id = dyn.id;
        double a = 0.0;
        for (std::size_t k = 0; k < smooth.size(); ++k) a += (smooth[k].q - truth.achieved[k].q).cwiseAbs().mean();
        angle_sum += a / static_cast<double>(smooth.size());
        // The first and last steps carry the filter's and the start's edge effects in both.
        const int skip = std::min(5, id.steps() / 4);
        const int n = id.steps() - 2 * skip;
        torque_sum += (id.tau_nm.middleRows(skip, n) - truth.tau_nm.middleRows(skip, n)).cwiseAbs().mean();
        rms_sum += rec.marker_rms_m;
        ++row.completed;
      } catch (const Error& e) {
        // A run that fails counts as not completed; the table shows it, with its error.
        row.failures.push_back({seed, e.what()});
      }
    }
    if (row.completed > 0) {
      row.angle_error_rad = angle_sum / row.completed;
      row.torque_error_nm = torque_sum / row.completed;
      row.marker_rms_m = rms_sum / row.completed;
    }
    out.rows.push_back(row);
  }
  return out;
}

nlohmann::json noise_to_json(const NoiseResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const NoiseRow& row : r.rows) {
    nlohmann::json failures = nlohmann::json::array();
    for (const NoiseRow::Failure& f : row.failures) failures.push_back({{"seed", f.seed}, {"error", f.error}});
    rows.push_back({{"sigma_mm", row.sigma_mm},
                    {"runs", row.runs},
                    {"completed", row.completed},
                    {"angle_error_rad", row.angle_error_rad},
                    {"torque_error_nm", row.torque_error_nm},
                    {"marker_rms_m", row.marker_rms_m},
                    {"failures", failures}});
  }
  return {{"experiment", "noise"}, {"frames", r.frames}, {"truth_torque_mean_abs_nm", r.truth_torque_mean_abs_nm}, {"rows", rows}};
}

std::string noise_svg(const NoiseResult& r) {
  report::LinePlot a{"joint-angle error against marker noise", "marker noise sigma (mm)", "mean |error| (rad)", {}, {}};
  report::LinePlot t{"joint-torque error against marker noise", "marker noise sigma (mm)", "mean |error| (N·m)", {}, {}};
  report::Series sa{"angle", {}, {}, ""}, st{"torque", {}, {}, ""};
  for (const NoiseRow& row : r.rows) {
    sa.x.push_back(row.sigma_mm);
    sa.y.push_back(row.completed ? row.angle_error_rad : std::nan(""));
    st.x.push_back(row.sigma_mm);
    st.y.push_back(row.completed ? row.torque_error_nm : std::nan(""));
  }
  a.series.push_back(sa);
  t.series.push_back(st);
  return report::svg_grid({a, t}, 2, 460, 300);
}

std::vector<std::string> vr_tracker_markers(const BodyModel& model, const std::vector<std::string>& labels) {
  // head; each hand; each foot (heel and toes): up to three markers each, in the model's order.
  auto tracker = [](const std::string& segment) -> std::string {
    if (segment == "head") return "head";
    if (segment.rfind("hand", 0) == 0) return segment;
    if (segment.rfind("heel", 0) == 0 || segment.rfind("toes", 0) == 0) return "foot" + segment.substr(segment.find('_'));
    return {};
  };
  std::map<std::string, int> taken;
  std::vector<std::string> out;
  for (const Marker& m : model.markers()) {
    const std::string t = tracker(model.segments()[static_cast<std::size_t>(m.segment)].name);
    if (t.empty() || std::find(labels.begin(), labels.end(), m.name) == labels.end()) continue;
    if (taken[t] >= 3) continue;
    ++taken[t];
    out.push_back(m.name);
  }
  return out;
}

namespace {

// Per-DOF RMS of a - b over the frames where `judge` is true.
std::vector<double> rms_difference(const FitResult& a, const FitResult& b, const std::vector<bool>& judge, int dofs) {
  std::vector<double> sum(static_cast<std::size_t>(dofs), 0.0);
  int n = 0;
  for (int f = 0; f < a.frames() && f < b.frames(); ++f) {
    if (!judge[static_cast<std::size_t>(f)]) continue;
    ++n;
    for (int i = 0; i < dofs; ++i) {
      const double e = a.track.poses[static_cast<std::size_t>(f)].q[i] - b.track.poses[static_cast<std::size_t>(f)].q[i];
      sum[static_cast<std::size_t>(i)] += e * e;
    }
  }
  for (double& v : sum) v = n > 0 ? std::sqrt(v / n) : 0.0;
  return sum;
}

double mean_of(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double knee_mean(const BodyModel& model, const std::vector<double>& v) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (model.dofs()[i].name.rfind("knee_flexion", 0) == 0) {
      sum += v[i];
      ++n;
    }
  return n ? sum / n : 0.0;
}

}  // namespace

ReducedMarkersResult run_reduced_markers(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit,
                                         const ReducedMarkersOptions& o) {
  if (o.markers.empty()) fail("reduced-markers: give the reduced set with --markers (names or groups such as head,hands,feet)");
  if (o.prior_mode == ReducedPrior::kGiven && !o.prior) fail("reduced-markers: --prior names no prior");
  FitOptions full = fit;
  full.markers.clear();
  full.subspace.reset();
  const FitResult a = fit_poses(model, trial, params, full);
  ReducedMarkersResult r;
  r.prior_mode = o.prior_mode;
  r.markers_full = a.markers();
  r.marker_rms_full_m = a.marker_rms_m;
  for (const Dof& d : model.dofs()) r.dof_names.push_back(d.name);
  const int dofs = model.dof_count();
  const auto frames = static_cast<std::size_t>(a.frames());

  // The frames judged, and the priors: one for all of them, or one per held-out stride.
  std::vector<std::vector<bool>> held_out;  // per prior: the frames it is judged on
  std::vector<std::shared_ptr<const PoseSubspace>> priors;
  std::vector<bool> judged(frames, true);
  if (o.prior_mode == ReducedPrior::kGiven) {
    priors.push_back(o.prior);
    held_out.push_back(judged);
  } else if (o.prior_mode == ReducedPrior::kLeaveOneStrideOut) {
    const KinematicEvents ev = kinematic_gait_events(model, a.track);
    // One side's strides: back to back, they do not overlap. The side with more of them.
    std::vector<Stride> left, right;
    for (const Stride& s : ev.strides) (s.side == "left" ? left : right).push_back(s);
    const std::vector<Stride>& strides = left.size() >= right.size() ? left : right;
    if (strides.size() < 2)
      fail("reduced-markers: leave-one-stride-out needs at least 2 complete strides of one foot in the full-marker fit; this trial has {} "
           "({}); give a prior built from other trials with --prior",
           strides.size(), ev.verdict);
    std::fill(judged.begin(), judged.end(), false);
    for (const Stride& s : strides) {
      std::vector<bool> out(frames, false), learn(frames, true);
      for (int f = s.start_index; f <= s.end_index && f < static_cast<int>(frames); ++f) {
        out[static_cast<std::size_t>(f)] = true;
        learn[static_cast<std::size_t>(f)] = false;
        judged[static_cast<std::size_t>(f)] = true;
      }
      priors.push_back(std::make_shared<const PoseSubspace>(build_pose_subspace(a.track, learn, r.dof_names, o.prior_options)));
      held_out.push_back(std::move(out));
    }
  }
  r.evaluated_frames = static_cast<int>(std::count(judged.begin(), judged.end(), true));
  if (!priors.empty()) r.prior_components = priors.front()->dimension();

  auto run_case = [&](const std::string& name, const std::vector<std::string>& markers) {
    ReducedMarkersCase c;
    c.name = name;
    FitOptions reduced = fit;
    reduced.markers = markers;
    reduced.subspace.reset();
    const FitResult b = fit_poses(model, trial, params, reduced);
    c.markers = b.marker_names;
    c.marker_rms_m = b.marker_rms_m;
    c.rms_difference_rad = rms_difference(a, b, judged, dofs);
    c.mean_rad = mean_of(c.rms_difference_rad);
    c.knee_rad = knee_mean(model, c.rms_difference_rad);
    if (!priors.empty()) {
      // Pooled over the held-out frames of every prior: the squared differences summed, then the root.
      std::vector<double> ss(static_cast<std::size_t>(dofs), 0.0);
      int n = 0;
      double marker_ss = 0.0;
      for (std::size_t p = 0; p < priors.size(); ++p) {
        FitOptions with = reduced;
        with.subspace = priors[p];
        const FitResult w = fit_poses(model, trial, params, with);
        const int k = static_cast<int>(std::count(held_out[p].begin(), held_out[p].end(), true));
        const std::vector<double> d = rms_difference(a, w, held_out[p], dofs);
        for (int i = 0; i < dofs; ++i) ss[static_cast<std::size_t>(i)] += d[static_cast<std::size_t>(i)] * d[static_cast<std::size_t>(i)] * k;
        n += k;
        marker_ss += w.marker_rms_m * w.marker_rms_m;
      }
      for (double& v : ss) v = n > 0 ? std::sqrt(v / n) : 0.0;
      c.rms_difference_with_prior_rad = ss;
      c.mean_with_prior_rad = mean_of(ss);
      c.knee_with_prior_rad = knee_mean(model, ss);
      c.marker_rms_with_prior_m = std::sqrt(marker_ss / static_cast<double>(priors.size()));
    }
    r.cases.push_back(std::move(c));
  };
  run_case("reduced", o.markers);
  if (o.vr_trackers) run_case("vr_trackers", vr_tracker_markers(model, trial.labels));
  const ReducedMarkersCase& main = r.cases.front();
  r.markers_reduced = static_cast<int>(main.markers.size());
  r.marker_rms_reduced_m = priors.empty() ? main.marker_rms_m : main.marker_rms_with_prior_m;
  r.rms_difference_rad = priors.empty() ? main.rms_difference_rad : main.rms_difference_with_prior_rad;
  r.mean_rms_difference_rad = mean_of(r.rms_difference_rad);
  return r;
}

namespace {

const char* prior_mode_name(ReducedPrior p) {
  switch (p) {
    case ReducedPrior::kNone: return "none";
    case ReducedPrior::kGiven: return "given";
    case ReducedPrior::kLeaveOneStrideOut: return "leave-one-stride-out";
  }
  return "none";
}

constexpr double kDeg = 180.0 / M_PI;

nlohmann::json case_json(const ReducedMarkersCase& c, const std::vector<std::string>& dofs, bool prior) {
  nlohmann::json per = nlohmann::json::object(), per_prior = nlohmann::json::object();
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    per[dofs[i]] = c.rms_difference_rad[i] * kDeg;
    if (prior) per_prior[dofs[i]] = c.rms_difference_with_prior_rad[i] * kDeg;
  }
  nlohmann::json j = {{"markers", c.markers},
                      {"markers_used", c.markers.size()},
                      {"mean_rms_difference_deg", (prior ? c.mean_with_prior_rad : c.mean_rad) * kDeg},
                      {"knee_rms_difference_deg", (prior ? c.knee_with_prior_rad : c.knee_rad) * kDeg},
                      {"mean_rms_difference_deg_without_prior", c.mean_rad * kDeg},
                      {"knee_rms_difference_deg_without_prior", c.knee_rad * kDeg},
                      {"marker_rms_m", prior ? c.marker_rms_with_prior_m : c.marker_rms_m},
                      {"marker_rms_m_without_prior", c.marker_rms_m},
                      {"rms_difference_deg_without_prior", per}};
  if (prior) j["rms_difference_deg"] = per_prior;
  return j;
}

}  // namespace

nlohmann::json reduced_markers_to_json(const ReducedMarkersResult& r) {
  nlohmann::json per = nlohmann::json::object();
  for (std::size_t i = 0; i < r.dof_names.size(); ++i) per[r.dof_names[i]] = r.rms_difference_rad[i];
  const bool prior = r.prior_mode != ReducedPrior::kNone;
  nlohmann::json j = {{"experiment", "reduced-markers"},
                      {"markers_full", r.markers_full},
                      {"markers_reduced", r.markers_reduced},
                      {"marker_rms_full_m", r.marker_rms_full_m},
                      {"marker_rms_reduced_m", r.marker_rms_reduced_m},
                      {"mean_rms_difference_rad", r.mean_rms_difference_rad},
                      {"rms_difference_rad", per},
                      {"prior", prior_mode_name(r.prior_mode)},
                      {"prior_components", r.prior_components},
                      {"evaluated_frames", r.evaluated_frames}};
  const nlohmann::json main = case_json(r.cases.front(), r.dof_names, prior);
  for (const char* k : {"mean_rms_difference_deg", "knee_rms_difference_deg", "mean_rms_difference_deg_without_prior",
                        "knee_rms_difference_deg_without_prior"})
    j[k] = main[k];
  j["reduced"] = main;
  for (std::size_t c = 1; c < r.cases.size(); ++c) j[r.cases[c].name] = case_json(r.cases[c], r.dof_names, prior);
  return j;
}

std::string reduced_markers_svg(const ReducedMarkersResult& r) {
  const bool prior = r.prior_mode != ReducedPrior::kNone;
  std::vector<std::string> series;
  std::vector<std::vector<double>> values;
  for (const ReducedMarkersCase& c : r.cases) {
    const std::string label = c.name == "reduced" ? fmt::format("{} markers", c.markers.size()) : fmt::format("VR trackers ({})", c.markers.size());
    series.push_back(label + (prior ? ", no prior" : ""));
    values.emplace_back();
    for (double v : c.rms_difference_rad) values.back().push_back(v * kDeg);
    if (prior) {
      series.push_back(label + ", pose prior");
      values.emplace_back();
      for (double v : c.rms_difference_with_prior_rad) values.back().push_back(v * kDeg);
    }
  }
  report::BarChart b{fmt::format("angle RMS difference against all {} markers", r.markers_full), "deg", r.dof_names, series, values};
  return report::svg_bar_chart(b, 1200, 360);
}

StiffArmResult run_stiff_arm(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit, double filter_hz,
                             Support support, double arm_stiffness_nm_per_rad) {
  if (support == Support::MeasuredForces) fail("stiff-arm: support must be contact, distributed or residual (the walks have no plates)");
  if (!(std::isfinite(arm_stiffness_nm_per_rad) && arm_stiffness_nm_per_rad > 0.0))
    fail("stiff-arm: the arm joints' stiffness must be > 0 N m/rad, got {}", arm_stiffness_nm_per_rad);
  const FitResult normal = fit_poses(model, trial, params, fit);
  // The arm segments: everything below each shoulder joint (the joint whose parent is a collar, or
  // the segments named upper_arm / forearm / hand).
  std::set<int> arm;
  for (std::size_t s = 0; s < model.segments().size(); ++s) {
    const std::string& n = model.segments()[s].name;
    if (n.starts_with("upper_arm") || n.starts_with("forearm") || n.starts_with("hand")) arm.insert(static_cast<int>(s));
  }
  if (arm.empty()) fail("stiff-arm: the model has no segments named upper_arm_*, forearm_* or hand_*");
  std::vector<int> arm_dofs;
  for (const Joint& jt : model.joints())
    if (arm.count(jt.child))
      for (int k = 0; k < jt.dof_count; ++k) arm_dofs.push_back(jt.first_dof + k);
  // Arms held at their mean pose relative to the trunk (markers that move with the stride, no swing),
  // or bound to the sides (the arm joints at the reference pose, hanging straight): the trial's arm
  // markers replaced by the model's at those poses, and the walk fitted again.
  auto with_arms = [&](const std::function<double(int)>& angle) {
    PoseTrack held = normal.track;
    for (int d : arm_dofs)
      for (Pose& p : held.poses) p.q[d] = angle(d);
    const MarkerData model_markers = markers_from_poses(model, held);
    MarkerData out = trial;
    int replaced = 0;
    for (int m = 0; m < out.markers(); ++m) {
      int mm = -1;
      for (std::size_t i = 0; i < model.markers().size(); ++i)
        if (model.markers()[i].name == out.labels[static_cast<std::size_t>(m)] && arm.count(model.markers()[i].segment))
          mm = static_cast<int>(i);
      if (mm < 0) continue;
      ++replaced;
      for (int f = normal.track.first_frame; f < normal.track.first_frame + normal.frames() && f < out.frames(); ++f)
        out.at(f, m) = model_markers.at(f - normal.track.first_frame, mm);
    }
    if (replaced == 0) fail("stiff-arm: the trial has no markers on the arms");
    return out;
  };
  const FitResult stiff_fit = fit_poses(model, with_arms([&](int d) { return mean_angle(normal.track, d); }), params, fit);
  const Pose reference = reference_pose(model);
  const FitResult bound_fit = fit_poses(model, with_arms([&](int d) { return reference.q[d]; }), params, fit);
  // Stiff joints: the model's arm DOFs given a stiffness about their mean angle, the arm markers left
  // out, so that the joints, not markers, hold the arms. A marker within 8 cm of the shoulder's centre
  // (the acromion's) stays: it marks the trunk's shoulder, not the arm's swing.
  ModelSpec stiff_spec = model.spec();
  for (JointSpec& j : stiff_spec.joints)
    for (DofSpec& ds : j.dofs)
      if (const auto d = model.find_dof(ds.name); d && std::find(arm_dofs.begin(), arm_dofs.end(), *d) != arm_dofs.end()) {
        ds.preferred_deg = std::clamp(mean_angle(normal.track, *d) * kDeg, ds.lo_deg, ds.hi_deg);
        ds.stiffness_nm_per_rad = arm_stiffness_nm_per_rad;
      }
  const BodyModel stiff_model = BodyModel::compile(std::move(stiff_spec));
  FitOptions joint_fit = fit;
  joint_fit.markers.clear();
  {
    std::set<int> chosen;  // a chosen marker set stays chosen
    if (!fit.markers.empty())
      for (int mk : select_markers(model, fit.markers)) chosen.insert(mk);
    for (const std::string& label : trial.labels) {
      const auto mk = model.find_marker(label);
      if (!mk) continue;
      const Marker& marker = model.markers()[static_cast<std::size_t>(*mk)];
      if (arm.count(marker.segment)) {
        const auto shoulder = std::find_if(model.joints().begin(), model.joints().end(), [&](const Joint& jt) {
          return jt.child == marker.segment && !arm.count(jt.parent);
        });
        if (shoulder == model.joints().end() || (marker.offset_S - shoulder->anchor_child_S).norm() > 0.08) continue;
      }
      if (fit.markers.empty() || chosen.count(*mk)) joint_fit.markers.push_back(label);
    }
  }
  const FitResult joints_fit = fit_poses(stiff_model, trial, params, joint_fit);

  // The joints of the arms (their child an arm segment), left out of the work without the arms.
  std::vector<bool> arm_joint;
  for (const Joint& jt : model.joints()) arm_joint.push_back(arm.count(jt.child) > 0);
  const double mass = model.total_mass_kg();
  // One walk's inverse dynamics and its measures.
  auto measure = [&](const FitResult& f) {
    const DynamicsResult dyn = dynamics_of(model, params, f.track, filter_hz, support);
    const IdResult& id = dyn.id;
    const EnergeticsResult e = compute_energetics(power_input(id, mass), {});
    StiffArmMeasures m;
    m.positive_work_j_per_kg = e.total_work.positive_j / mass;
    m.absolute_work_j_per_kg = e.total_work.absolute_j / mass;
    double without_arms = 0.0;
    for (std::size_t j = 0; j < e.joint_work.size() && j < arm_joint.size(); ++j)
      if (!arm_joint[j]) without_arms += e.joint_work[j].positive_j;
    m.positive_work_without_arms_j_per_kg = without_arms / mass;
    const double dt = 1.0 / id.rate_hz;
    m.torque_time_integral_nm_s = torque_time_integral(id);
    m.torque_squared_integral = id.tau_nm.squaredNorm() * dt;
    m.free_moment_nm.assign(static_cast<std::size_t>(id.steps()), 0.0);
    for (const Eigen::VectorXd& foot : id.free_moment_nm)
      for (int k = 0; k < id.steps() && k < foot.size(); ++k)
        if (std::isfinite(foot[k])) m.free_moment_nm[static_cast<std::size_t>(k)] += foot[k];
    for (int k = 0; k < id.steps(); ++k) m.time_s.push_back(dyn.track.start_s + k * dt);
    m.free_moment_rms_nm = rms(m.free_moment_nm);
    m.free_moment_peak_nm = peak_abs(m.free_moment_nm);
    m.residual_absolute_work_j = e.residual_work.absolute_j;
    const std::vector<double> h = vertical_angular_momentum(model, dyn.track);
    m.angular_momentum_vertical_rms_kg_m2_s = rms(h);
    m.angular_momentum_vertical_peak_kg_m2_s = peak_abs(h);
    m.mean_vertical_grf_over_weight = id.mean_vertical_grf_over_weight;
    m.residual_saturated_fraction = id.residual_saturated_fraction;
    m.lost_track_frame = id.lost_track_frame;
    return std::make_tuple(m, e, id);
  };
  const auto [a, ea, ida] = measure(normal);
  const auto [b, eb, idb] = measure(stiff_fit);
  const auto [c, ec, idc] = measure(bound_fit);
  const auto [sj, esj, idsj] = measure(joints_fit);
  for (const auto& [name, m] : {std::pair<const char*, const StiffArmMeasures*>{"normal", &a}, {"arms-held", &b}, {"arms-bound", &c},
                                {"stiff-joints", &sj}})
    if (m->lost_track_frame >= 0)
      fail("stiff-arm: the {} walk lost the recording from frame {} with {} support (id.lost_track), so its work is not the walk's and "
           "the experiment gives no number; run it with --support distributed",
           name, m->lost_track_frame, support_name(support));
  StiffArmResult r;
  r.normal = a;
  r.stiff = b;
  r.bound = c;
  r.stiff_joints = sj;
  r.arm_stiffness_nm_per_rad = arm_stiffness_nm_per_rad;
  // How much the arms still swing, and the springs' share of the arm torques.
  auto swing_deg = [&](const PoseTrack& t) {
    double sum = 0.0;
    std::size_t n = 0;
    for (int d : arm_dofs) {
      const double mean = mean_angle(t, d);
      for (const Pose& p : t.poses) sum += (p.q[d] - mean) * (p.q[d] - mean);
      n += t.poses.size();
    }
    return n > 0 ? std::sqrt(sum / static_cast<double>(n)) * kDeg : 0.0;
  };
  r.normal_arm_swing_deg = swing_deg(normal.track);
  r.stiff_joints_arm_swing_deg = swing_deg(joints_fit.track);
  // The model's stiffness does not enter inverse dynamics (its net torques are the motion's), so the
  // walk's own inverse dynamics gives the springs' share.
  r.stiff_joints_spring_share = joint_springs(stiff_model, idsj).spring_share;
  r.mass_kg = mass;
  for (const Joint& jt : model.joints()) r.joint_names.push_back(jt.name);
  r.support = std::string(support_name(support));
  r.positive_work_normal_j = ea.total_work.positive_j;
  r.positive_work_stiff_j = eb.total_work.positive_j;
  r.absolute_work_normal_j = ea.total_work.absolute_j;
  r.absolute_work_stiff_j = eb.total_work.absolute_j;
  r.residual_absolute_work_normal_j = a.residual_absolute_work_j;
  r.residual_absolute_work_stiff_j = b.residual_absolute_work_j;
  for (const Work& j : ea.joint_work) r.positive_work_by_joint_normal_j.push_back(j.positive_j);
  for (const Work& j : eb.joint_work) r.positive_work_by_joint_stiff_j.push_back(j.positive_j);
  for (const Work& j : ec.joint_work) r.bound_positive_work_by_joint_j.push_back(j.positive_j);
  for (const Work& j : esj.joint_work) r.stiff_joints_positive_work_by_joint_j.push_back(j.positive_j);
  r.positive_change_percent = 100.0 * (r.positive_work_stiff_j / r.positive_work_normal_j - 1.0);
  r.absolute_change_percent = 100.0 * (r.absolute_work_stiff_j / r.absolute_work_normal_j - 1.0);
  r.grf_over_weight_normal = a.mean_vertical_grf_over_weight;
  r.grf_over_weight_stiff = b.mean_vertical_grf_over_weight;
  r.residual_saturated_normal = a.residual_saturated_fraction;
  r.residual_saturated_stiff = b.residual_saturated_fraction;
  r.marker_rms_normal_m = normal.marker_rms_m;
  r.marker_rms_stiff_m = stiff_fit.marker_rms_m;
  return r;
}

namespace {

// The measures by their names in the JSON (a contract: issue 23), with their units.
struct MeasureField {
  const char* name;
  const char* unit;
  double StiffArmMeasures::*field;
};
constexpr MeasureField kMeasures[] = {
    {"positive_work_j_per_kg", "J/kg", &StiffArmMeasures::positive_work_j_per_kg},
    {"absolute_work_j_per_kg", "J/kg", &StiffArmMeasures::absolute_work_j_per_kg},
    {"positive_work_without_arms_j_per_kg", "J/kg", &StiffArmMeasures::positive_work_without_arms_j_per_kg},
    {"torque_time_integral_nm_s", "N m s", &StiffArmMeasures::torque_time_integral_nm_s},
    {"torque_squared_integral", "N^2 m^2 s", &StiffArmMeasures::torque_squared_integral},
    {"free_moment_rms_nm", "N m", &StiffArmMeasures::free_moment_rms_nm},
    {"free_moment_peak_nm", "N m", &StiffArmMeasures::free_moment_peak_nm},
    {"residual_absolute_work_j", "J", &StiffArmMeasures::residual_absolute_work_j},
    {"angular_momentum_vertical_rms_kg_m2_s", "kg m^2/s", &StiffArmMeasures::angular_momentum_vertical_rms_kg_m2_s},
    {"angular_momentum_vertical_peak_kg_m2_s", "kg m^2/s", &StiffArmMeasures::angular_momentum_vertical_peak_kg_m2_s},
};

double change_percent(double from, double to) {
  return from != 0.0 ? 100.0 * (to / from - 1.0) : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

nlohmann::json stiff_arm_to_json(const StiffArmResult& r) {
  nlohmann::json normal = nlohmann::json::object(), stiff = nlohmann::json::object(), joints = nlohmann::json::object();
  for (std::size_t j = 0; j < r.joint_names.size(); ++j) {
    normal[r.joint_names[j]] = r.positive_work_by_joint_normal_j[j];
    stiff[r.joint_names[j]] = r.positive_work_by_joint_stiff_j[j];
    if (j < r.stiff_joints_positive_work_by_joint_j.size()) joints[r.joint_names[j]] = r.stiff_joints_positive_work_by_joint_j[j];
  }
  nlohmann::json measures = nlohmann::json::array();
  for (const MeasureField& m : kMeasures)
    measures.push_back({{"name", m.name},
                        {"unit", m.unit},
                        {"normal", r.normal.*m.field},
                        {"stiff", r.stiff.*m.field},
                        {"bound", r.bound.*m.field},
                        {"stiff_joints", r.stiff_joints.*m.field},
                        {"change_percent", finite_or_null(change_percent(r.normal.*m.field, r.stiff.*m.field))},
                        {"bound_change_percent", finite_or_null(change_percent(r.normal.*m.field, r.bound.*m.field))},
                        {"stiff_joints_change_percent", finite_or_null(change_percent(r.normal.*m.field, r.stiff_joints.*m.field))}});
  return {{"experiment", "stiff-arm"},
          {"measures", measures},
          {"followed", r.normal.lost_track_frame < 0 && r.stiff.lost_track_frame < 0 && r.bound.lost_track_frame < 0 &&
                           r.stiff_joints.lost_track_frame < 0},
          {"stiff_joints", {{"arm_stiffness_nm_per_rad", r.arm_stiffness_nm_per_rad},
                            {"arm_swing_rms_deg", r.stiff_joints_arm_swing_deg},
                            {"arm_swing_rms_deg_normal", r.normal_arm_swing_deg},
                            {"spring_share", r.stiff_joints_spring_share}}},
          {"mass_kg", r.mass_kg},
          {"positive_work_normal_j", r.positive_work_normal_j},
          {"positive_work_stiff_j", r.positive_work_stiff_j},
          {"positive_work_change_percent", r.positive_change_percent},
          {"absolute_work_normal_j", r.absolute_work_normal_j},
          {"absolute_work_stiff_j", r.absolute_work_stiff_j},
          {"absolute_work_change_percent", r.absolute_change_percent},
          {"residual_absolute_work_normal_j", r.residual_absolute_work_normal_j},
          {"residual_absolute_work_stiff_j", r.residual_absolute_work_stiff_j},
          {"marker_rms_normal_m", r.marker_rms_normal_m},
          {"marker_rms_stiff_m", r.marker_rms_stiff_m},
          {"support", r.support},
          {"mean_vertical_grf_over_weight_normal", r.grf_over_weight_normal},
          {"mean_vertical_grf_over_weight_stiff", r.grf_over_weight_stiff},
          {"residual_saturated_fraction_normal", r.residual_saturated_normal},
          {"residual_saturated_fraction_stiff", r.residual_saturated_stiff},
          {"lost_track_frame_normal", r.lost_track_frame_normal >= 0 ? nlohmann::json(r.lost_track_frame_normal) : nlohmann::json(nullptr)},
          {"lost_track_frame_stiff", r.lost_track_frame_stiff >= 0 ? nlohmann::json(r.lost_track_frame_stiff) : nlohmann::json(nullptr)},
          {"positive_work_by_joint_normal_j", normal},
          {"positive_work_by_joint_stiff_j", stiff},
          {"positive_work_by_joint_stiff_joints_j", joints}};
}

std::string stiff_arm_svg(const StiffArmResult& r) {
  report::BarChart b{fmt::format("positive joint work: normal walk {:.0f} J, arms held {:.0f} J ({:+.1f}%)", r.positive_work_normal_j,
                                 r.positive_work_stiff_j, r.positive_change_percent),
                     "J",
                     r.joint_names,
                     {"normal", "arms held", "arms bound", "stiff joints"},
                     {r.positive_work_by_joint_normal_j, r.positive_work_by_joint_stiff_j, {}, {}}};
  // The bound and stiff-joint walks' per-joint work are the third and fourth bars where they were
  // computed (NaN: none).
  b.values[2].assign(r.joint_names.size(), std::numeric_limits<double>::quiet_NaN());
  b.values[3] = b.values[2];
  if (r.bound_positive_work_by_joint_j.size() == r.joint_names.size()) b.values[2] = r.bound_positive_work_by_joint_j;
  if (r.stiff_joints_positive_work_by_joint_j.size() == r.joint_names.size()) b.values[3] = r.stiff_joints_positive_work_by_joint_j;
  report::LinePlot f;
  f.title = fmt::format("vertical free moment at the feet: RMS {:.2f} N·m normal, {:.2f} arms held, {:.2f} arms bound, {:.2f} stiff joints",
                        r.normal.free_moment_rms_nm, r.stiff.free_moment_rms_nm, r.bound.free_moment_rms_nm, r.stiff_joints.free_moment_rms_nm);
  f.x_label = "time (s)";
  f.y_label = "free moment (N·m)";
  f.series = {report::Series("normal", r.normal.time_s, r.normal.free_moment_nm, "", "#1f77b4"),
              report::Series("arms held", r.stiff.time_s, r.stiff.free_moment_nm, "", "#d62728"),
              report::Series("arms bound", r.bound.time_s, r.bound.free_moment_nm, "dashed", "#2ca02c"),
              report::Series("stiff joints", r.stiff_joints.time_s, r.stiff_joints.free_moment_nm, "", "#9467bd")};
  // One file, one root: the bars above the curves.
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"1200\" height=\"680\" viewBox=\"0 0 1200 680\">\n<g>" +
         report::svg_bar_chart(b, 1200, 360) + "</g>\n<g transform=\"translate(0,360)\">" + report::svg_line_plot(f, 1200, 320) +
         "</g>\n</svg>";
}

StiffnessResult run_stiffness(const BodyModel& model, const MarkerData& trial, const Params& params, const FitOptions& fit,
                              const std::vector<std::string>& dof_prefixes, const std::vector<double>& stiffness_nm_per_rad, double filter_hz,
                              Support support) {
  if (stiffness_nm_per_rad.empty()) fail("stiffness: give at least one stiffness (N m/rad)");
  for (double k : stiffness_nm_per_rad)
    if (!std::isfinite(k) || k < 0.0) fail("stiffness: {} is not a stiffness (a number of N m/rad, 0 or more)", k);
  StiffnessResult r;
  r.support = std::string(support_name(support));
  for (const Dof& d : model.dofs())
    for (const std::string& prefix : dof_prefixes)
      if (d.name.starts_with(prefix)) {
        r.dofs.push_back(d.name);
        break;
      }
  if (r.dofs.empty()) fail("stiffness: no DOF of model '{}' starts with any of the given names; e.g. knee_flexion,ankle_dorsiflexion", model.name());
  const FitResult f = fit_poses(model, trial, params, fit);
  const DynamicsResult dyn = dynamics_of(model, params, f.track, filter_hz, support);
  if (dyn.id.lost_track_frame >= 0)
    fail("stiffness: the walk lost the recording from frame {} with {} support (id.lost_track); the experiment gives no number",
         dyn.id.lost_track_frame, support_name(support));
  r.positive_work_j = compute_energetics(power_input(dyn.id, model.total_mass_kg()), {}).total_work.positive_j;
  const JointSpringOptions options;
  r.alpha_per_rad = options.alpha_per_rad;
  for (double k : stiffness_nm_per_rad) {
    ModelSpec spec = model.spec();
    for (JointSpec& j : spec.joints)
      for (DofSpec& d : j.dofs)
        if (std::find(r.dofs.begin(), r.dofs.end(), d.name) != r.dofs.end()) d.stiffness_nm_per_rad = k;
    const BodyModel stiff = BodyModel::compile(std::move(spec));
    const JointSpringResult js = joint_springs(stiff, dyn.id, options);
    r.net_torque_time_nm_s = js.net_torque_time_nm_s;
    r.rows.push_back({k, js.muscle_torque_time_nm_s, js.cocontraction_torque_time_nm_s, js.spring_share, js.spring_net_work_j,
                      js.spring_positive_work_j});
  }
  return r;
}

nlohmann::json stiffness_to_json(const StiffnessResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const StiffnessRow& row : r.rows)
    rows.push_back({{"stiffness_nm_per_rad", row.stiffness_nm_per_rad},
                    {"muscle_torque_time_nm_s", row.muscle_torque_time_nm_s},
                    {"cocontraction_torque_time_nm_s", row.cocontraction_torque_time_nm_s},
                    {"cost_change_percent", change_percent(r.net_torque_time_nm_s, row.muscle_torque_time_nm_s)},
                    {"spring_share", row.spring_share},
                    {"spring_net_work_j", row.spring_net_work_j},
                    {"spring_positive_work_j", row.spring_positive_work_j}});
  return {{"experiment", "stiffness"},
          {"support", r.support},
          {"dofs", r.dofs},
          {"alpha_per_rad", r.alpha_per_rad},
          {"net_torque_time_nm_s", r.net_torque_time_nm_s},
          {"positive_work_j", r.positive_work_j},
          {"rows", rows}};
}

std::string stiffness_svg(const StiffnessResult& r) {
  report::LinePlot p;
  p.title = fmt::format("muscle torque-time integral against joint stiffness (co-contraction, alpha {:g}/rad) on {} DOFs", r.alpha_per_rad,
                        r.dofs.size());
  p.x_label = "stiffness (N·m/rad)";
  p.y_label = "torque-time integral (N·m·s)";
  std::vector<double> k, muscle, net;
  for (const StiffnessRow& row : r.rows) {
    k.push_back(row.stiffness_nm_per_rad);
    muscle.push_back(row.muscle_torque_time_nm_s);
    net.push_back(r.net_torque_time_nm_s);
  }
  p.series = {report::Series("muscles (net torque and co-contraction)", k, muscle, "", "#d62728"),
              report::Series("net torque alone", k, net, "dashed", "#1f77b4")};
  return report::svg_line_plot(p, 900, 360);
}

std::string stiffness_text(const StiffnessResult& r, const std::string& trial) {
  std::string out = fmt::format("stiffness experiment on {} ({} support; springs on {} DOFs about their preferred angles; alpha {:g}/rad):\n",
                                trial, r.support, r.dofs.size(), r.alpha_per_rad);
  out += fmt::format("  net torque-time integral {:.1f} N·m·s and positive joint work {:.1f} J at every stiffness\n", r.net_torque_time_nm_s,
                     r.positive_work_j);
  out += fmt::format("  {:>14} {:>16} {:>9} {:>16} {:>13} {:>14}\n", "k (N·m/rad)", "muscles (N·m·s)", "change", "co-contraction", "spring share",
                     "spring work (J)");
  for (const StiffnessRow& row : r.rows)
    out += fmt::format("  {:>14g} {:>16.1f} {:>+8.1f}% {:>16.1f} {:>13.3f} {:>14.2f}\n", row.stiffness_nm_per_rad, row.muscle_torque_time_nm_s,
                       change_percent(r.net_torque_time_nm_s, row.muscle_torque_time_nm_s), row.cocontraction_torque_time_nm_s,
                       row.spring_share, row.spring_net_work_j);
  return out;
}

WeightShiftResult run_weight_shift(const BodyModel& model, const Trial& trial, const Params& params, const FitOptions& fit, double filter_hz,
                                   Support support) {
  if (!stands_on_floor(support))
    fail("weight-shift: the support must stand on the floor (distributed or contact) for the feet to share the weight, not {}",
         support_name(support));
  if (trial.force_plates.empty())
    fail("weight-shift: {} has no force plates to compare the feet's forces with; give a trial recorded on plates, or hdm synth --motion "
         "weight-shift's trial (its known forces are its plates)",
         trial.source_path.empty() ? std::string("the trial") : trial.source_path);
  const FitResult f = fit_poses(model, trial.markers, params, fit);
  DynamicsOptions o;
  o.id.support = support;
  o.id.step_check_every = 0;
  o.filter_hz = filter_hz;
  o.replay = false;
  o.plates = trial_plates(trial);
  o.events = trial.events;
  const DynamicsResult dyn = run_dynamics(model, params, f.track, o);
  const IdResult& id = dyn.id;
  if (id.lost_track_frame >= 0)
    fail("weight-shift: the dynamics lost the recording from frame {} with {} support (id.lost_track); the feet's forces after that are "
         "not the subject's",
         id.lost_track_frame, support_name(support));
  if (!dyn.plate_comparison) fail("weight-shift: no plate sample carried the feet (over 20 N) to compare with");
  WeightShiftResult r;
  r.support = std::string(support_name(support));
  r.frames = f.frames();
  r.weight_n = id.weight_n;
  r.comparison = *dyn.plate_comparison;
  r.residual_force_rms_n = id.residual_force_rms_n;
  r.mean_vertical_grf_over_weight = id.mean_vertical_grf_over_weight;
  r.residual_torque_rms_nm = id.residual_torque_rms_nm;
  if (id.residual_torque_W.rows() > 0) r.residual_torque_peak_nm = id.residual_torque_W.rowwise().norm().maxCoeff();
  for (int k = 0; k < id.steps(); ++k) r.time_s.push_back(dyn.track.start_s + k / id.rate_hz);
  r.foot_names = id.foot_names;
  for (std::size_t foot = 0; foot < id.grf_W.size(); ++foot) {
    std::vector<double> est, meas;
    for (int k = 0; k < id.steps(); ++k) {
      est.push_back(id.grf_W[foot](k, 2));
      meas.push_back(foot < r.comparison.measured_vertical_n.size() && k < r.comparison.measured_vertical_n[foot].size()
                         ? r.comparison.measured_vertical_n[foot][k]
                         : std::numeric_limits<double>::quiet_NaN());
    }
    r.estimated_vertical_n.push_back(std::move(est));
    r.measured_vertical_n.push_back(std::move(meas));
  }
  if (r.measured_vertical_n.size() == 2) {
    double lo = 1.0, hi = 0.0;
    for (std::size_t k = 0; k < r.measured_vertical_n[0].size(); ++k) {
      const double a = r.measured_vertical_n[0][k], b = r.measured_vertical_n[1][k];
      if (!std::isfinite(a) || !std::isfinite(b) || a + b < 0.5 * r.weight_n) continue;
      lo = std::min(lo, a / (a + b));
      hi = std::max(hi, a / (a + b));
    }
    r.measured_share_range = std::max(0.0, hi - lo);
  }
  return r;
}

nlohmann::json weight_shift_to_json(const WeightShiftResult& r) {
  return {{"experiment", "weight-shift"},
          {"support", r.support},
          {"frames", r.frames},
          {"weight_n", r.weight_n},
          {"per_foot_vertical_rmse_n", r.comparison.vertical_rmse_n},
          {"per_foot_vertical_rmse_over_weight", r.comparison.vertical_rmse_over_weight},
          {"vertical_r", r.comparison.vertical_r},
          {"floor_rmse_over_weight", r.comparison.floor_rmse_over_weight},
          {"samples", r.comparison.samples},
          {"measured_share_range", r.measured_share_range},
          {"residual_torque_rms_nm", r.residual_torque_rms_nm},
          {"residual_torque_peak_nm", r.residual_torque_peak_nm},
          {"residual_force_rms_n", r.residual_force_rms_n},
          {"mean_vertical_grf_over_weight", r.mean_vertical_grf_over_weight}};
}

std::string weight_shift_svg(const WeightShiftResult& r) {
  report::LinePlot p;
  p.title = fmt::format("vertical force per foot: estimated from the markers ({} support) against the plates; RMSE {:.1f}% of body weight, r {:.3f}",
                        r.support, 100.0 * r.comparison.vertical_rmse_over_weight, r.comparison.vertical_r);
  p.x_label = "time (s)";
  p.y_label = "vertical force (N)";
  const char* colours[] = {"#d62728", "#2ca02c"};
  for (std::size_t f = 0; f < r.estimated_vertical_n.size(); ++f) {
    const std::string name = f < r.foot_names.size() ? r.foot_names[f] : fmt::format("foot {}", f + 1);
    p.series.emplace_back(name + ", estimated", r.time_s, r.estimated_vertical_n[f], "", colours[f % 2]);
    p.series.emplace_back(name + ", plates", r.time_s, r.measured_vertical_n[f], "dashed", colours[f % 2]);
  }
  return report::svg_line_plot(p, 1200, 360);
}

std::string weight_shift_text(const WeightShiftResult& r, const std::string& trial) {
  std::string out = fmt::format("weight-shift experiment on {} ({} frames, {} support):\n", trial, r.frames, r.support);
  out += fmt::format("  the plates: the right foot's share of the weight ranged over {:.0f}% of it\n", 100.0 * r.measured_share_range);
  out += fmt::format("  per-foot vertical force against the plates: RMSE {:.1f} N = {:.1f}% of body weight, r {:.3f} (the recording's "
                     "floor, the best split of the same total: {:.1f}%) over {} samples\n",
                     r.comparison.vertical_rmse_n, 100.0 * r.comparison.vertical_rmse_over_weight, r.comparison.vertical_r,
                     100.0 * r.comparison.floor_rmse_over_weight, r.comparison.samples);
  out += fmt::format("  pelvis residual: moment RMS {:.1f} N·m, peak {:.1f} N·m (the paper held it under 30 N·m); force RMS {:.1f} N\n",
                     r.residual_torque_rms_nm, r.residual_torque_peak_nm, r.residual_force_rms_n);
  out += fmt::format("  mean vertical ground force / weight {:.3f}\n", r.mean_vertical_grf_over_weight);
  return out;
}

std::vector<ReachTarget> default_reach_targets() {
  return {{0.45, 1.1, 0.0}, {0.45, 0.5, 0.0}, {0.45, 1.6, 0.0}, {0.7, 1.1, 0.0},
          {1.0, 1.1, 0.0},  {1.0, 0.6, 0.0},  {1.0, 1.5, 0.0},  {1.15, 1.1, 0.0}};
}

ReachingResult run_reaching(const BodyModel& model, const Params& params, const FitOptions& fit, const std::vector<ReachTarget>& targets,
                            double filter_hz, Support support) {
  if (targets.empty()) fail("reaching: give at least one target");
  if (support == Support::MeasuredForces) fail("reaching: support must be contact, distributed or residual (the reaches have no plates)");
  ReachingResult r;
  r.support = std::string(support_name(support));
  r.mass_kg = model.total_mass_kg();
  for (const ReachTarget& t : targets) {
    ReachOptions o;
    o.target = t;
    const ReachPlan plan = reach_plan(model, o);
    ReachingRow row;
    row.name = t.side_m != 0.0 ? fmt::format("{:g}:{:g}:{:g}", t.forward_m, t.height_m, t.side_m) : fmt::format("{:g}:{:g}", t.forward_m, t.height_m);
    row.target = t;
    row.step_m = plan.step_m;
    row.hand_error_m = plan.hand_error_m;
    row.seconds = plan.track.frames() / plan.track.rate_hz;
    const FitResult f = fit_poses(model, markers_from_poses(model, plan.track), params, fit);
    const DynamicsResult dyn = dynamics_of(model, params, f.track, filter_hz, support);
    if (dyn.id.lost_track_frame >= 0)
      fail("reaching: the reach to {} lost the recording from frame {} with {} support (id.lost_track); the experiment gives no number",
           row.name, dyn.id.lost_track_frame, support_name(support));
    row.marker_rms_m = f.marker_rms_m;
    row.torque_time_integral_nm_s = torque_time_integral(dyn.id);
    row.positive_work_j = compute_energetics(power_input(dyn.id, r.mass_kg), {}).total_work.positive_j;
    row.mean_vertical_grf_over_weight = dyn.id.mean_vertical_grf_over_weight;
    row.residual_force_rms_n = dyn.id.residual_force_rms_n;
    row.residual_torque_rms_nm = dyn.id.residual_torque_rms_nm;
    row.torque_time_integral_truth_nm_s = torque_time_integral(dynamics_of(model, params, plan.track, filter_hz, support).id);
    r.rows.push_back(row);
  }
  // The ranking.
  double cheapest = std::numeric_limits<double>::infinity(), dearest_no_step = 0.0, cheapest_step = std::numeric_limits<double>::infinity();
  bool any_step = false, any_flat = false;
  for (const ReachingRow& row : r.rows) {
    if (row.step_m > 0.0) {
      any_step = true;
      cheapest_step = std::min(cheapest_step, row.torque_time_integral_nm_s);
    } else {
      any_flat = true;
      dearest_no_step = std::max(dearest_no_step, row.torque_time_integral_nm_s);
      if (row.torque_time_integral_nm_s < cheapest) {
        cheapest = row.torque_time_integral_nm_s;
        r.cheapest = row.name;
      }
    }
  }
  r.steps_cost_more = any_step && any_flat && cheapest_step > dearest_no_step;
  // Per height and side: the cost in order of distance.
  r.cost_grows_with_distance = true;
  int pairs = 0;
  for (const ReachingRow& a : r.rows)
    for (const ReachingRow& b : r.rows)
      if (a.target.height_m == b.target.height_m && a.target.side_m == b.target.side_m && a.target.forward_m < b.target.forward_m) {
        ++pairs;
        if (!(b.torque_time_integral_nm_s > a.torque_time_integral_nm_s)) r.cost_grows_with_distance = false;
      }
  if (pairs == 0) r.cost_grows_with_distance = false;
  return r;
}

nlohmann::json reaching_to_json(const ReachingResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const ReachingRow& row : r.rows)
    rows.push_back({{"name", row.name},
                    {"forward_m", row.target.forward_m},
                    {"height_m", row.target.height_m},
                    {"side_m", row.target.side_m},
                    {"step_m", row.step_m},
                    {"torque_time_integral_nm_s", row.torque_time_integral_nm_s},
                    {"torque_time_integral_truth_nm_s", row.torque_time_integral_truth_nm_s},
                    {"positive_work_j", row.positive_work_j},
                    {"hand_error_m", row.hand_error_m},
                    {"marker_rms_m", row.marker_rms_m},
                    {"mean_vertical_grf_over_weight", row.mean_vertical_grf_over_weight},
                    {"residual_force_rms_n", row.residual_force_rms_n},
                    {"residual_torque_rms_nm", row.residual_torque_rms_nm},
                    {"seconds", row.seconds}});
  return {{"experiment", "reaching"},
          {"support", r.support},
          {"mass_kg", r.mass_kg},
          {"targets", rows},
          {"cheapest", r.cheapest},
          {"steps_cost_more", r.steps_cost_more},
          {"cost_grows_with_distance", r.cost_grows_with_distance}};
}

std::string reaching_svg(const ReachingResult& r) {
  std::vector<std::string> names;
  std::vector<double> cost, work;
  for (const ReachingRow& row : r.rows) {
    names.push_back(row.step_m > 0.0 ? fmt::format("{} (step {:.2f} m)", row.name, row.step_m) : row.name);
    cost.push_back(row.torque_time_integral_nm_s);
    work.push_back(row.positive_work_j);
  }
  report::BarChart b{fmt::format("reaching cost per target (forward:height, m): cheapest {}, steps dearer: {}", r.cheapest,
                                 r.steps_cost_more ? "yes" : "no"),
                     "N m s / J", names, {"torque-time integral (N m s)", "positive work (J)"}, {cost, work}};
  return report::svg_bar_chart(b, 1200, 380);
}

std::string reaching_text(const ReachingResult& r) {
  std::string out = fmt::format("reaching experiment ({} support, {:.1f} kg): the right hand to each target and back\n", r.support, r.mass_kg);
  out += fmt::format("  {:<14} {:>8} {:>18} {:>14} {:>12} {:>10} {:>10}\n", "target", "step m", "torque-time N m s", "(true poses)",
                     "+work J", "hand mm", "GRF/W");
  for (const ReachingRow& row : r.rows)
    out += fmt::format("  {:<14} {:>8.2f} {:>18.1f} {:>14.1f} {:>12.1f} {:>10.1f} {:>10.3f}\n", row.name, row.step_m,
                       row.torque_time_integral_nm_s, row.torque_time_integral_truth_nm_s, row.positive_work_j, row.hand_error_m * 1e3,
                       row.mean_vertical_grf_over_weight);
  out += fmt::format("  cheapest without a step: {}; every reach with a step dearer than every one without: {}; the cost grows with "
                     "the distance at each height: {}\n",
                     r.cheapest, r.steps_cost_more ? "yes" : "no", r.cost_grows_with_distance ? "yes" : "no");
  return out;
}

BodyModel calibrated_body(const ModelSpec& start, const Trial& trial, const Params& params, std::optional<double> mass_kg,
                          std::optional<double> height_m, const FitOptions& fit) {
  CalibrationOptions co;
  co.mass_kg = choose_body_mass(mass_kg, trial, nullptr, params.world.gravity_m_s2.norm()).mass_kg;
  co.height_m = height_m;
  co.fit = fit;
  return BodyModel::compile(calibrate_subject(start, trial.markers, nullptr, params, co).spec);
}

void write_experiment(OutputFolder& out, const std::string& name, const nlohmann::json& summary, const std::string& svg) {
  write_text_file(out.path(name + ".json"), summary.dump(2) + "\n");
  write_text_file(out.path(name + ".svg"), svg + "\n");
}

void write_experiment(const std::string& dir, const std::string& name, const nlohmann::json& summary, const std::string& svg) {
  OutputFolder out(dir, {});
  write_experiment(out, name, summary, svg);
  out.commit();
}

std::string noise_text(const NoiseResult& r, const std::string& trial, int seeds) {
  std::string out = fmt::format("noise experiment on {} ({} frames, {} seeds per level); truth: mean |torque| {:.2f} N·m\n", trial,
                                r.frames, seeds, r.truth_torque_mean_abs_nm);
  out += "  sigma (mm)   angle error (rad)   torque error (N·m)   marker RMS (mm)   completed\n";
  for (const NoiseRow& row : r.rows) {
    out += fmt::format("  {:9.1f}   {:17.4f}   {:18.3f}   {:15.2f}   {}/{}\n", row.sigma_mm, row.angle_error_rad, row.torque_error_nm,
                       row.marker_rms_m * 1e3, row.completed, row.runs);
    for (const NoiseRow::Failure& f : row.failures) out += fmt::format("    seed {} failed: {}\n", f.seed, f.error);
  }
  return out;
}

std::string stiff_arm_text(const StiffArmResult& r, const std::string& trial) {
  std::string out = fmt::format("stiff-arm experiment on {} ({} support, {:.1f} kg; every walk followed to the end):\n", trial, r.support,
                                r.mass_kg);
  out += fmt::format("  {:<40} {:>12} {:>12} {:>9} {:>12} {:>9} {:>12} {:>9}\n", "measure", "normal", "arms held", "change", "arms bound",
                     "change", "stiff joints", "change");
  for (const MeasureField& m : kMeasures) {
    const double a = r.normal.*m.field, b = r.stiff.*m.field, c = r.bound.*m.field, d = r.stiff_joints.*m.field;
    out += fmt::format("  {:<40} {:>12.4g} {:>12.4g} {:>+8.1f}% {:>12.4g} {:>+8.1f}% {:>12.4g} {:>+8.1f}%   {}\n", m.name, a, b,
                       change_percent(a, b), c, change_percent(a, c), d, change_percent(a, d), m.unit);
  }
  out += fmt::format("  stiff joints ({:g} N m/rad on the arm DOFs, arm markers left out): arm swing RMS {:.1f} deg (normal walk {:.1f}); "
                     "the springs carry {:.0f}% of the arm torques (RMS)\n",
                     r.arm_stiffness_nm_per_rad, r.stiff_joints_arm_swing_deg, r.normal_arm_swing_deg, 100.0 * r.stiff_joints_spring_share);
  if (r.support == "contact")
    out += fmt::format(
        "  feet: mean vertical force / weight {:.3f} normal, {:.3f} arms held; residual at its limit {:.1f}% / {:.1f}% of steps\n",
        r.grf_over_weight_normal, r.grf_over_weight_stiff, 100.0 * r.residual_saturated_normal, 100.0 * r.residual_saturated_stiff);
  return out;
}

std::string reduced_markers_text(const ReducedMarkersResult& r, const std::string& trial, const std::string& markers) {
  const bool prior = r.prior_mode != ReducedPrior::kNone;
  std::string out = fmt::format("reduced markers on {}: {} of {} markers ({}); marker RMS {:.2f} mm (all) / {:.2f} mm (reduced)\n", trial,
                                r.markers_reduced, r.markers_full, markers, r.marker_rms_full_m * 1e3, r.marker_rms_reduced_m * 1e3);
  if (prior)
    out += fmt::format("  pose prior: {} ({} components), judged on {} frames\n", prior_mode_name(r.prior_mode), r.prior_components,
                       r.evaluated_frames);
  for (const ReducedMarkersCase& c : r.cases) {
    out += fmt::format("  {} ({} markers): mean per-DOF angle RMS difference {:.2f} deg, knees {:.2f} deg without the prior", c.name,
                       c.markers.size(), c.mean_rad * kDeg, c.knee_rad * kDeg);
    if (prior) out += fmt::format("; {:.2f} deg, knees {:.2f} deg with it", c.mean_with_prior_rad * kDeg, c.knee_with_prior_rad * kDeg);
    out += "\n";
  }
  out += prior ? "  per DOF (deg), without / with the prior:\n" : "  per DOF (deg):\n";
  const ReducedMarkersCase& c = r.cases.front();
  for (std::size_t i = 0; i < r.dof_names.size(); ++i) {
    out += fmt::format("  {:<24} {:6.2f}", r.dof_names[i], c.rms_difference_rad[i] * kDeg);
    if (prior) out += fmt::format(" / {:6.2f}", c.rms_difference_with_prior_rad[i] * kDeg);
    out += "\n";
  }
  return out;
}

}  // namespace hdm
