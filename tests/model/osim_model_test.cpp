// The OpenSim model reader (model/osim_model.h) on OpenSim's own files: its forward kinematics of
// OpenSim's scaled subject01 model, driven by OpenSim's own IK result, must put the model's markers on
// the recorded ones about as closely as OpenSim's IK reports (a wrong rotation order, axis or frame
// would put them decimetres off); and what it refuses, it names.
#include "hdm/model/osim_model.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <set>

#include "hdm/core/error.h"
#include "hdm/io/axes.h"
#include "hdm/io/sto.h"
#include "hdm/io/trial_io.h"
#include "hdm/io/xml_tree.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(OsimModel, OpenSimsSubject01ModelDrivenByItsIkSitsOnTheMarkers) {
  const std::string dir = "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/";
  HDM_SHARED_FILE_OR_SKIP(osim, dir + "OutputReference/subject01_simbody.osim");
  HDM_SHARED_FILE_OR_SKIP(ik, dir + "OutputReference/subject01_walk1_ik.mot");
  HDM_SHARED_FILE_OR_SKIP(trc, dir + "subject01_walk1.trc");
  HDM_SHARED_FILE_OR_SKIP(setup, dir + "subject01_Setup_IK.xml");
  // The markers OpenSim's IK tracked (<IKMarkerTask> with <apply>true</apply>), read with hdm's XML tree.
  std::set<std::string> tracked, heavy;  // heavy: the weight-10 markers (pelvis, heels, toe tips)
  const std::function<void(const XmlElement&)> collect = [&](const XmlElement& e) {
    if (e.name == "IKMarkerTask" && e.child("apply") != nullptr && e.child("apply")->text == "true") {
      tracked.insert(e.attribute("name"));
      if (e.child("weight") != nullptr && e.child("weight")->text == "10") heavy.insert(e.attribute("name"));
    }
    for (const auto& c : e.children) collect(*c);
  };
  collect(*read_xml(setup));
  ASSERT_EQ(tracked.size(), 31u);
  ASSERT_EQ(heavy.size(), 7u);
  const OsimModel model = OsimModel::read(osim);
  EXPECT_EQ(model.version(), 40000);
  EXPECT_EQ(model.bodies().size(), 12u);
  EXPECT_EQ(model.coordinates().size(), 23u);
  double mass = 0;
  for (const OsimBody& b : model.bodies()) mass += b.mass_kg;
  EXPECT_NEAR(mass, 72.6, 0.01);  // the scaled subject (PROVENANCE.md)

  const TimeSeriesTable angles = read_sto(ik);
  ReadOptions opts;
  opts.up = UpAxis::kY;
  const Trial walk = read_trial(trc, opts);
  const Mat3 R_WG = R_world_from_file(UpAxis::kY);  // OpenSim's ground is the file's y-up frame

  std::vector<int> column(model.coordinates().size());
  for (std::size_t c = 0; c < column.size(); ++c) {
    const auto k = angles.find(model.coordinates()[c].name);
    ASSERT_TRUE(k) << model.coordinates()[c].name;
    column[c] = *k;
  }
  std::map<std::string, double> per_marker;
  double sum_sq = 0, worst_rms = 0;
  int n = 0, frames = 0;
  for (int r = 0; r < angles.rows(); ++r) {
    std::vector<double> q(column.size());
    for (std::size_t c = 0; c < q.size(); ++c)
      q[c] = angles.values(r, column[c]) * (model.coordinates()[c].rotational && angles.in_degrees ? kDeg : 1.0);
    const std::vector<Vec3> at = model.marker_positions(model.place(q));
    const int frame = static_cast<int>(std::lround(angles.time_s[static_cast<std::size_t>(r)] * walk.markers.rate_hz));
    double frame_sq = 0;
    int frame_n = 0;
    for (std::size_t k = 0; k < at.size(); ++k) {
      if (!tracked.contains(model.markers()[k].name)) continue;
      const auto m = walk.markers.find(model.markers()[k].name);
      if (!m || !walk.markers.valid(frame, *m)) continue;
      const double e2 = (R_WG * at[k] - walk.markers.at(frame, *m)).squaredNorm();
      per_marker[model.markers()[k].name] += e2 / angles.rows();
      frame_sq += e2;
      ++frame_n;
    }
    ASSERT_GT(frame_n, 30);
    sum_sq += frame_sq;
    n += frame_n;
    worst_rms = std::max(worst_rms, std::sqrt(frame_sq / frame_n));
    ++frames;
  }
  const double rms = std::sqrt(sum_sq / n);
  // The torso's markers sit 2-8 cm off (OpenSim's IK is from the OpenSim 3 era, weighted them at 0.1-1,
  // and gait2354 has no arms); those IK held hardest must fit as IK left them. Composing the rotations
  // in the wrong order puts the heels at 26-30 mm.
  for (const std::string& k : heavy) {
    std::printf("  %s (IK weight 10): %.1f mm RMS\n", k.c_str(), std::sqrt(per_marker[k]) * 1e3);
    EXPECT_LT(std::sqrt(per_marker[k]), 0.010) << k;
  }
  std::printf(
      "OpenSim subject01 model + OpenSim IK, placed by hdm's .osim reader: marker RMS %.1f mm over %d frames, worst frame %.1f mm\n",
      rms * 1e3, frames, worst_rms * 1e3);
  EXPECT_LT(rms, 0.025);
  EXPECT_LT(worst_rms, 0.03);
}

TEST(OsimModel, WhatItCannotReadItNames) {
  auto error_of = [](const std::string& text) {
    try {
      (void)OsimModel::parse(text, "m.osim");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(error_of("<OpenSimDocument Version=\"40000\"><Model name=\"x\"><BodySet"), HasSubstr("m.osim:1"));
  EXPECT_THAT(error_of("<OpenSimDocument Version=\"30000\"><Model/></OpenSimDocument>"), HasSubstr("OpenSim 4"));
  EXPECT_THAT(error_of("<mujoco/>"), HasSubstr("not an .osim file"));
  EXPECT_THAT(error_of("<OpenSimDocument Version=\"40000\"><Model><JointSet><objects><BallJoint name=\"b\"/></objects></JointSet></Model>"
                       "</OpenSimDocument>"),
              HasSubstr("joint 'b' is a BallJoint"));
  EXPECT_THAT(error_of("<OpenSimDocument Version=\"40000\"><Model><BodySet><objects><Body name=\"a\"><mass>x</mass></Body></objects>"
                       "</BodySet></Model></OpenSimDocument>"),
              HasSubstr("m.osim:1: <mass> holds 'x'"));
  EXPECT_THAT(error_of("<OpenSimDocument Version=\"40000\"><Model><BodySet><objects><Body name=\"a\"/></objects></BodySet></Model>"
                       "</OpenSimDocument>"),
              HasSubstr("body 'a' is the child of no joint"));
}

}  // namespace
}  // namespace hdm
