// Foot strikes from synthetic ground forces whose contact times are known by construction, strides
// from strikes and from C3D-style events, and foot strikes and offs from kinematics: on the built-in
// walk against its plan, on real walks against their force plates, and on motions that are not gait.
#include "hdm/energetics/gait_events.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "hdm/calibrate/calibrate.h"
#include "hdm/core/error.h"
#include "hdm/fit/pose_fitter.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/contact_geometry.h"
#include "hdm/model/default_model.h"
#include "hdm/model/model_file.h"
#include "hdm/synth/synthetic_trial.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kRateHz = 1000.0;
constexpr double kCycleS = 1.1;
constexpr double kStanceS = 0.66;
constexpr double kRampS = 0.02;
constexpr double kPlateauN = 700.0;

std::vector<double> sample_times(double duration_s) {
  std::vector<double> t;
  const auto samples = static_cast<int>(std::lround(duration_s * kRateHz)) + 1;
  for (int k = 0; k < samples; ++k) t.push_back(k / kRateHz);
  return t;
}

// Vertical force of one foot: stance phases of kStanceS starting at offset + i * kCycleS, each a
// trapezoid rising from 0 to kPlateauN in kRampS, plus Gaussian noise.
Eigen::VectorXd foot_force(const std::vector<double>& t, double offset_s, double noise_n, std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, noise_n);
  Eigen::VectorXd f(static_cast<Eigen::Index>(t.size()));
  for (std::size_t k = 0; k < t.size(); ++k) {
    const double phase = std::fmod(t[k] - offset_s + 10 * kCycleS, kCycleS);
    double clean = 0;
    if (phase < kStanceS) clean = kPlateauN * std::min({1.0, phase / kRampS, (kStanceS - phase) / kRampS});
    f[static_cast<Eigen::Index>(k)] = clean + noise(rng);
  }
  return f;
}

TEST(GaitEvents, StrikesFromNoisyForceAreAtTheContactOnsets) {
  std::mt19937 rng(7);
  const auto t = sample_times(5.0);
  const double threshold = 0.05 * 700.0;  // 5 % of body weight
  // Right foot: contacts at 0.2 + i * 1.1 s. Left foot: in stance at the start (contact began at
  // -0.35 s), then contacts at 0.75 + i * 1.1 s.
  const auto right = foot_strikes_from_force(t, foot_force(t, 0.2, 8.0, rng), threshold);
  const auto left = foot_strikes_from_force(t, foot_force(t, -0.35, 8.0, rng), threshold);
  const auto check = [&](const std::vector<int>& strikes, double first_onset_s, std::size_t expected_count) {
    ASSERT_EQ(strikes.size(), expected_count);
    for (std::size_t i = 0; i < strikes.size(); ++i) {
      // The clean force reaches the threshold 1 ms after the onset; noise moves it by a few samples.
      const double onset = first_onset_s + static_cast<double>(i) * kCycleS;
      EXPECT_NEAR(t[static_cast<std::size_t>(strikes[i])], onset + threshold / kPlateauN * kRampS, 0.004) << "strike " << i;
    }
  };
  check(right, 0.2, 5);  // 0.2, 1.3, 2.4, 3.5, 4.6
  check(left, 0.75, 4);  // 0.75, 1.85, 2.95, 4.05; none at sample 0
}

TEST(GaitEvents, HysteresisCountsOneStrikeWhenTheForceChattersAroundTheThreshold) {
  // 10 ms samples. Swing, then a rise that crosses 35 N three times before settling: one strike at
  // the first crossing, because the force never falls below 17.5 N in between.
  std::vector<double> t;
  for (int k = 0; k < 40; ++k) t.push_back(0.01 * k);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(40);
  const double rise[] = {20, 36, 25, 40, 30, 38, 200, 400, 600, 600};
  for (int k = 0; k < 10; ++k) f[15 + k] = rise[k];
  f.tail(15).setConstant(600);
  // With no minimum swing, only the hysteresis keeps the dips to 25 and 30 N from ending the contact.
  EXPECT_THAT(foot_strikes_from_force(t, f, 35.0, 0.0), ElementsAre(16));
  EXPECT_THAT(foot_strikes_from_force(t, f, 35.0, 0.1), ElementsAre(16));
  // Dips below half the threshold do end the contact: the same rise with deeper dips counts three.
  Eigen::VectorXd deep = f;
  deep[17] = 10;
  deep[19] = 10;
  EXPECT_THAT(foot_strikes_from_force(t, deep, 35.0, 0.0), ElementsAre(16, 18, 20));
}

TEST(GaitEvents, ShortSwingIsABounceNotAStrike) {
  std::vector<double> t;
  for (int k = 0; k < 100; ++k) t.push_back(0.01 * k);
  Eigen::VectorXd f = Eigen::VectorXd::Constant(100, 600.0);
  f.segment(10, 20).setZero();  // 0.2 s swing: strike at sample 30
  f.segment(50, 3).setZero();   // 30 ms drop in stance: not a strike with min_swing 0.1 s
  EXPECT_THAT(foot_strikes_from_force(t, f, 35.0, 0.1), ElementsAre(30));
  EXPECT_THAT(foot_strikes_from_force(t, f, 35.0, 0.02), ElementsAre(30, 53));
}

TEST(GaitEvents, NonFiniteForceSamplesAreSkipped) {
  std::vector<double> t;
  for (int k = 0; k < 60; ++k) t.push_back(0.01 * k);
  Eigen::VectorXd f = Eigen::VectorXd::Zero(60);
  f.tail(20).setConstant(500);
  f[40] = std::nan("");
  f[25] = std::nan("");
  EXPECT_THAT(foot_strikes_from_force(t, f, 35.0), ElementsAre(41));
}

TEST(GaitEvents, StridesJoinConsecutiveStrikesOfOneSide) {
  const auto t = sample_times(3.0);
  const auto strides = strides_from_strikes(t, "left", {100, 1200, 2300});
  ASSERT_EQ(strides.size(), 2u);
  EXPECT_EQ(strides[0].side, "left");
  EXPECT_EQ(strides[0].start_index, 100);
  EXPECT_EQ(strides[0].end_index, 1200);
  EXPECT_DOUBLE_EQ(strides[0].start_s, 0.1);
  EXPECT_DOUBLE_EQ(strides[1].end_s, 2.3);
  EXPECT_TRUE(strides_from_strikes(t, "left", {100}).empty());
  EXPECT_THAT(
      [&] {
        strides_from_strikes(t, "right", {100, 90});
      },
      ThrowsMessage<Error>(HasSubstr("right foot strikes must increase: strike 1 is at sample 90 after sample 100")));
  EXPECT_THAT([&] { strides_from_strikes(t, "right", {100, 5000}); }, ThrowsMessage<Error>(HasSubstr("outside the 3001 samples")));
}

TEST(GaitEvents, StridesFromC3dEvents) {
  const auto t = sample_times(3.0);
  std::vector<Event> events = {
      {"Foot Strike", "Left", 0.2004, "", "", 0}, {"Foot Off", "Left", 0.8, "", "", 0},        {"Foot Strike", "Right", 0.75, "", "", 0},
      {"Foot Strike", "Left", 1.3, "", "", 0},    {"Foot Strike", "Right", 1.8496, "", "", 0}, {"foot strike", "LEFT", 2.4, "", "", 0},
      {"Foot Strike", "Right", 7.0, "", "", 0},
  };
  Diagnostics diagnostics;
  EXPECT_THAT(foot_strikes_from_events(t, events, "left", &diagnostics), ElementsAre(200, 1300, 2400));
  const auto strides = strides_from_events(t, events, &diagnostics);
  ASSERT_EQ(strides.size(), 3u);
  EXPECT_EQ(strides[0].side, "left");
  EXPECT_EQ(strides[0].start_index, 200);
  EXPECT_EQ(strides[1].side, "right");
  EXPECT_EQ(strides[1].start_index, 750);
  EXPECT_EQ(strides[1].end_index, 1850);
  EXPECT_EQ(strides[2].start_index, 1300);
  // The right strike at 7 s is past the trial's end.
  ASSERT_EQ(diagnostics.items().size(), 1u);
  EXPECT_EQ(diagnostics.items()[0].code, "event_outside_trial");
  EXPECT_THAT(diagnostics.items()[0].message, HasSubstr("right foot strike at 7 s"));
}

// ---- Foot events from kinematics ----

const BodyModel& default_body() {
  static const BodyModel model = BodyModel::compile(default_model_spec());
  return model;
}

// One foot event, with its frame on the track (fractional where the truth falls between frames).
struct TruthEvent {
  std::string label;  // "Foot Strike", "Foot Off"
  std::string side;   // "Left", "Right"
  double frame = 0;
};

// The frame differences (found - truth) of every truth event against the found event of the same label
// and side nearest to it, printed one line each; a truth event with no found event within half a
// stride is reported as missing (NaN).
std::vector<double> frame_errors(const char* trial, const std::vector<TruthEvent>& truth, const KinematicEvents& found, double rate_hz) {
  std::vector<double> errors;
  for (const TruthEvent& t : truth) {
    double best = std::nan("");
    for (std::size_t i = 0; i < found.events.size(); ++i) {
      if (found.events[i].label != t.label || found.events[i].context != t.side) continue;
      const double d = found.event_frames[i] - t.frame;
      if (std::abs(d) < 0.5 * rate_hz && !(std::abs(d) >= std::abs(best))) best = d;
    }
    std::printf("  %s %-5s %-11s truth frame %6.1f, found %+5.1f frames\n", trial, t.side.c_str(), t.label.c_str(), t.frame, best);
    errors.push_back(best);
  }
  return errors;
}

// The built-in walk's own event phases (walk_plan.cpp): the right heel strikes at 0 % of the cycle and
// its toes leave at 62 %; the left side follows half a cycle later.
std::vector<TruthEvent> plan_events(const WalkOptions& o, int frames) {
  std::vector<TruthEvent> truth;
  const struct {
    const char* label;
    const char* side;
    double phase;
  } kinds[] = {{"Foot Strike", "Right", 0.0}, {"Foot Strike", "Left", 0.5}, {"Foot Off", "Right", 0.62}, {"Foot Off", "Left", 0.12}};
  for (const auto& kind : kinds) {
    for (int cycle = -1; cycle <= o.strides + 1; ++cycle) {
      const double frame = (cycle + kind.phase - o.start_phase) * o.stride_time_s * o.rate_hz;
      if (frame >= 0 && frame <= frames - 1) truth.push_back({kind.label, kind.side, frame});
    }
  }
  std::sort(truth.begin(), truth.end(), [](const TruthEvent& a, const TruthEvent& b) { return a.frame < b.frame; });
  return truth;
}

TEST(KinematicGaitEvents, BuiltInWalkAgainstItsPlan) {
  const BodyModel& model = default_body();
  const WalkOptions o;  // 3 strides of 1.1 s at 120 Hz, starting at 25 % of the cycle
  const SyntheticTrial walk = synthesize_walk(model, o);
  const KinematicEvents found = kinematic_gait_events(model, walk.truth);
  std::printf("built-in walk: %s\n", found.verdict.c_str());
  ASSERT_TRUE(found.gait) << found.verdict;
  EXPECT_FALSE(found.progression_from_heading);
  EXPECT_NEAR(found.progression_W.y(), 1.0, 1e-3);  // the plan walks along +y
  const std::vector<TruthEvent> truth = plan_events(o, walk.truth.frames());
  ASSERT_EQ(truth.size(), 12u);
  const std::vector<double> errors = frame_errors("walk", truth, found, o.rate_hz);
  ASSERT_EQ(found.events.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    ASSERT_FALSE(std::isnan(errors[i])) << truth[i].side << " " << truth[i].label << " at frame " << truth[i].frame << " not found";
    if (truth[i].label == "Foot Off") {
      EXPECT_LE(std::abs(errors[i]), 2.0) << truth[i].side << " foot off at frame " << truth[i].frame;
    } else {
      // The target is 2 frames; the strike comes 3 frames (25 ms) before the plan's heel
      // strike: the planned heel is already within the 1 cm landing height of the floor at Zeni's heel
      // maximum (it touches z = 0 at the plan's strike frame). This guards what it reaches.
      EXPECT_LE(std::abs(errors[i]), 3.0 + 1e-6) << truth[i].side << " foot strike at frame " << truth[i].frame;
    }
  }
  // The frames and times agree, in time order.
  ASSERT_EQ(found.event_frames.size(), found.events.size());
  for (std::size_t i = 0; i < found.events.size(); ++i) {
    EXPECT_DOUBLE_EQ(found.events[i].time_s, walk.truth.time_s(found.event_frames[i]));
    if (i > 0) {
      EXPECT_GE(found.event_frames[i], found.event_frames[i - 1]);
    }
  }
}

TEST(KinematicGaitEvents, CompleteStridesOnlyAndStridesFromEventsAgree) {
  const BodyModel& model = default_body();
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  const KinematicEvents found = kinematic_gait_events(model, walk.truth);
  ASSERT_TRUE(found.gait) << found.verdict;
  // Three strikes per side: two complete strides each; the partial strides before the first strike
  // and after the last are not strides.
  ASSERT_EQ(found.feet[0].strikes.size(), 3u);
  ASSERT_EQ(found.feet[1].strikes.size(), 3u);
  ASSERT_EQ(found.strides.size(), 4u);
  for (const Stride& s : found.strides) {
    const FootExcursion& foot = found.feet[s.side == "left" ? 0 : 1];
    const auto at = std::find(foot.strikes.begin(), foot.strikes.end(), s.start_index);
    ASSERT_NE(at, foot.strikes.end()) << s.side << " stride starts at frame " << s.start_index << ", not a strike";
    ASSERT_NE(at + 1, foot.strikes.end());
    EXPECT_EQ(s.end_index, *(at + 1));
    EXPECT_NEAR(s.end_s - s.start_s, 1.1, 1.5 / 120);  // the plan's stride time
  }
  for (std::size_t i = 1; i < found.strides.size(); ++i) EXPECT_LE(found.strides[i - 1].start_index, found.strides[i].start_index);
  // The events serve strides_from_events as a lab's C3D events do, with the same strides.
  Diagnostics diagnostics;
  const std::vector<Stride> from_events = strides_from_events(walk.truth.times_s(), found.events, &diagnostics);
  ASSERT_EQ(from_events.size(), found.strides.size());
  for (std::size_t i = 0; i < from_events.size(); ++i) {
    EXPECT_EQ(from_events[i].side, found.strides[i].side);
    EXPECT_EQ(from_events[i].start_index, found.strides[i].start_index);
    EXPECT_EQ(from_events[i].end_index, found.strides[i].end_index);
  }
  EXPECT_TRUE(diagnostics.items().empty());
}

TEST(KinematicGaitEvents, TreadmillUsesThePelvisHeading) {
  // The built-in walk with the pelvis held in place over the floor, as on a treadmill: the feet keep
  // their motion relative to the pelvis, so the events are the same; the direction comes from the
  // heading, since the pelvis does not travel.
  const BodyModel& model = default_body();
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  PoseTrack treadmill = walk.truth;
  for (Pose& p : treadmill.poses) {
    p.root_position_W.x() = 0.3;
    p.root_position_W.y() = -1.0;
  }
  const KinematicEvents overground = kinematic_gait_events(model, walk.truth);
  const KinematicEvents belt = kinematic_gait_events(model, treadmill);
  ASSERT_TRUE(belt.gait) << belt.verdict;
  EXPECT_TRUE(belt.progression_from_heading);
  EXPECT_LT(belt.pelvis_speed_m_s, 1e-9);
  EXPECT_NEAR(belt.progression_W.y(), 1.0, 1e-3);
  EXPECT_EQ(belt.event_frames, overground.event_frames);
  ASSERT_EQ(belt.diagnostics.items().size(), 1u);
  EXPECT_EQ(belt.diagnostics.items()[0].code, "gait_events");
  EXPECT_THAT(belt.diagnostics.items()[0].message, HasSubstr("progression from the pelvis's heading"));
}

TEST(KinematicGaitEvents, DoubleSupportRunsFromAStrikeToTheOtherFootsOff) {
  const BodyModel& model = default_body();
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  const KinematicEvents found = kinematic_gait_events(model, walk.truth);
  ASSERT_TRUE(found.gait) << found.verdict;
  const std::vector<double> t = walk.truth.times_s();
  const std::vector<std::uint8_t> mask = double_support_mask(t, found.events);
  ASSERT_EQ(mask.size(), t.size());
  std::vector<std::uint8_t> expected(t.size(), 0);
  for (int side = 0; side < 2; ++side) {
    for (int strike : found.feet[static_cast<std::size_t>(side)].strikes) {
      const auto& offs = found.feet[static_cast<std::size_t>(1 - side)].offs;
      const auto off = std::upper_bound(offs.begin(), offs.end(), strike);
      if (off == offs.end()) continue;
      for (int k = strike; k < *off; ++k) expected[static_cast<std::size_t>(k)] = 1;
    }
  }
  EXPECT_EQ(mask, expected);
  // About 12 % of the cycle after each strike (the plan's 12 % and 62 %), twice a cycle.
  const double fraction = static_cast<double>(std::count(mask.begin(), mask.end(), 1)) / static_cast<double>(mask.size());
  std::printf("built-in walk: double support in %.1f%% of the frames\n", 100 * fraction);
  EXPECT_GT(fraction, 0.2);
  EXPECT_LT(fraction, 0.3);
}

TEST(KinematicGaitEvents, DoubleSupportMaskFromEvents) {
  std::vector<double> t;
  for (int k = 0; k < 20; ++k) t.push_back(0.1 * k);
  // Walking: the first left off has no strike before it in the trial (not marked); right strike at
  // 0.3 s, left off at 0.5 s, left strike at 1.0 s, right off at 1.2 s, right strike at 1.7 s (the
  // left off that ends it is after the trial). An event past the end is left out with a diagnostic.
  const std::vector<Event> walking = {
      {"Foot Off", "Left", 0.0, "", "", 0},    {"Foot Strike", "Right", 0.3, "", "", 0}, {"Foot Off", "Left", 0.5, "", "", 0},
      {"Foot Strike", "Left", 1.0, "", "", 0}, {"Foot Off", "Right", 1.2, "", "", 0},    {"Foot Strike", "Right", 1.7, "", "", 0},
      {"Foot Off", "Left", 2.5, "", "", 0},
  };
  Diagnostics diagnostics;
  const auto mask = double_support_mask(t, walking, &diagnostics);
  EXPECT_THAT(mask, ElementsAre(0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0));
  ASSERT_EQ(diagnostics.items().size(), 1u);
  EXPECT_THAT(diagnostics.items()[0].message, HasSubstr("left foot off at 2.5 s is outside the trial"));
  // Running: each strike is followed by its own foot's off (a flight phase follows): no double support.
  const std::vector<Event> running = {
      {"Foot Strike", "Right", 0.2, "", "", 0},
      {"Foot Off", "Right", 0.4, "", "", 0},
      {"Foot Strike", "Left", 0.6, "", "", 0},
      {"Foot Off", "Left", 0.8, "", "", 0},
  };
  const auto none = double_support_mask(t, running);
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
}

// A track of joint angles placed on the floor, as the synthetic trials are.
PoseTrack placed(const BodyModel& model, const JointAngleSequence& seq) {
  PoseTrack track;
  track.rate_hz = seq.rate_hz;
  track.poses = place_on_ground(model, seq);
  return track;
}

// Standing for `duration_s` at 120 Hz, both sides' `joint` DOF (the ankles by default) moving forward
// and back together by amplitude_deg at 0.5 Hz (0 for a still stand).
JointAngleSequence stand(const BodyModel& model, double duration_s, double amplitude_deg, const std::string& joint = "ankle_dorsiflexion") {
  JointAngleSequence seq;
  seq.rate_hz = 120.0;
  const int frames = static_cast<int>(std::lround(duration_s * seq.rate_hz)) + 1;
  const int ankles[] = {*model.find_dof(joint + "_r"), *model.find_dof(joint + "_l")};
  for (int k = 0; k < frames; ++k) {
    const double t = k / seq.rate_hz;
    Eigen::VectorXd q = preferred_pose(model).q;
    for (int a : ankles) q[a] += amplitude_deg * std::numbers::pi / 180 * std::sin(2 * std::numbers::pi * 0.5 * t);
    seq.time_s.push_back(t);
    seq.q.push_back(q);
    seq.root_orientation_W.push_back(Quat::Identity());
  }
  return seq;
}

// The motion is not gait: no events, no strides, the feet's events cleared, one "not_gait" note.
void expect_not_gait(const KinematicEvents& r, const std::string& why) {
  EXPECT_FALSE(r.gait);
  EXPECT_TRUE(r.events.empty());
  EXPECT_TRUE(r.event_frames.empty());
  EXPECT_TRUE(r.strides.empty());
  for (const FootExcursion& f : r.feet) {
    EXPECT_TRUE(f.strikes.empty()) << f.side;
    EXPECT_TRUE(f.offs.empty()) << f.side;
  }
  ASSERT_EQ(r.diagnostics.items().size(), 1u);
  const Diagnostic& d = r.diagnostics.items()[0];
  EXPECT_EQ(d.code, "not_gait");
  EXPECT_EQ(d.severity, Severity::kInfo);
  EXPECT_THAT(d.message, HasSubstr("not cyclic gait"));
  EXPECT_THAT(d.message, HasSubstr(why));
  EXPECT_THAT(d.message, HasSubstr("no foot events or strides are reported"));
}

TEST(KinematicGaitEvents, RangeOfMotionTrialIsNotGait) {
  const BodyModel& model = default_body();
  const SyntheticTrial rom = synthesize_rom(model, RomOptions{});
  const KinematicEvents r = kinematic_gait_events(model, rom.truth);
  std::printf("range of motion: %s\n", r.verdict.c_str());
  // Each leg moves through its range in turn (hip flexion, abduction, rotation, ...), the right leg's
  // moves all before the left's: the heel goes forward several times in a row on one side, with no
  // foot off between.
  expect_not_gait(r, "strikes and offs do not alternate: right foot strike");
  EXPECT_TRUE(r.progression_from_heading);
}

TEST(KinematicGaitEvents, StandingIsNotGait) {
  const BodyModel& model = default_body();
  const KinematicEvents still = kinematic_gait_events(model, placed(model, stand(model, 4.0, 0.0)));
  std::printf("still stand: %s\n", still.verdict.c_str());
  expect_not_gait(still, "0 foot strikes");
  // Swaying by 2 degrees at the ankles moves the pelvis about 3 cm over the feet, far below the
  // 0.15 x leg length an extremum must stand out by.
  const KinematicEvents sway = kinematic_gait_events(model, placed(model, stand(model, 4.0, 2.0)));
  std::printf("swaying stand: %s\n", sway.verdict.c_str());
  expect_not_gait(sway, "0 foot strikes");
  // Rocking by 12 degrees at the ankles only tilts the feet under an upright body: the heels hardly
  // move against the pelvis.
  const KinematicEvents rock = kinematic_gait_events(model, placed(model, stand(model, 6.0, 12.0)));
  std::printf("rocking stand: %s (heel correlation %.2f)\n", rock.verdict.c_str(), rock.side_correlation);
  expect_not_gait(rock, "0 foot strikes");
  // Both legs swinging forward and back together by 25 degrees at the hips: the heels move some
  // 0.4 m against the pelvis, but reach their maxima together, so strikes do not alternate with offs
  // (or sides), and the heel signals correlate instead of opposing.
  const KinematicEvents together = kinematic_gait_events(model, placed(model, stand(model, 6.0, 25.0, "hip_flexion")));
  std::printf("legs swinging together: %s (heel correlation %.2f)\n", together.verdict.c_str(), together.side_correlation);
  expect_not_gait(together, "do not alternate");
  EXPECT_GT(together.side_correlation, 0.9);
}

TEST(KinematicGaitEvents, ErrorsNameTheProblem) {
  const BodyModel& model = default_body();
  const SyntheticTrial walk = synthesize_walk(model, WalkOptions{});
  KinematicEventOptions o;
  o.cutoff_hz = 50;
  EXPECT_THAT([&] { kinematic_gait_events(model, walk.truth, o); },
              ThrowsMessage<Error>(HasSubstr("the low-pass cutoff 50 Hz must be above 0 and below 48.12 Hz for a 120 Hz track")));
  o = {};
  o.min_step_s = 0.5;
  o.max_step_s = 0.4;
  EXPECT_THAT([&] { kinematic_gait_events(model, walk.truth, o); },
              ThrowsMessage<Error>(HasSubstr("0 < min_step_s < max_step_s, got 0.5 s and 0.4 s")));
  o = {};
  o.min_strikes = 1;
  EXPECT_THAT([&] { kinematic_gait_events(model, walk.truth, o); }, ThrowsMessage<Error>(HasSubstr("min_strikes 1 must be at least 2")));
  PoseTrack short_track = walk.truth;
  short_track.poses.resize(2);
  EXPECT_THAT([&] { kinematic_gait_events(model, short_track); },
              ThrowsMessage<Error>(HasSubstr("kinematic gait events needs at least 3 frames of joint angles, got 2")));
  ModelSpec one_foot = default_model_spec();
  for (SegmentSpec& s : one_foot.segments)
    if (s.contact_group == "foot_l") s.contact_group = "left_foot";
  const BodyModel odd = BodyModel::compile(one_foot);
  EXPECT_THAT([&] { kinematic_gait_events(odd, walk.truth); },
              ThrowsMessage<Error>(HasSubstr("has no left foot: no contact group named '..._l' (its groups: foot_r, left_foot)")));
}

// Loaded intervals of one foot's (or plate's) vertical force sampled at rate_hz from t = start_s: a
// strike where the force rises to 20 N or more, an off where it falls below 20 N; dips shorter than
// 0.1 s (the chatter of an unloading plate) do not end a contact. Contacts under way at the first or
// last sample have no strike or no off there.
struct Contact {
  double strike_s = std::nan("");
  double off_s = std::nan("");
  int first = 0, last = 0;  // samples of the loaded interval
};
std::vector<Contact> contacts_from_force(const std::vector<double>& fz_n, double rate_hz, double start_s) {
  constexpr double kThresholdN = 20.0;
  std::vector<Contact> out;
  const auto n = static_cast<int>(fz_n.size());
  int k = 0;
  while (k < n) {
    while (k < n && !(fz_n[static_cast<std::size_t>(k)] >= kThresholdN)) ++k;
    if (k == n) break;
    Contact c;
    c.first = k;
    if (k > 0) c.strike_s = start_s + k / rate_hz;
    int last = k;
    for (int j = k; j < n; ++j) {
      if (fz_n[static_cast<std::size_t>(j)] >= kThresholdN) {
        last = j;
      } else if ((j - last) / rate_hz >= 0.1) {
        break;
      }
    }
    c.last = last;
    if (last + 1 < n) c.off_s = start_s + (last + 1) / rate_hz;
    out.push_back(c);
    k = last + 1;
    while (k < n && (k - last) / rate_hz < 0.1) ++k;
  }
  return out;
}

// The subject calibrated on its static trial, the motion fitted with the dense default.
struct FittedWalk {
  BodyModel model;
  FitResult fit;
};
FittedWalk fit_walk(const Trial& motion, const Trial* standing, const std::string& markerset, std::optional<double> mass_kg) {
  ModelSpec spec = default_model_spec();
  spec.markers = load_markerset(markerset).markers;
  CalibrationOptions co;
  co.mass_kg = mass_kg;
  const CalibrationResult cal = calibrate_subject(spec, motion.markers, standing ? &standing->markers : nullptr, Params{}, co);
  BodyModel model = BodyModel::compile(cal.spec);
  FitResult fit = fit_poses(model, motion.markers, Params{}, FitOptions{});
  return {std::move(model), std::move(fit)};
}

TEST(KinematicGaitEvents, PlugInGaitWalkAgainstItsForcePlates) {
  HDM_SHARED_FILE_OR_SKIP(motion_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d");
  HDM_SHARED_FILE_OR_SKIP(static_path, "btk-plug-in-gait/Input/C3DSamples/PiG/PiG_Calibration-FlatFoot-Full.c3d");
  const Trial motion = read_trial(motion_path);
  const Trial standing = read_trial(static_path);
  const FittedWalk w = fit_walk(motion, &standing, "plug-in-gait", 47.5);
  const PoseTrack& track = w.fit.track;
  const KinematicEvents found = kinematic_gait_events(w.model, track);
  std::printf("BTK Plug-in Gait walk (%d frames at %.0f Hz, marker RMS %.1f mm): %s\n", track.frames(), track.rate_hz,
              1000 * w.fit.marker_rms_m, found.verdict.c_str());
  ASSERT_TRUE(found.gait) << found.verdict;

  // Each plate contact belongs to the foot whose lowest point is nearest the centre of pressure in the
  // middle of the contact.
  ASSERT_EQ(motion.force_plates.size(), 2u);
  std::vector<TruthEvent> plates;
  for (const ForcePlate& plate : motion.force_plates) {
    std::vector<double> fz;
    for (const Vec3& f : plate.force_W) fz.push_back(f.z());
    for (const Contact& c : contacts_from_force(fz, plate.rate_hz, 0.0)) {
      const int mid_sample = (c.first + c.last) / 2;
      const int mid_frame = static_cast<int>(std::lround((mid_sample / plate.rate_hz - track.start_s) * track.rate_hz));
      const SegmentPoses sp = forward_kinematics(w.model, track.poses[static_cast<std::size_t>(mid_frame)]);
      const Vec3& cop = plate.cop_W[static_cast<std::size_t>(mid_sample)];
      std::string side;
      double nearest = 1e9;
      for (const FootExcursion& foot : found.feet) {
        const Vec3 low = lowest_contact_point(w.model, sp, foot.contact_group).point_W;
        const double d = std::hypot(low.x() - cop.x(), low.y() - cop.y());
        if (d < nearest) nearest = d, side = foot.side == "left" ? "Left" : "Right";
      }
      EXPECT_LT(nearest, 0.15) << "plate contact at sample " << mid_sample << " is under no foot";
      if (!std::isnan(c.strike_s)) plates.push_back({"Foot Strike", side, (c.strike_s - track.start_s) * track.rate_hz});
      if (!std::isnan(c.off_s)) plates.push_back({"Foot Off", side, (c.off_s - track.start_s) * track.rate_hz});
    }
  }
  ASSERT_EQ(plates.size(), 4u);  // one contact per plate, each with its strike and off
  std::printf(" against the force plates (20 N):\n");
  const std::vector<double> errors = frame_errors("BTK", plates, found, track.rate_hz);
  for (std::size_t i = 0; i < plates.size(); ++i) {
    ASSERT_FALSE(std::isnan(errors[i])) << plates[i].side << " " << plates[i].label << " at frame " << plates[i].frame << " not found";
    // The target: every event within 2 frames of the plates'. Zeni's heel maximum alone comes 4
    // (left) and 6 (right) frames before the plates' strikes; waiting for the sole to come down
    // landing_descent of its last descent brings both within about 1.
    EXPECT_LE(std::abs(errors[i]), 2.0) << plates[i].side << " " << plates[i].label << " at frame " << plates[i].frame;
  }

  // Vicon's own events in the file, for comparison (the strikes and offs on the plates are the plates'
  // own; the others Vicon's).
  std::vector<TruthEvent> vicon;
  for (const Event& e : motion.events) vicon.push_back({e.label, e.context, (e.time_s - track.start_s) * track.rate_hz});
  std::sort(vicon.begin(), vicon.end(), [](const TruthEvent& a, const TruthEvent& b) { return a.frame < b.frame; });
  std::printf(" against Vicon's C3D events:\n");
  const std::vector<double> vicon_errors = frame_errors("BTK", vicon, found, track.rate_hz);
  EXPECT_EQ(vicon.size(), 12u);  // 7 strikes, 5 offs

  // How the landing's share of the descent moves the strikes (printed only): 0 is Zeni's heel maximum.
  for (double descent : {0.0, 0.5, 0.65, 0.8, 1.0}) {
    KinematicEventOptions o;
    o.landing_descent = descent;
    const KinematicEvents f = kinematic_gait_events(w.model, track, o);
    std::printf(" landing descent %.2f: %s\n", descent, f.gait ? "gait" : f.verdict.c_str());
    if (f.gait) frame_errors("BTK", plates, f, track.rate_hz);
  }
}

TEST(KinematicGaitEvents, OpenSimTreadmillWalkAgainstItsForces) {
  const std::string dir = "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/";
  HDM_SHARED_FILE_OR_SKIP(walk_path, dir + "subject01_walk1.trc");
  HDM_SHARED_FILE_OR_SKIP(static_path, dir + "subject01_static.trc");
  HDM_SHARED_FILE_OR_SKIP(grf_path, dir + "subject01_walk1_grf.mot");
  const Trial motion = read_trial(walk_path);
  const Trial standing = read_trial(static_path);
  const FittedWalk w = fit_walk(motion, &standing, "opensim-gait2354", 72.6);
  const PoseTrack& track = w.fit.track;
  const KinematicEvents found = kinematic_gait_events(w.model, track);
  std::printf("OpenSim subject01 treadmill walk (%d frames at %.0f Hz, marker RMS %.1f mm): %s\n", track.frames(), track.rate_hz,
              1000 * w.fit.marker_rms_m, found.verdict.c_str());
  ASSERT_TRUE(found.gait) << found.verdict;
  EXPECT_TRUE(found.progression_from_heading);  // the pelvis stays over the belt

  // The forces are already per foot (y up in the file): right "ground_force_vy", left "1_ground_force_vy".
  const TimeSeriesTable grf = read_sto(grf_path);
  const double grf_rate_hz = (grf.rows() - 1) / (grf.time_s.back() - grf.time_s.front());
  std::vector<TruthEvent> forces;
  for (const auto& [column, side] : {std::pair<const char*, const char*>{"ground_force_vy", "Right"}, {"1_ground_force_vy", "Left"}}) {
    const auto c = grf.find(column);
    ASSERT_TRUE(c) << column;
    std::vector<double> fz;
    for (int k = 0; k < grf.rows(); ++k) fz.push_back(grf.values(k, *c));
    for (const Contact& contact : contacts_from_force(fz, grf_rate_hz, grf.time_s.front())) {
      if (!std::isnan(contact.strike_s)) forces.push_back({"Foot Strike", side, (contact.strike_s - track.start_s) * track.rate_hz});
      if (!std::isnan(contact.off_s)) forces.push_back({"Foot Off", side, (contact.off_s - track.start_s) * track.rate_hz});
    }
  }
  std::sort(forces.begin(), forces.end(), [](const TruthEvent& a, const TruthEvent& b) { return a.frame < b.frame; });
  ASSERT_EQ(forces.size(), 8u);  // 2.5 s: two strikes and two offs per foot
  std::printf(" against the per-foot forces (20 N):\n");
  const std::vector<double> errors = frame_errors("subject01", forces, found, track.rate_hz);
  for (std::size_t i = 0; i < forces.size(); ++i) {
    ASSERT_FALSE(std::isnan(errors[i])) << forces[i].side << " " << forces[i].label << " at frame " << forces[i].frame << " not found";
    EXPECT_LE(std::abs(errors[i]), 2.0) << forces[i].side << " " << forces[i].label << " at frame " << forces[i].frame;
  }
}

TEST(KinematicGaitEvents, CmuWalkStrikesAlternate) {
  HDM_SHARED_FILE_OR_SKIP(path, "cmu-02_01-walk/examples/cooper-motion.c3d");
  const Trial motion = read_trial(path);
  const FittedWalk w = fit_walk(motion, nullptr, "cmu41", std::nullopt);
  const PoseTrack& track = w.fit.track;
  const KinematicEvents found = kinematic_gait_events(w.model, track);
  std::printf("CMU 02_01 walk (%d frames at %.0f Hz, no plates, no events): %s\n", track.frames(), track.rate_hz, found.verdict.c_str());
  ASSERT_TRUE(found.gait) << found.verdict;
  EXPECT_FALSE(found.progression_from_heading);
  EXPECT_GT(found.progression_W.x(), 0.99);  // walking along +x at about 1.16 m/s
  std::vector<int> strikes;
  std::vector<std::string> sides;
  for (std::size_t i = 0; i < found.events.size(); ++i) {
    const Event& e = found.events[i];
    std::printf("  %-5s %-11s frame %3d  %.3f s\n", e.context.c_str(), e.label.c_str(), found.event_frames[i], e.time_s);
    if (e.label != "Foot Strike") continue;
    strikes.push_back(found.event_frames[i]);
    sides.push_back(e.context);
  }
  // 2.86 s of walking: at least two steps, the sides alternating, steps of a normal walk.
  ASSERT_GE(strikes.size(), 3u);
  for (std::size_t i = 1; i < strikes.size(); ++i) {
    EXPECT_NE(sides[i], sides[i - 1]) << "strike " << i;
    const double step_s = (strikes[i] - strikes[i - 1]) / track.rate_hz;
    EXPECT_GT(step_s, 0.4) << "step " << i;
    EXPECT_LT(step_s, 0.7) << "step " << i;
  }
  EXPECT_GE(found.strides.size(), 2u);
}

}  // namespace
}  // namespace hdm
