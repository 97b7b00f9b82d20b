#include "hdm/calibrate/calibrate.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <limits>
#include <numbers>
#include <set>
#include <thread>

#include "hdm/calibrate/joint_centres.h"
#include "hdm/calibrate/segment_scaling.h"
#include "hdm/core/error.h"
#include "hdm/model/body_model.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/kinematics.h"

namespace hdm {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kPoseDim = 6;              // root position and rotation increment, before the DOF
constexpr double kLimitMargin = 0.1;     // rad beyond a joint's range before the size update penalises it
constexpr double kUnseenDofSigma = 1.0;  // rad: how loosely each frame's angles are tied to the pose fit's

// Runs body(h, begin, end) for the two halves h = 0, 1 of frames [0, n), on two threads when
// threads > 1. Each half sums into its own accumulators and the caller adds them in a fixed order, so
// the answer is the same bit for bit with one thread or two.
template <class Body>
void for_both_halves(int threads, std::size_t n, Body&& body) {
  const std::size_t mid = n / 2;
  auto half = [&](std::size_t h) { h == 0 ? body(std::size_t{0}, std::size_t{0}, mid) : body(std::size_t{1}, mid, n); };
  if (threads <= 1) {
    half(0);
    half(1);
    return;
  }
  std::exception_ptr failed;
  std::thread second([&] {
    try {
      half(1);
    } catch (...) {
      failed = std::current_exception();
    }
  });
  try {
    half(0);
  } catch (...) {
    second.join();
    throw;
  }
  second.join();
  if (failed) std::rethrow_exception(failed);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

// Vertical extent of the markers, median over frames: a size measure that needs no model.
double marker_height_extent(const MarkerData& md) {
  std::vector<double> extents;
  const int step = std::max(1, md.frames() / 50);
  for (int f = 0; f < md.frames(); f += step) {
    double lo = 1e300, hi = -1e300;
    int n = 0;
    for (int m = 0; m < md.markers(); ++m) {
      if (!md.valid(f, m)) continue;
      lo = std::min(lo, md.at(f, m).z());
      hi = std::max(hi, md.at(f, m).z());
      ++n;
    }
    if (n >= md.markers() / 2 && n >= 3) extents.push_back(hi - lo);
  }
  return median(extents);
}

// One frame of the joint least-squares problem.
constexpr double kSymmetrySigmaM = 0.01;   // how far mirrored markers may stray from each other's mirror image,
                                           // and midline markers from the midline, before it costs
constexpr double kSoleSigmaM = 0.005;  // how far a standing foot's sole may sit off the floor before it costs

struct Frame {
  const MarkerData* trial = nullptr;
  int trial_frame = 0;
  Pose pose;
  std::vector<int> markers;     // model markers tied in this frame
  std::vector<int> columns;     // their trial columns
  // Static trials: per DOF, 1 / static_pose_sigma_rad where the angle is pulled toward the preferred
  // pose, 0 on the joints of an arm the frame holds out (a T- or A-pose); empty: no pull.
  Eigen::VectorXd prior_w;
  Eigen::VectorXd start_q;      // the pose fit's angles: DOF no marker sees stay near them
  // Sole points of a foot standing still in this frame: (segment, body-local point, its height above
  // the floor when it touches: the radius of the shape around it). Pins how each foot's frame is turned,
  // which the foot markers alone leave open.
  struct Sole {
    int segment;
    Vec3 point_S;
    double touch_height_m;
  };
  std::vector<Sole> soles;
  // Joint centres located by the marker set's rules in this (static) frame: the model joint's centre
  // (its anchor on the parent, in world) is drawn toward target_W within sigma_m.
  struct Centre {
    int rule;  // index into BodyModel::joint_centres()
    int joint;
    Vec3 target_W;
    double sigma_m;
  };
  std::vector<Centre> centres;
};

// The marker set's symmetry, read from the template: pairs (left, right) whose template offsets mirror
// each other (x -> -x) on mirrored segments ("_l"/"_r") or on the same midline segment, and midline
// markers (template x = 0 on a segment without a side). A calibration that keeps them symmetric keeps
// each segment's frame where the markers' anatomy puts it (the pelvis frame square to its ASIS and PSIS
// markers, the trunk's on its midline), instead of turned against them at no cost to the fit.
struct MarkerSymmetry {
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> midline;
};

MarkerSymmetry marker_symmetry(const BodyModel& model, const std::vector<Vec3>& templ) {
  MarkerSymmetry out;
  const auto& mk = model.markers();
  auto seg_name = [&](int m) -> const std::string& { return model.segments()[static_cast<std::size_t>(mk[static_cast<std::size_t>(m)].segment)].name; };
  auto sided = [](const std::string& n) { return n.ends_with("_l") || n.ends_with("_r"); };
  constexpr double kTol = 1e-6;
  for (int a = 0; a < static_cast<int>(mk.size()); ++a) {
    const std::string& sa = seg_name(a);
    const Vec3& ta = templ[static_cast<std::size_t>(a)];
    if (!sided(sa) && std::abs(ta.x()) < kTol) {
      out.midline.push_back(a);
      continue;
    }
    // a is the left one: on an "_l" segment, or left of the midline of an unsided one.
    const bool left = sided(sa) ? sa.ends_with("_l") : ta.x() < 0;
    if (!left) continue;
    const std::string mirror = sided(sa) ? sa.substr(0, sa.size() - 1) + "r" : sa;
    for (int b = 0; b < static_cast<int>(mk.size()); ++b) {
      if (b == a || seg_name(b) != mirror) continue;
      const Vec3& tb = templ[static_cast<std::size_t>(b)];
      if (std::abs(ta.x() + tb.x()) < kTol && std::abs(ta.y() - tb.y()) < kTol && std::abs(ta.z() - tb.z()) < kTol) {
        out.pairs.emplace_back(a, b);
        break;
      }
    }
  }
  return out;
}

class SizeFit {
 public:
  // `overall` is the body's overall size factor: each segment's factors are pulled toward it and kept
  // within [proportion_min, proportion_max] times it.
  SizeFit(const BodyModel& model, const SegmentScaling& scaling, std::vector<Frame>& frames, Eigen::VectorXd& scales,
          std::vector<Vec3>& offsets, const std::vector<Vec3>& template_offsets, double overall, const CalibrationOptions& o)
      : model_(model),
        scaling_(scaling),
        frames_(frames),
        s_(scales),
        offsets_(offsets),
        template_(template_offsets),
        o_(o),
        overall_(overall),
        lo_(overall * o.proportion_min),
        hi_(overall * o.proportion_max),
        symmetry_(marker_symmetry(model, template_offsets)) {
    ns_ = scaling.size();
    nm_ = static_cast<int>(model.markers().size());
    nsh_ = ns_ + 3 * nm_;
    nq_ = kPoseDim + model.dof_count();
  }

  struct Outcome {
    int iterations = 0;
    double cost_start = 0.0;
    double cost = 0.0;
    bool converged = false;
  };

  // Runs Levenberg-Marquardt on poses, sizes and offsets together.
  Outcome run() {
    double lambda = 1e-3;
    double cost = total_cost(s_, offsets_, nullptr);
    Outcome out;
    out.cost_start = cost;
    for (int it = 0; it < o_.max_lm_iterations; ++it) {
      out.iterations = it + 1;
      // Normal equations, frames eliminated (Schur complement on the shared parameters).
      const std::size_t nf = frames_.size();
      std::array<Eigen::MatrixXd, 2> Hss_half;
      std::array<Eigen::VectorXd, 2> gs_half;
      std::vector<Eigen::MatrixXd> Hpp(nf), Hps(nf);
      std::vector<Eigen::VectorXd> gp(nf);
      JointAnchors anchors;
      scaling_.anchors(s_, anchors);
      for_both_halves(o_.threads, nf, [&](std::size_t h, std::size_t begin, std::size_t end) {
        Hss_half[h] = Eigen::MatrixXd::Zero(nsh_, nsh_);
        gs_half[h] = Eigen::VectorXd::Zero(nsh_);
        for (std::size_t f = begin; f < end; ++f) linearize(frames_[f], anchors, Hpp[f], Hps[f], gp[f], Hss_half[h], gs_half[h]);
      });
      Eigen::MatrixXd Hss = Hss_half[0] + Hss_half[1];
      Eigen::VectorXd gs = gs_half[0] + gs_half[1];
      add_priors(Hss, gs);

      bool improved = false;
      for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
        Eigen::MatrixXd S = Hss;
        Eigen::VectorXd b = -gs;
        S.diagonal() += lambda * (Hss.diagonal().array() + 1e-9).matrix();
        std::vector<Eigen::LLT<Eigen::MatrixXd>> inv(nf);  // of Hpp + damping, per frame
        std::vector<Eigen::VectorXd> y(nf);                // (Hpp + damping)^-1 gp
        std::array<Eigen::MatrixXd, 2> S_half;             // each half's - sum Hps^T A^-1 Hps (lower triangle)
        std::array<Eigen::VectorXd, 2> b_half;
        for_both_halves(o_.threads, nf, [&](std::size_t h, std::size_t begin, std::size_t end) {
          S_half[h] = Eigen::MatrixXd::Zero(nsh_, nsh_);
          b_half[h] = Eigen::VectorXd::Zero(nsh_);
          for (std::size_t f = begin; f < end; ++f) {
            Eigen::MatrixXd A = Hpp[f];
            A.diagonal() += lambda * (Hpp[f].diagonal().array() + 1e-9).matrix();
            inv[f].compute(A);
            y[f] = inv[f].solve(gp[f]);
            // S -= Hps^T A^-1 Hps as a symmetric rank update with Z = L^-1 Hps (half the work of the product).
            const Eigen::MatrixXd Z = inv[f].matrixL().solve(Hps[f]);
            S_half[h].selfadjointView<Eigen::Lower>().rankUpdate(Z.transpose(), -1.0);
            b_half[h].noalias() += Hps[f].transpose() * y[f];
          }
        });
        S += S_half[0] + S_half[1];
        b += b_half[0] + b_half[1];
        S.triangularView<Eigen::StrictlyUpper>() = S.transpose();
        const Eigen::VectorXd ds = S.ldlt().solve(b);
        if (!ds.allFinite()) {
          lambda *= 10;
          continue;
        }
        // Trial parameters.
        Eigen::VectorXd s_new = s_ + ds.head(ns_);
        for (int k = 0; k < ns_; ++k) s_new[k] = std::clamp(s_new[k], lo_, hi_);
        std::vector<Vec3> off_new = offsets_;
        for (int m = 0; m < nm_; ++m) off_new[static_cast<std::size_t>(m)] += ds.segment<3>(ns_ + 3 * m);
        std::vector<Pose> poses_new(nf);
        for_both_halves(o_.threads, nf, [&](std::size_t, std::size_t begin, std::size_t end) {
          for (std::size_t f = begin; f < end; ++f) {
            const Eigen::VectorXd dp = -(y[f] + inv[f].solve(Hps[f] * ds));
            poses_new[f] = perturbed(frames_[f].pose, dp);
          }
        });
        const double new_cost = total_cost(s_new, off_new, &poses_new);
        if (new_cost < cost) {
          improved = true;
          const double rel = (cost - new_cost) / std::max(cost, 1e-300);
          cost = new_cost;
          s_ = s_new;
          offsets_ = off_new;
          for (std::size_t f = 0; f < frames_.size(); ++f) frames_[f].pose = poses_new[f];
          lambda = std::max(lambda / 3, 1e-9);
          out.cost = cost;
          if (rel < 1e-4) {
            out.converged = true;
            return out;
          }
        } else {
          lambda *= 5;
        }
      }
      if (!improved) {
        out.converged = true;  // no step lowers the cost: a minimum
        break;
      }
    }
    out.cost = cost;
    return out;
  }

  // Each source's part of the gradient of the cost over the size factors (half of it, J^T r) at the
  // current solution, one row per source: the model's markers (their residuals and their pull toward
  // the template), then each joint-centre rule (`rules` of them), then the standing feet. At a solution
  // the gradients over poses and offsets vanish, so these rows, with the prior toward the overall
  // size, are what holds each factor where it is: at a bound, the rows that push outward.
  Eigen::MatrixXd size_gradient_by_source(int rules) const {
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(nm_ + rules + 1, ns_);
    JointAnchors anchors;
    scaling_.anchors(s_, anchors);
    SegmentPoses sp;
    Eigen::VectorXd r;
    Eigen::MatrixXd Jm;
    const double w = 1.0 / o_.marker_sigma_m;
    for (const Frame& fr : frames_) {
      residuals(fr, anchors, fr.pose, offsets_, r, sp);
      for (std::size_t i = 0; i < fr.markers.size(); ++i) {
        const int m = fr.markers[i];
        marker_jacobian(model_, scaling_, anchors, sp, fr.pose, m, offsets_[static_cast<std::size_t>(m)], Jm);
        G.row(m) += (w * Jm.rightCols(ns_).transpose() * r.segment<3>(3 * static_cast<Eigen::Index>(i))).transpose();
      }
      const int nsole = static_cast<int>(fr.soles.size());
      const Eigen::Index row0 = r.size() - nsole - 3 * static_cast<Eigen::Index>(fr.centres.size());
      for (int i = 0; i < nsole; ++i) {
        const auto& so = fr.soles[static_cast<std::size_t>(i)];
        point_jacobian(model_, scaling_, anchors, sp, fr.pose, so.segment, so.point_S, Jm);
        G.row(nm_ + rules) += Jm.row(2).tail(ns_) * (r[row0 + i] / kSoleSigmaM);
      }
      for (std::size_t i = 0; i < fr.centres.size(); ++i) {
        const auto& c = fr.centres[i];
        joint_centre_jacobian(model_, scaling_, anchors, sp, fr.pose, c.joint, Jm);
        G.row(nm_ + c.rule) +=
            (Jm.rightCols(ns_).transpose() * r.segment<3>(row0 + nsole + 3 * static_cast<Eigen::Index>(i)) / c.sigma_m).transpose();
      }
    }
    const double wo = 1.0 / o_.offset_prior_m;
    for (int m = 0; m < nm_; ++m) {
      const int seg = model_.markers()[static_cast<std::size_t>(m)].segment;
      const Vec3 rr = wo * (offsets_[static_cast<std::size_t>(m)] - scaled_template(m, s_));
      for (int a = 0; a < 3; ++a) {
        const int k = scaling_.parameter_index(seg, a);
        if (k >= 0) G(m, k) -= wo * template_[static_cast<std::size_t>(m)][a] * rr[a];
      }
    }
    return G;
  }

  double marker_rms() const {
    JointAnchors anchors;
    scaling_.anchors(s_, anchors);
    double s2 = 0.0;
    long n = 0;
    SegmentPoses sp;
    for (const Frame& fr : frames_) {
      forward_kinematics(model_, anchors, fr.pose, sp);
      for (std::size_t i = 0; i < fr.markers.size(); ++i) {
        s2 += (marker_point(sp, fr.markers[i], offsets_) - fr.trial->at(fr.trial_frame, fr.columns[i])).squaredNorm();
        ++n;
      }
    }
    return n ? std::sqrt(s2 / n) : 0.0;
  }

 private:
  Vec3 marker_point(const SegmentPoses& sp, int marker, const std::vector<Vec3>& offsets) const {
    const auto seg = static_cast<std::size_t>(model_.markers()[static_cast<std::size_t>(marker)].segment);
    return sp.p_W[seg] + sp.R_W[seg] * offsets[static_cast<std::size_t>(marker)];
  }

  // A joint's centre in world: its anchor on the parent segment.
  Vec3 joint_centre_W(const SegmentPoses& sp, const JointAnchors& anchors, int joint) const {
    const auto parent = static_cast<std::size_t>(model_.joints()[static_cast<std::size_t>(joint)].parent);
    return sp.p_W[parent] + sp.R_W[parent] * anchors.parent_S[static_cast<std::size_t>(joint)];
  }

  Pose perturbed(const Pose& p, const Eigen::VectorXd& d) const {
    Pose out = p;
    out.root_position_W += d.segment<3>(0);
    out.root_orientation_W = Quat(exp_so3(d.segment<3>(3)) * p.root_orientation_W.toRotationMatrix()).normalized();
    out.q += d.tail(model_.dof_count());
    return out;
  }

  // Residuals of one frame: markers (3 each, weighted) then limit penalties (one per DOF).
  void residuals(const Frame& fr, const JointAnchors& anchors, const Pose& pose, const std::vector<Vec3>& offsets, Eigen::VectorXd& r,
                 SegmentPoses& sp) const {
    forward_kinematics(model_, anchors, pose, sp);
    const int nmk = static_cast<int>(fr.markers.size());
    const int nd = model_.dof_count();
    const int nsole = static_cast<int>(fr.soles.size());
    const int ncen = static_cast<int>(fr.centres.size());
    const int nprior = fr.prior_w.size() > 0 ? nd : 0;
    r.resize(3 * nmk + 2 * nd + nprior + nsole + 3 * ncen);
    const int sole_row = 3 * nmk + 2 * nd + nprior;
    for (int i = 0; i < nsole; ++i) {
      const auto& so = fr.soles[static_cast<std::size_t>(i)];
      const auto seg = static_cast<std::size_t>(so.segment);
      r[sole_row + i] = ((sp.p_W[seg] + sp.R_W[seg] * so.point_S).z() - so.touch_height_m) / kSoleSigmaM;
    }
    for (int i = 0; i < ncen; ++i) {
      const auto& c = fr.centres[static_cast<std::size_t>(i)];
      r.segment<3>(sole_row + nsole + 3 * i) = (joint_centre_W(sp, anchors, c.joint) - c.target_W) / c.sigma_m;
    }
    const double w = 1.0 / o_.marker_sigma_m;
    for (int i = 0; i < nmk; ++i)
      r.segment<3>(3 * i) = w * (marker_point(sp, fr.markers[static_cast<std::size_t>(i)], offsets) -
                                 fr.trial->at(fr.trial_frame, fr.columns[static_cast<std::size_t>(i)]));
    for (int d = 0; d < model_.dof_count(); ++d) {
      const Dof& dof = model_.dofs()[static_cast<std::size_t>(d)];
      const double q = pose.q[d];
      // Only clearly impossible angles cost: a pose sitting at its stop (a straight knee) must not meet a
      // kink in the cost at every step.
      const double lo = dof.lo_rad - kLimitMargin, hi = dof.hi_rad + kLimitMargin;
      const double excess = q < lo ? q - lo : (q > hi ? q - hi : 0.0);
      r[3 * nmk + d] = excess / o_.limit_sigma_rad;
      // A static trial stands in the neutral pose: that settles how each segment's frame is turned,
      // which the markers alone leave open (a turn of the frame and the opposite joint angle look alike).
      // A DOF that no marker sees in this frame (a wrist without hand markers) would leave the frame's
      // system singular: a weak pull to where the pose fit put it keeps it defined.
      r[3 * nmk + nd + d] = (q - fr.start_q[d]) / kUnseenDofSigma;
      if (nprior > 0) r[3 * nmk + 2 * nd + d] = (q - dof.preferred_rad) * fr.prior_w[d];
    }
  }

  void linearize(const Frame& fr, const JointAnchors& anchors, Eigen::MatrixXd& Hpp, Eigen::MatrixXd& Hps, Eigen::VectorXd& gp,
                 Eigen::MatrixXd& Hss, Eigen::VectorXd& gs) const {
    SegmentPoses sp;
    Eigen::VectorXd r0;
    residuals(fr, anchors, fr.pose, offsets_, r0, sp);
    const int nmk = static_cast<int>(fr.markers.size());
    const int nd = model_.dof_count();
    const int nm3 = 3 * nmk;
    // The Jacobian is sparse: a marker's rows touch the pose, the size factors and that marker's own
    // offset (w R of its segment); the penalty rows are diagonal in the angles and touch nothing shared.
    // The normal equations are assembled block by block rather than from dense products.
    Eigen::MatrixXd Jpm(nm3, nq_);                        // marker rows over the pose
    Eigen::MatrixXd Jsm(nm3, ns_);                        // marker rows over the size factors
    std::vector<Mat3> Wo(static_cast<std::size_t>(nmk));  // marker rows over the own offset
    const double w = 1.0 / o_.marker_sigma_m;
    Eigen::MatrixXd Jm;
    for (int i = 0; i < nmk; ++i) {
      const int m = fr.markers[static_cast<std::size_t>(i)];
      marker_jacobian(model_, scaling_, anchors, sp, fr.pose, m, offsets_[static_cast<std::size_t>(m)], Jm);
      Jpm.middleRows(3 * i, 3) = w * Jm.leftCols(nq_);
      Jsm.middleRows(3 * i, 3) = w * Jm.rightCols(ns_);
      const auto seg = static_cast<std::size_t>(model_.markers()[static_cast<std::size_t>(m)].segment);
      Wo[static_cast<std::size_t>(i)] = w * sp.R_W[seg];
    }
    const auto rm = r0.head(nm3);
    Hpp.noalias() = Jpm.transpose() * Jpm;
    gp.noalias() = Jpm.transpose() * rm;
    // Penalty rows (diagonal in the angles).
    for (int d = 0; d < nd; ++d) {
      const Dof& dof = model_.dofs()[static_cast<std::size_t>(d)];
      const double q = fr.pose.q[d];
      const int col = kPoseDim + d;
      auto add = [&](Eigen::Index row, double coef) {
        Hpp(col, col) += coef * coef;
        gp[col] += coef * r0[row];
      };
      if (q < dof.lo_rad - kLimitMargin || q > dof.hi_rad + kLimitMargin) add(nm3 + d, 1.0 / o_.limit_sigma_rad);
      add(nm3 + nd + d, 1.0 / kUnseenDofSigma);
      if (fr.prior_w.size() > 0 && fr.prior_w[d] > 0) add(nm3 + 2 * nd + d, fr.prior_w[d]);
    }
    // Rows over the pose and the size factors only: sole heights, then joint centres.
    const int nsole = static_cast<int>(fr.soles.size());
    const int nx = nsole + 3 * static_cast<int>(fr.centres.size());
    Eigen::MatrixXd Jpf(nx, nq_), Jsf(nx, ns_);
    Eigen::VectorXd rf(nx);
    if (nx > 0) {
      for (int i = 0; i < nsole; ++i) {
        const auto& so = fr.soles[static_cast<std::size_t>(i)];
        point_jacobian(model_, scaling_, anchors, sp, fr.pose, so.segment, so.point_S, Jm);
        Jpf.row(i) = Jm.row(2).head(nq_) / kSoleSigmaM;
        Jsf.row(i) = Jm.row(2).tail(ns_) / kSoleSigmaM;
      }
      for (std::size_t i = 0; i < fr.centres.size(); ++i) {
        const auto& c = fr.centres[i];
        joint_centre_jacobian(model_, scaling_, anchors, sp, fr.pose, c.joint, Jm);
        Jpf.middleRows(nsole + 3 * static_cast<Eigen::Index>(i), 3) = Jm.leftCols(nq_) / c.sigma_m;
        Jsf.middleRows(nsole + 3 * static_cast<Eigen::Index>(i), 3) = Jm.rightCols(ns_) / c.sigma_m;
      }
      rf = r0.tail(nx);
      Hpp.noalias() += Jpf.transpose() * Jpf;
      gp.noalias() += Jpf.transpose() * rf;
    }
    Hps = Eigen::MatrixXd::Zero(nq_, nsh_);
    Hps.leftCols(ns_).noalias() = Jpm.transpose() * Jsm;
    if (nx > 0) {
      Hps.leftCols(ns_).noalias() += Jpf.transpose() * Jsf;
      Hss.topLeftCorner(ns_, ns_).noalias() += Jsf.transpose() * Jsf;
      gs.head(ns_).noalias() += Jsf.transpose() * rf;
    }
    Hss.topLeftCorner(ns_, ns_).noalias() += Jsm.transpose() * Jsm;
    gs.head(ns_).noalias() += Jsm.transpose() * rm;
    for (int i = 0; i < nmk; ++i) {
      const int oc = ns_ + 3 * fr.markers[static_cast<std::size_t>(i)];
      const Mat3& W = Wo[static_cast<std::size_t>(i)];
      Hps.middleCols(oc, 3).noalias() += Jpm.middleRows(3 * i, 3).transpose() * W;
      const Eigen::MatrixXd so = Jsm.middleRows(3 * i, 3).transpose() * W;  // ns x 3
      Hss.block(0, oc, ns_, 3) += so;
      Hss.block(oc, 0, 3, ns_) += so.transpose();
      Hss.block<3, 3>(oc, oc) += W.transpose() * W;
      gs.segment<3>(oc) += W.transpose() * r0.segment<3>(3 * i);
    }
  }

  // Priors: size factors near 1, and each marker offset near its template scaled with its segment, so
  // that growing a segment carries its template markers along (hip centres widen with the pelvis
  // markers, as regression rules for joint centres have it).
  Vec3 scaled_template(int m, const Eigen::VectorXd& s) const {
    const int seg = model_.markers()[static_cast<std::size_t>(m)].segment;
    return template_[static_cast<std::size_t>(m)].cwiseProduct(scaling_.segment_factors(seg, s));
  }

  // Residuals of the symmetry prior: w (M offset_left - offset_right) per pair, M = diag(-1, 1, 1), and
  // w x per midline marker.
  void add_symmetry(Eigen::MatrixXd& Hss, Eigen::VectorXd& gs) const {
    const double w = 1.0 / kSymmetrySigmaM;
    const Vec3 M(-1.0, 1.0, 1.0);
    for (const auto& [a, b] : symmetry_.pairs) {
      const Vec3 r = w * (M.cwiseProduct(offsets_[static_cast<std::size_t>(a)]) - offsets_[static_cast<std::size_t>(b)]);
      const int oa = ns_ + 3 * a, ob = ns_ + 3 * b;
      for (int k = 0; k < 3; ++k) {
        Hss(oa + k, oa + k) += w * w;
        Hss(ob + k, ob + k) += w * w;
        Hss(oa + k, ob + k) -= w * w * M[k];
        Hss(ob + k, oa + k) -= w * w * M[k];
        gs[oa + k] += w * M[k] * r[k];
        gs[ob + k] -= w * r[k];
      }
    }
    for (int m : symmetry_.midline) {
      const int ox = ns_ + 3 * m;
      Hss(ox, ox) += w * w;
      gs[ox] += w * w * offsets_[static_cast<std::size_t>(m)].x();
    }
  }

  double symmetry_cost(const std::vector<Vec3>& offsets) const {
    const Vec3 M(-1.0, 1.0, 1.0);
    double c = 0.0;
    for (const auto& [a, b] : symmetry_.pairs)
      c += (M.cwiseProduct(offsets[static_cast<std::size_t>(a)]) - offsets[static_cast<std::size_t>(b)]).squaredNorm();
    for (int m : symmetry_.midline) c += offsets[static_cast<std::size_t>(m)].x() * offsets[static_cast<std::size_t>(m)].x();
    return c / (kSymmetrySigmaM * kSymmetrySigmaM);
  }

  void add_priors(Eigen::MatrixXd& Hss, Eigen::VectorXd& gs) const {
    add_symmetry(Hss, gs);
    const double ws = 1.0 / (o_.scale_prior * o_.scale_prior);
    for (int k = 0; k < ns_; ++k) {
      Hss(k, k) += ws;
      gs[k] += ws * (s_[k] - overall_);
    }
    const double w = 1.0 / o_.offset_prior_m;
    for (int m = 0; m < nm_; ++m) {
      const int seg = model_.markers()[static_cast<std::size_t>(m)].segment;
      const Vec3 r = w * (offsets_[static_cast<std::size_t>(m)] - scaled_template(m, s_));
      // Row a: +w on offset component a, -w * template_a on the scale of axis a (if that axis scales).
      const int oc = ns_ + 3 * m;
      for (int a = 0; a < 3; ++a) {
        Hss(oc + a, oc + a) += w * w;
        gs[oc + a] += w * r[a];
        const int k = scaling_.parameter_index(seg, a);
        if (k < 0) continue;
        const double js = -w * template_[static_cast<std::size_t>(m)][a];
        Hss(k, k) += js * js;
        Hss(k, oc + a) += js * w;
        Hss(oc + a, k) += js * w;
        gs[k] += js * r[a];
      }
    }
  }

  double total_cost(const Eigen::VectorXd& s, const std::vector<Vec3>& offsets, const std::vector<Pose>* poses) const {
    JointAnchors anchors;
    scaling_.anchors(s, anchors);
    std::array<double, 2> half{0.0, 0.0};
    for_both_halves(o_.threads, frames_.size(), [&](std::size_t h, std::size_t begin, std::size_t end) {
      SegmentPoses sp;
      Eigen::VectorXd r;
      for (std::size_t f = begin; f < end; ++f) {
        residuals(frames_[f], anchors, poses ? (*poses)[f] : frames_[f].pose, offsets, r, sp);
        half[h] += r.squaredNorm();
      }
    });
    double c = half[0] + half[1];
    for (int k = 0; k < ns_; ++k) c += std::pow((s[k] - overall_) / o_.scale_prior, 2);
    for (int m = 0; m < nm_; ++m)
      c += (offsets[static_cast<std::size_t>(m)] - scaled_template(m, s)).squaredNorm() / (o_.offset_prior_m * o_.offset_prior_m);
    return c + symmetry_cost(offsets);
  }

  const BodyModel& model_;
  const SegmentScaling& scaling_;
  std::vector<Frame>& frames_;
  Eigen::VectorXd& s_;
  std::vector<Vec3>& offsets_;
  const std::vector<Vec3>& template_;
  const CalibrationOptions& o_;
  double overall_ = 1.0, lo_ = 0.0, hi_ = 0.0;
  MarkerSymmetry symmetry_;
  int ns_ = 0, nm_ = 0, nsh_ = 0, nq_ = 0;
};

// Frames spread evenly over a fit, with their fitted poses and tied markers.
// A foot stands in frame f when its lowest point is within 1.5 cm of the floor (z = 0, where pose
// fitting's contact put it) and it moves slower than 0.3 m/s; its shapes' bottom points then go in.
void add_soles(const BodyModel& model, const FitResult& fit, int f, Frame& fr) {
  if (fit.frames() < 3 || model.contact_groups().empty()) return;
  const int f0 = std::max(0, f - 1), f1 = std::min(fit.frames() - 1, f + 1);
  const SegmentPoses a = forward_kinematics(model, fit.track.poses[static_cast<std::size_t>(f0)]);
  const SegmentPoses b = forward_kinematics(model, fit.track.poses[static_cast<std::size_t>(f1)]);
  const SegmentPoses c = forward_kinematics(model, fit.track.poses[static_cast<std::size_t>(f)]);
  for (int g = 0; g < static_cast<int>(model.contact_groups().size()); ++g) {
    const ContactGroup& grp = model.contact_groups()[static_cast<std::size_t>(g)];
    const double low = lowest_contact_point(model, c, g).point_W.z();
    const auto first = static_cast<std::size_t>(grp.segments.front());
    const double speed = (b.p_W[first] - a.p_W[first]).norm() * fit.track.rate_hz / std::max(1, f1 - f0);
    if (!(low < 0.015 && speed < 0.3)) continue;
    for (int s : grp.segments) {
      const Segment& seg = model.segments()[static_cast<std::size_t>(s)];
      switch (seg.shape.type) {
        case ShapeType::kSphere:
          fr.soles.push_back({s, Vec3::Zero(), seg.shape.radius_m});
          break;
        case ShapeType::kCapsule: {
          const Vec3 h = Vec3::Unit(seg.shape.axis) * (seg.shape.length_m / 2);
          fr.soles.push_back({s, h, seg.shape.radius_m});
          fr.soles.push_back({s, -h, seg.shape.radius_m});
          break;
        }
        case ShapeType::kBox:
          break;  // a box sole would need its lowest corner per frame; left out
      }
    }
  }
}

void collect_frames(const BodyModel& model, const FitResult& fit, const MarkerData& trial, int count, double pose_prior_rad,
                    std::vector<Frame>& out, bool with_soles = false) {
  if (fit.frames() == 0 || count <= 0) return;
  const int n = std::min(count, fit.frames());
  for (int k = 0; k < n; ++k) {
    const int f = n == 1 ? 0 : static_cast<int>(std::lround(static_cast<double>(k) * (fit.frames() - 1) / (n - 1)));
    Frame fr;
    fr.trial = &trial;
    fr.trial_frame = fit.track.first_frame + f;
    fr.pose = fit.track.poses[static_cast<std::size_t>(f)];
    fr.start_q = fr.pose.q;
    if (pose_prior_rad > 0) fr.prior_w = Eigen::VectorXd::Constant(model.dof_count(), 1.0 / pose_prior_rad);
    for (int i = 0; i < fit.markers(); ++i) {
      if (std::isnan(fit.marker_distance_m(f, i))) continue;  // released in this frame
      fr.markers.push_back(fit.model_marker[static_cast<std::size_t>(i)]);
      fr.columns.push_back(fit.trial_marker[static_cast<std::size_t>(i)]);
    }
    if (with_soles) add_soles(model, fit, f, fr);
    if (fr.markers.size() >= 3) out.push_back(std::move(fr));
  }
}

// A static trial need not hold its arms in the neutral pose: in a T- or A-pose they are out to the
// side. The limbs that may be posed so are the chains hanging from a joint at the side of their parent
// (its centre off the mid-plane, x != 0) that carry no foot (no contact segment): the arms, from the
// clavicles down. In a static frame whose pose fit swings one of a limb's segments more than
// `free_angle_rad` away from its direction in the neutral pose (seen from the segment the limb hangs
// from; a swing, so a segment turned about its own long axis, which the markers cannot tell from an
// offset, does not count), the limb's angles are fitted freely there, without the pull toward
// neutral: pulled to neutral, the arms would meet their markers only by bending the trunk and
// collars instead. The trunk and the legs keep the pull.
struct Limb {
  int base_segment = -1;        // the segment it hangs from
  std::vector<int> joints;      // its joints, the first one at the side of base_segment
  std::vector<int> segments;    // the segments with a joint below them, and
  std::vector<Vec3> axes_S;     // the direction from their joint centre to the next (segment frame)
};

std::vector<Limb> side_limbs(const BodyModel& model) {
  std::vector<Limb> out;
  for (std::size_t j = 0; j < model.joints().size(); ++j) {
    const Joint& jt = model.joints()[j];
    if (std::abs(jt.anchor_parent_S.x()) < 1e-6) continue;
    // The parent must itself be on the mid-line chain (not inside another side limb).
    const int pj = model.segments()[static_cast<std::size_t>(jt.parent)].parent_joint;
    if (pj >= 0 && std::abs(model.joints()[static_cast<std::size_t>(pj)].anchor_parent_S.x()) > 1e-6) continue;
    Limb limb;
    limb.base_segment = jt.parent;
    bool foot = false;
    std::vector<int> todo{static_cast<int>(j)};
    while (!todo.empty()) {
      const int k = todo.back();
      todo.pop_back();
      limb.joints.push_back(k);
      const Joint& c = model.joints()[static_cast<std::size_t>(k)];
      const Segment& seg = model.segments()[static_cast<std::size_t>(c.child)];
      foot = foot || seg.contact_group >= 0;
      for (int n : seg.child_joints) {
        todo.push_back(n);
        const Vec3 d = model.joints()[static_cast<std::size_t>(n)].anchor_parent_S - c.anchor_child_S;
        if (d.norm() > 1e-6) {
          limb.segments.push_back(c.child);
          limb.axes_S.push_back(d.normalized());
        }
      }
    }
    if (!foot && !limb.segments.empty()) out.push_back(std::move(limb));
  }
  return out;
}

void release_posed_limbs(const BodyModel& model, const std::vector<Limb>& limbs, double free_angle_rad, Frame& fr,
                         std::set<std::string>& released) {
  if (fr.prior_w.size() == 0 || limbs.empty()) return;
  const SegmentPoses sp = forward_kinematics(model, fr.pose);
  for (const Limb& limb : limbs) {
    const Mat3& R_base = sp.R_W[static_cast<std::size_t>(limb.base_segment)];
    double swing = 0.0;
    for (std::size_t i = 0; i < limb.segments.size(); ++i) {
      const Vec3 u = limb.axes_S[i];
      const Vec3 now = R_base.transpose() * sp.R_W[static_cast<std::size_t>(limb.segments[i])] * u;
      swing = std::max(swing, std::acos(std::clamp(now.dot(u), -1.0, 1.0)));
    }
    if (swing <= free_angle_rad) continue;
    for (int j : limb.joints) {
      const Joint& jt = model.joints()[static_cast<std::size_t>(j)];
      for (int k = 0; k < jt.dof_count; ++k) fr.prior_w[jt.first_dof + k] = 0.0;
      released.insert(jt.name);
    }
  }
}

// The joint centres the model's rules locate in this static frame.
void add_joint_centres(const BodyModel& model, const MarkerData& trial, Frame& fr) {
  const auto& rules = model.joint_centres();
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const auto p = locate_joint_centre(rules[i], trial, fr.trial_frame);
    if (!p) continue;
    fr.centres.push_back({static_cast<int>(i), rules[i].joint, *p, rules[i].sigma_m});
  }
}

// "knee_r (midpoint of R.Knee.Lat, R.Knee.Med)"
std::string describe_rule(const BodyModel& model, const JointCentre& c) {
  return fmt::format("{} ({} of {})", model.joints()[static_cast<std::size_t>(c.joint)].name, to_string(c.rule), fmt::join(c.markers, ", "));
}

}  // namespace

void marker_jacobian(const BodyModel& model, const SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                     const Pose& pose, int marker, const Vec3& offset_S, Eigen::MatrixXd& J) {
  point_jacobian(model, scaling, anchors, sp, pose, model.markers()[static_cast<std::size_t>(marker)].segment, offset_S, J);
}

void point_jacobian(const BodyModel& model, const SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                    const Pose& pose, int segment, const Vec3& offset_S, Eigen::MatrixXd& J) {
  const int nq = kPoseDim + model.dof_count();
  J.setZero(3, nq + scaling.size());
  const auto seg = static_cast<std::size_t>(segment);
  const Vec3 p = sp.p_W[seg] + sp.R_W[seg] * offset_S;
  const auto root = static_cast<std::size_t>(model.root_segment());
  J.block<3, 3>(0, 0) = Mat3::Identity();
  J.block<3, 3>(0, 3) = -skew(p - sp.p_W[root]);  // d/d(delta) of exp([delta]) R_root: delta x (p - p_root)
  // Walk from the marker's segment up to the root.
  for (int j = model.segments()[seg].parent_joint; j >= 0;) {
    const Joint& jt = model.joints()[static_cast<std::size_t>(j)];
    const auto parent = static_cast<std::size_t>(jt.parent), child = static_cast<std::size_t>(jt.child);
    const Vec3 centre = sp.p_W[child] + sp.R_W[child] * anchors.child_S[static_cast<std::size_t>(j)];
    const Mat3 A = joint_rate_axes(model, jt, pose.q.data() + jt.first_dof);
    for (int k = 0; k < jt.dof_count; ++k) J.col(kPoseDim + jt.first_dof + k) = (sp.R_W[parent] * A.col(k)).cross(p - centre);
    // Size factors: p depends on R_P a_parent - R_C a_child of every joint on the way.
    const Vec3& a0p = model.joints()[static_cast<std::size_t>(j)].anchor_parent_S;
    const Vec3& a0c = model.joints()[static_cast<std::size_t>(j)].anchor_child_S;
    for (int a = 0; a < 3; ++a) {
      const int kp = scaling.parameter_index(jt.parent, a);
      if (kp >= 0) J.col(nq + kp) += sp.R_W[parent].col(a) * a0p[a];
      const int kc = scaling.parameter_index(jt.child, a);
      if (kc >= 0) J.col(nq + kc) -= sp.R_W[child].col(a) * a0c[a];
    }
    j = model.segments()[parent].parent_joint;
  }
}

void joint_centre_jacobian(const BodyModel& model, const SegmentScaling& scaling, const JointAnchors& anchors, const SegmentPoses& sp,
                           const Pose& pose, int joint, Eigen::MatrixXd& J) {
  // The centre is the anchor on the parent segment, which grows with the parent's own factors too.
  const Joint& jt = model.joints()[static_cast<std::size_t>(joint)];
  point_jacobian(model, scaling, anchors, sp, pose, jt.parent, anchors.parent_S[static_cast<std::size_t>(joint)], J);
  const int nq = kPoseDim + model.dof_count();
  for (int a = 0; a < 3; ++a) {
    const int k = scaling.parameter_index(jt.parent, a);
    if (k >= 0) J.col(nq + k) += sp.R_W[static_cast<std::size_t>(jt.parent)].col(a) * jt.anchor_parent_S[a];
  }
}

std::vector<Vec3> update_marker_offsets(const BodyModel& model, const FitResult& fit, const MarkerData& trial) {
  std::vector<Vec3> offsets;
  for (const Marker& m : model.markers()) offsets.push_back(m.offset_S);
  SegmentPoses sp;
  std::vector<std::array<std::vector<double>, 3>> samples(model.markers().size());
  for (int f = 0; f < fit.frames(); ++f) {
    forward_kinematics(model, fit.track.poses[static_cast<std::size_t>(f)], sp);
    for (int i = 0; i < fit.markers(); ++i) {
      if (std::isnan(fit.marker_distance_m(f, i))) continue;
      const int mi = fit.model_marker[static_cast<std::size_t>(i)];
      const auto seg = static_cast<std::size_t>(model.markers()[static_cast<std::size_t>(mi)].segment);
      const Vec3 local =
          sp.R_W[seg].transpose() * (trial.at(fit.track.first_frame + f, fit.trial_marker[static_cast<std::size_t>(i)]) - sp.p_W[seg]);
      for (int a = 0; a < 3; ++a) samples[static_cast<std::size_t>(mi)][static_cast<std::size_t>(a)].push_back(local[a]);
    }
  }
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (!samples[i][0].empty()) offsets[i] = Vec3(median(samples[i][0]), median(samples[i][1]), median(samples[i][2]));
  return offsets;
}

CalibrationResult calibrate_subject(const ModelSpec& start, const MarkerData& motion, const MarkerData* static_trial, const Params& params,
                                    const CalibrationOptions& o, const std::function<void(int, int, const std::string&)>& progress) {
  const auto t0 = Clock::now();
  CalibrationResult r;
  r.diagnostics.set_strict(o.fit.strict);
  if (o.frames < 3) fail("calibration: use at least 3 movement frames per update, got {}", o.frames);
  if (!(o.scale_min > 0.0 && o.scale_min < 1.0 && o.scale_max > 1.0))
    fail("calibration: scale range [{}, {}] must contain 1", o.scale_min, o.scale_max);
  if (!(o.proportion_min > 0.0 && o.proportion_min < 1.0 && o.proportion_max > 1.0))
    fail("calibration: proportion range [{}, {}] must contain 1", o.proportion_min, o.proportion_max);
  ModelSpec base_spec = start;
  base_spec.subject.mass_kg.reset();  // shapes only: the subject's mass goes on every round's model (subject_spec)
  const BodyModel base = BodyModel::compile(base_spec);
  const SegmentScaling scaling(base, o.symmetric);

  // Starting point: the start model as given, fitted once for the "before" figure and the fallback
  // at the end. Nothing else waits for it: with two threads it runs on the second core beside the
  // first size guess's fit.
  if (progress) progress(0, o.max_rounds, "fitting the starting model");
  std::future<FitResult> start_job = std::async(o.threads > 1 ? std::launch::async : std::launch::deferred,
                                                [&] { return fit_poses(base, motion, params, o.fit); });
  r.segment_lengths_m_start = segment_lengths_m(base);

  // Uniform first guess of the size from the markers' vertical extent (or the given height).
  const auto model_markers = marker_positions(base, forward_kinematics(base, reference_pose(base)));
  double model_extent = 0.0;
  {
    double lo = 1e300, hi = -1e300;
    for (const Vec3& p : model_markers) {
      lo = std::min(lo, p.z());
      hi = std::max(hi, p.z());
    }
    model_extent = hi - lo;
  }
  double s0 = 1.0;
  if (o.height_m) {
    s0 = *o.height_m / base.reference_height_m();
  } else {
    const double extent = marker_height_extent(static_trial ? *static_trial : motion);
    if (std::isfinite(extent) && model_extent > 0) s0 = extent / model_extent;
  }
  s0 = std::clamp(s0, o.scale_min, o.scale_max);
  Eigen::VectorXd s = Eigen::VectorXd::Constant(scaling.size(), s0);
  std::vector<Vec3> templ, offsets;
  for (const Marker& m : base.markers()) {
    templ.push_back(m.offset_S);
    offsets.push_back(m.offset_S.cwiseProduct(scaling.segment_factors(m.segment, s)));
  }

  // Every round's model carries the subject's mass and height, so the best round's pose fit is the
  // final model's and need not be run again.
  auto subject_spec = [&](const Eigen::VectorXd& sizes, const std::vector<Vec3>& offs) {
    ModelSpec spec = scaling.apply(sizes, offs);
    spec.subject = start.subject;
    if (o.mass_kg) spec.subject.mass_kg = o.mass_kg;
    if (o.height_m) spec.subject.height_m = o.height_m;
    return spec;
  };
  // Rounds: update from the current pose fit, then fit again with the updated model; keep the best.
  if (progress) progress(0, o.max_rounds, "pose fitting with the first size guess");
  BodyModel model = BodyModel::compile(subject_spec(s, offsets));
  FitResult fit = fit_poses(model, motion, params, o.fit);
  const FitResult start_fit = start_job.get();
  r.marker_rms_m_start = start_fit.marker_rms_m;
  double best = fit.marker_rms_m;
  r.rms_by_round_m.push_back(best);
  Eigen::VectorXd best_s = s;
  std::vector<Vec3> best_offsets = offsets;
  FitResult best_fit = fit;
  Eigen::MatrixXd best_pulls;          // the best round's size gradient by source (size_gradient_by_source)
  std::set<std::string> held_away;     // joints of the limbs a static frame holds away from neutral
  const std::vector<Limb> limbs = side_limbs(base);

  for (int round = 1; round <= o.max_rounds; ++round) {
    // Anchor update, then the joint size/offset/pose update.
    offsets = update_marker_offsets(model, fit, motion);
    model = BodyModel::compile(subject_spec(s, offsets));
    std::vector<Frame> frames;
    collect_frames(model, fit, motion, o.frames, 0.0, frames, o.fit.contacts && o.sole_floor);
    FitResult static_fit;
    if (static_trial) {
      static_fit = fit_poses(model, *static_trial, params, o.fit);
      const std::size_t first_static = frames.size();
      collect_frames(model, static_fit, *static_trial, o.static_frames, o.static_pose_sigma_rad, frames, o.fit.contacts && o.sole_floor);
      for (std::size_t f = first_static; f < frames.size(); ++f) {
        release_posed_limbs(base, limbs, o.static_free_angle_rad, frames[f], held_away);
        if (o.joint_centres) add_joint_centres(base, *static_trial, frames[f]);
      }
    }
    if (progress) progress(round, o.max_rounds, fmt::format("round {}: sizes and offsets from {} frames", round, frames.size()));
    const auto t_lm = std::chrono::steady_clock::now();
    SizeFit size_fit(base, scaling, frames, s, offsets, templ, s0, o);
    const SizeFit::Outcome lm = size_fit.run();
    const Eigen::MatrixXd pulls = size_fit.size_gradient_by_source(static_cast<int>(base.joint_centres().size()));
    const double lm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_lm).count();
    r.diagnostics.info("size_update",
                       fmt::format("round {}: size and offset update over {} frames, {} iterations, cost {:.4g} -> {:.4g}{}, "
                                   "marker RMS there {:.2f} mm, {:.2f} s",
                                   round, frames.size(), lm.iterations, lm.cost_start, lm.cost, lm.converged ? "" : " (iteration limit)",
                                   size_fit.marker_rms() * 1e3, lm_s));
    if (progress) progress(round, o.max_rounds, fmt::format("round {}: pose fitting", round));
    model = BodyModel::compile(subject_spec(s, offsets));
    fit = fit_poses(model, motion, params, o.fit);
    r.rms_by_round_m.push_back(fit.marker_rms_m);
    r.iterations = round;
    if (!(fit.marker_rms_m < best)) break;  // no better: keep the previous round
    const bool small_gain = (best - fit.marker_rms_m) < o.improvement * best;
    best = fit.marker_rms_m;
    best_s = s;
    best_offsets = offsets;
    best_fit = fit;
    best_pulls = pulls;
    if (small_gain) break;
  }
  // A calibration never hands back a model that fits worse than the one it started from (a start that
  // already is the subject, as for a synthetic trial made with it): when the start's fit comes within
  // 2x of the best round, the start is fitted again with the subject's mass and height (the first fit
  // was made without them, and the fit's physics feels the mass) and kept if it beats every round.
  if (start_fit.marker_rms_m < 2.0 * best) {
    const Eigen::VectorXd ones = Eigen::VectorXd::Ones(scaling.size());
    FitResult start_dense = fit_poses(BodyModel::compile(subject_spec(ones, templ)), motion, params, o.fit);
    if (start_dense.marker_rms_m < best) {
      r.diagnostics.info("calibration_kept_start",
                         fmt::format("the starting model fits better ({:.2f} mm) than every calibrated round ({:.2f} mm): kept",
                                     start_dense.marker_rms_m * 1e3, best * 1e3));
      best = start_dense.marker_rms_m;
      best_s = ones;
      best_offsets = templ;
      best_fit = std::move(start_dense);
      best_pulls.resize(0, 0);
    }
  }
  // The final model: the best round, with the subject's mass.
  ModelSpec out = subject_spec(best_s, best_offsets);
  if (!out.subject.mass_kg)
    r.diagnostics.warn("mass_from_volume", "no body mass given (--mass KG): segment masses follow the fitted shapes at their densities");
  else {
    // A given mass against the fitted body's volume at tissue density: a factor outside 0.6-1.6 is a
    // typing error (grams, pounds, another subject) more often than a body.
    ModelSpec by_volume = out;
    by_volume.subject.mass_kg.reset();
    by_volume.mass_model = MassModel::kShapes;
    const double volume_kg = BodyModel::compile(by_volume).total_mass_kg();
    const double ratio = *out.subject.mass_kg / volume_kg;
    if (!(ratio >= kMassPlausibleMin && ratio <= kMassPlausibleMax))
      r.diagnostics.warn("mass_plausibility",
                         fmt::format("the body mass {:.1f} kg is {:.2f} times the {:.1f} kg the fitted body's volume holds (plausible: "
                                     "{:.1f}-{:.1f}); check --mass (kg) or the file's recorded mass",
                                     *out.subject.mass_kg, ratio, volume_kg, kMassPlausibleMin, kMassPlausibleMax));
  }
  const BodyModel final_model = BodyModel::compile(out);
  r.final_fit = std::move(best_fit);
  r.marker_rms_m = r.final_fit.marker_rms_m;
  r.spec = std::move(out);
  r.segment_lengths_m = segment_lengths_m(final_model);
  for (int k = 0; k < scaling.size(); ++k) r.scale_factors[scaling.parameters()[static_cast<std::size_t>(k)].name] = best_s[k];
  for (int i = 0; i < r.final_fit.markers(); ++i)
    r.per_marker_rms_m[r.final_fit.marker_names[static_cast<std::size_t>(i)]] = r.final_fit.per_marker_rms_m[static_cast<std::size_t>(i)];
  // The static trial fitted with the calibrated model: its marker RMS, the markers only it sees (placed
  // by the size updates like any other), and how far each joint centre sits from where its rule puts it.
  std::set<std::string> seen_static;
  if (static_trial) {
    const FitResult sf = fit_poses(final_model, *static_trial, params, o.fit);
    r.static_marker_rms_m = sf.marker_rms_m;
    for (int i = 0; i < sf.markers(); ++i)
      if (std::isfinite(sf.per_marker_rms_m[static_cast<std::size_t>(i)])) seen_static.insert(sf.marker_names[static_cast<std::size_t>(i)]);
    SegmentPoses sp;
    for (const JointCentre& c : final_model.joint_centres()) {
      JointCentreFit jf;
      const Joint& jt = final_model.joints()[static_cast<std::size_t>(c.joint)];
      jf.joint = jt.name;
      jf.rule = fmt::format("{} of {}", to_string(c.rule), fmt::join(c.markers, ", "));
      double s2 = 0.0;
      for (int f = 0; f < sf.frames(); ++f) {
        const auto target = locate_joint_centre(c, *static_trial, sf.track.first_frame + f);
        if (!target) continue;
        forward_kinematics(final_model, sf.track.poses[static_cast<std::size_t>(f)], sp);
        const auto parent = static_cast<std::size_t>(jt.parent);
        const double d = (sp.p_W[parent] + sp.R_W[parent] * jt.anchor_parent_S - *target).norm();
        s2 += d * d;
        jf.max_m = std::isnan(jf.max_m) ? d : std::max(jf.max_m, d);
        ++jf.frames;
      }
      if (jf.frames > 0) {
        jf.rms_m = std::sqrt(s2 / jf.frames);
        r.diagnostics.info("joint_centre", fmt::format("{} centre ({}): {:.1f} mm RMS ({:.1f} mm at most) from the located centre over "
                                                       "{} static frames",
                                                       jf.joint, jf.rule, jf.rms_m * 1e3, jf.max_m * 1e3, jf.frames));
      } else {
        r.diagnostics.info("joint_centre_unused",
                           fmt::format("{} centre ({}): the static trial lacks its markers; not used", jf.joint, jf.rule), -1, jf.joint);
      }
      r.joint_centres.push_back(std::move(jf));
    }
  }
  r.released_joints.assign(held_away.begin(), held_away.end());
  if (!r.released_joints.empty())
    r.diagnostics.info("static_pose_released",
                       fmt::format("the static trial holds a limb more than {1:.0f} deg from the neutral pose (a T- or A-pose): the "
                                   "angles of {0} were fitted there, not pulled to neutral",
                                   fmt::join(r.released_joints, ", "), o.static_free_angle_rad * 180.0 / std::numbers::pi));
  for (const Marker& m : final_model.markers()) {
    const auto it = r.per_marker_rms_m.find(m.name);
    if ((it == r.per_marker_rms_m.end() || !std::isfinite(it->second)) && !seen_static.count(m.name)) r.unplaced_markers.push_back(m.name);
  }
  if (!r.unplaced_markers.empty())
    r.diagnostics.warn("marker_unplaced", fmt::format("{} marker(s) never seen in the trial{} kept their template offsets: {}",
                                                      r.unplaced_markers.size(), static_trial ? " or the static trial" : "",
                                                      fmt::join(r.unplaced_markers, ", ")));
  // A factor at a proportion bound: say which markers pushed it there (the best round's gradient by
  // source, size_gradient_by_source), so that a wrong marker-set mapping can be found.
  const int nm = static_cast<int>(base.markers().size());
  const int nrules = static_cast<int>(base.joint_centres().size());
  const auto source_name = [&](int i) -> std::string {
    if (i < nm) return base.markers()[static_cast<std::size_t>(i)].name;
    if (i < nm + nrules) return describe_rule(base, base.joint_centres()[static_cast<std::size_t>(i - nm)]) + " centre";
    return "the standing feet on the floor";
  };
  for (int k = 0; k < scaling.size(); ++k) {
    const std::string& name = scaling.parameters()[static_cast<std::size_t>(k)].name;
    const double f = best_s[k];
    const bool low = f <= s0 * o.proportion_min + 1e-9, high = f >= s0 * o.proportion_max - 1e-9;
    if (!low && !high) continue;
    std::string pulled;
    if (best_pulls.cols() == scaling.size()) {
      std::vector<std::pair<double, int>> push;  // outward push of each source
      double total = 0.0;
      for (int i = 0; i < best_pulls.rows(); ++i) {
        const double p = high ? -best_pulls(i, k) : best_pulls(i, k);
        if (p > 0) {
          push.emplace_back(p, i);
          total += p;
        }
      }
      std::sort(push.begin(), push.end(), std::greater<>());
      std::vector<std::string> names;
      for (std::size_t i = 0; i < push.size() && i < 4; ++i)
        if (push[i].first >= 0.05 * total) names.push_back(fmt::format("{} {:.0f}%", source_name(push[i].second), 100.0 * push[i].first / total));
      if (!names.empty()) pulled = fmt::format("; pulled {} by {}", high ? "up" : "down", fmt::join(names, ", "));
      r.bound_pulls[name] = {};
      for (const auto& [p, i] : push) r.bound_pulls[name].emplace_back(source_name(i), p / total);
    }
    r.diagnostics.warn("scale_at_bound",
                       fmt::format("size factor {} = {:.3f} reached the edge of human proportions ({:.2f}..{:.2f} times the overall size "
                                   "{:.3f}){}; check the marker-set mapping of those markers or give a functional (range-of-motion) trial",
                                   name, f, o.proportion_min, o.proportion_max, s0, pulled),
                       -1, name);
  }
  r.diagnostics.append(r.final_fit.diagnostics);
  r.mass_kg = final_model.total_mass_kg();
  r.height_m = final_model.reference_height_m();
  r.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return r;
}

}  // namespace hdm
