#include "hdm/stream/live_analysis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/calibrate/calibrate.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "hdm/pipeline/analysis.h"
#include "support/test_support.h"

namespace hdm {
namespace {

const Trial& walk() {
  static const Trial t = read_trial(test::source_dir() + "/data/trials/cmu-02_01-walk.c3d");
  return t;
}

BodyModel default_model() {
  ModelSpec spec = default_model_spec();
  spec.subject.mass_kg = 70;
  return BodyModel::compile(spec);
}

TEST(LiveAnalysis, OneRecordPerFrameInOrderWithTheWorkSoFar) {
  const BodyModel model = default_model();
  const std::vector<LiveRecord> records = live_analyze_trial(model, Params{}, LiveOptions{}, walk());
  ASSERT_EQ(static_cast<int>(records.size()), walk().markers.frames());
  EXPECT_FALSE(records[0].has_dynamics);
  for (std::size_t k = 0; k < records.size(); ++k) {
    ASSERT_EQ(records[k].frame, k);
    EXPECT_TRUE(records[k].pose.q.allFinite());
    if (k > 0) {
      EXPECT_TRUE(records[k].has_dynamics);
      EXPECT_TRUE(records[k].tau_nm.allFinite()) << k;
      EXPECT_GE(records[k].total_positive_work_j, records[k - 1].total_positive_work_j);
      EXPECT_LE(records[k].total_negative_work_j, records[k - 1].total_negative_work_j);
    }
  }
  // A walk does positive and negative work at the joints; the body's weight is carried.
  EXPECT_GT(records.back().total_positive_work_j, 20.0);
  EXPECT_LT(records.back().total_negative_work_j, -20.0);
  double vertical = 0.0;
  for (std::size_t k = 1; k < records.size(); ++k)
    for (const PlateSample& f : records[k].feet) vertical += f.force_W.z();
  vertical /= static_cast<double>(records.size() - 1);
  EXPECT_NEAR(vertical / (model.total_mass_kg() * 9.81), 1.0, 0.05);
}

TEST(LiveAnalysis, TheDelayChangesWhenARecordComesNotItsAngles) {
  const BodyModel model = default_model();
  LiveOptions delayed;
  delayed.delay_frames = 2;
  const auto now = live_analyze_trial(model, Params{}, LiveOptions{}, walk());
  const auto later = live_analyze_trial(model, Params{}, delayed, walk());
  ASSERT_EQ(now.size(), later.size());
  for (std::size_t k = 0; k < now.size(); ++k) EXPECT_EQ(now[k].pose.q, later[k].pose.q);  // the fit is causal and the same

  // With delay k a record appears k pushes later.
  LiveAnalyzer live(model, Params{}, delayed, walk().markers.labels, walk().markers.rate_hz);
  MarkerFrame f;
  const int M = walk().markers.markers();
  for (int k = 0; k < 5; ++k) {
    f.frame = static_cast<std::uint64_t>(k);
    f.markers_W.assign(walk().markers.positions_W.begin() + k * M, walk().markers.positions_W.begin() + (k + 1) * M);
    const LiveRecord* r = live.push(f);
    if (k < 2) {
      EXPECT_EQ(r, nullptr);
    } else {
      ASSERT_TRUE(r) << k;
      EXPECT_EQ(r->frame, static_cast<std::uint64_t>(k - 2));
    }
  }
  EXPECT_EQ(live.flush().size(), 2u);
}

TEST(LiveAnalysis, AgainstTheOfflineZeroLagAnalysis) {
  // The figures: the live angles against hdm analyze's (zero-lag filtered) ones, and the torques.
  AnalysisOptions ao;
  ao.calibration.mass_kg = 70;
  const AnalysisResult offline = analyze_trial(default_model_spec(), walk(), nullptr, Params{}, ao);
  const PoseTrack& track = offline.dynamics.track;
  const IdResult& id = offline.dynamics.id;
  auto compare = [&](const LiveOptions& options, double& mean_angle, double& tau_rms, double& tau_ref_rms) {
    const std::vector<LiveRecord> live = live_analyze_trial(*offline.model, Params{}, options, walk());
    double angle_sum = 0.0, tau_sq = 0.0, tau_ref_sq = 0.0;
    int n = 0, m = 0;
    for (int k = 1; k < id.steps(); ++k) {
      angle_sum += (live[static_cast<std::size_t>(k)].pose.q - track.poses[static_cast<std::size_t>(k)].q).cwiseAbs().mean();
      ++n;
      // The live record of frame k holds the step into k: offline row k - 1.
      tau_sq += (live[static_cast<std::size_t>(k)].tau_nm - id.tau_nm.row(k - 1).transpose()).squaredNorm();
      tau_ref_sq += id.tau_nm.row(k - 1).squaredNorm();
      m += static_cast<int>(id.tau_nm.cols());
    }
    mean_angle = angle_sum / n;
    tau_rms = std::sqrt(tau_sq / m), tau_ref_rms = std::sqrt(tau_ref_sq / m);
  };
  double mean_angle = 0, tau_rms = 0, tau_ref_rms = 0;
  for (const auto& [filter, delay] : std::vector<std::pair<double, int>>{{0.0, 0}, {6.0, 0}, {8.0, 0}, {12.0, 0}, {8.0, 2}, {12.0, 2}}) {
    LiveOptions o;
    o.filter_hz = filter;
    o.delay_frames = delay;
    compare(o, mean_angle, tau_rms, tau_ref_rms);
    std::printf(
        "live (filter %g Hz, delay %d) vs offline: mean |angle| difference %.4f rad; torque RMS difference %.2f N m (offline RMS %.2f N "
        "m)\n",
        filter, delay, mean_angle, tau_rms, tau_ref_rms);
  }
  compare(LiveOptions{}, mean_angle, tau_rms, tau_ref_rms);
  EXPECT_LE(mean_angle, 0.02);
}

}  // namespace
}  // namespace hdm

namespace hdm {
namespace {

TEST(LiveAnalysis, AGapInTheNumbersRestartsTheDynamicsAndCountsNoWorkAcrossIt) {
  const BodyModel model = default_model();
  LiveAnalyzer live(model, Params{}, LiveOptions{}, walk().markers.labels, walk().markers.rate_hz);
  const int M = walk().markers.markers();
  MarkerFrame f;
  std::vector<LiveRecord> out;
  for (int k = 0; k < 40; ++k) {
    if (k >= 20 && k < 25) continue;  // five frames lost on the way
    f.frame = static_cast<std::uint64_t>(k);
    f.markers_W.assign(walk().markers.positions_W.begin() + k * M, walk().markers.positions_W.begin() + (k + 1) * M);
    out.push_back(*live.push(f));
  }
  EXPECT_EQ(live.gaps(), 1);
  ASSERT_EQ(out.size(), 35u);
  EXPECT_EQ(out[20].frame, 25u);
  EXPECT_FALSE(out[20].has_dynamics);
  EXPECT_TRUE(out[21].has_dynamics);
  EXPECT_EQ(out[20].total_positive_work_j, out[19].total_positive_work_j);  // nothing across the gap
  EXPECT_EQ(out[21].total_positive_work_j, out[20].total_positive_work_j);  // the first step after it starts a new interval
  EXPECT_TRUE(out[34].tau_nm.allFinite());
}

}  // namespace
}  // namespace hdm
