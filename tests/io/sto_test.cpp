// MOT/STO tables and ground-reaction column sets.
#include "hdm/io/sto.h"

#include <gtest/gtest.h>

#include <cmath>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "io_test_util.h"
#include "support/test_support.h"

namespace hdm {
namespace {

TEST(StoFiles, OldStyleHeaderWithDatacolumns) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-core-testdata/OpenSim/Common/Test/std_walking2_grfs.sto");
  const TimeSeriesTable t = read_sto(path);
  EXPECT_EQ(t.rows(), 101);
  EXPECT_EQ(t.cols(), 18);
  EXPECT_EQ(t.columns.front(), "f1_1");
  EXPECT_EQ(t.columns.back(), "m2_3");
  EXPECT_EQ(t.metadata.at("datacolumns"), "19");
  EXPECT_EQ(t.metadata.at("range"), "0.000000 4.995500");
  EXPECT_DOUBLE_EQ(t.time_s.back(), 4.9955);
  EXPECT_DOUBLE_EQ(t.values(0, 0), 2.27511001);
  EXPECT_FALSE(t.in_degrees);
}

TEST(StoFiles, VersionOneHeaderAndDegrees) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/OutputReference/subject01_walk1_ik.mot");
  const TimeSeriesTable t = read_sto(path);
  EXPECT_TRUE(t.in_degrees);
  EXPECT_EQ(t.rows(), 73);
  EXPECT_EQ(t.cols(), 23);
  EXPECT_EQ(t.columns.front(), "pelvis_tilt");
  EXPECT_NEAR(t.time_s.front(), 0.4, 1e-12);
  EXPECT_NEAR(t.time_s.back(), 1.6, 1e-12);
}

TEST(StoFiles, SimmHeaderMeansDegrees) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-core-testdata/Applications/IK/tests/resources/std_subject01_walk1_ik.mot");
  const TimeSeriesTable t = read_sto(path);
  EXPECT_TRUE(t.in_degrees);
  EXPECT_EQ(t.rows(), 73);
  EXPECT_EQ(t.cols(), 23);
}

TEST(StoFiles, KeyValueHeaderAndCrlf) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-core-testdata/OpenSim/Tests/shared/gait10dof18musc_ik_CRLF_line_ending.mot");
  std::string crlf;
  for (char c : read_text_file(path)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  const TimeSeriesTable a = read_sto(path), b = read_sto_text(crlf, "crlf.mot");
  EXPECT_EQ(a.rows(), 15);
  EXPECT_EQ(a.cols(), 10);
  EXPECT_TRUE(a.in_degrees);
  EXPECT_EQ(a.columns, b.columns);
  EXPECT_EQ(a.values, b.values);
}

TEST(StoFiles, AnalogTableMetadata) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-core-testdata/OpenSim/Common/Test/std_walking2_analog.sto");
  const TimeSeriesTable t = read_sto(path);
  EXPECT_EQ(t.metadata.at("DataRate"), "2000.000000");
  EXPECT_EQ(t.cols(), 12);
  EXPECT_DOUBLE_EQ(t.values(0, 0), 0.8897200226783752);
}

TEST(StoGrf, OpenSimSubjectFeetAreTwoPlatesCarryingBodyWeight) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/subject01_walk1_grf.mot");
  const Trial t = read_grf_trial(path);
  ASSERT_EQ(t.force_plates.size(), 2u);  // ground_force_* (right) and 1_ground_force_* (left)
  const ForcePlate& r = t.force_plates[0];
  EXPECT_EQ(r.samples(), 1501);
  EXPECT_NEAR(r.rate_hz, 600.0, 1e-6);
  // Mean total vertical force over the 2.5 s = 715.4 N (72.6 kg); z is up after the rotation.
  double sum = 0;
  for (int s = 0; s < r.samples(); ++s) sum += t.force_plates[0].force_W[s].z() + t.force_plates[1].force_W[s].z();
  EXPECT_NEAR(sum / r.samples(), 715.4, 0.5);
  // The COP sits on the plate surface (file py = -0.0075 m -> world z) and file z -> world -y.
  EXPECT_NEAR(r.cop_W[0].z(), -0.0075, 1e-12);
  EXPECT_NEAR(r.cop_W[0].y(), -0.12774652, 1e-12);
  // The torque keeps its horizontal parts: the moment about the origin is point x force + torque.
  const ForcePlate& l = t.force_plates[1];
  const Mat3 R = R_world_from_file(UpAxis::kY);
  const Vec3 torque = R * Vec3(1.5550397, -0.75741936, 6.88030347);
  EXPECT_LT((l.moment_W[0] - (l.cop_W[0].cross(l.force_W[0]) + torque)).norm(), 1e-9);
}

TEST(StoGrf, PlatesRoundTripThroughAGrfTable) {
  const Trial src = test::synthetic_trial(4);
  for (UpAxis up : {UpAxis::kY, UpAxis::kZ}) {
    const TimeSeriesTable table = grf_table(src.force_plates, up, 0.0);
    EXPECT_EQ(table.metadata.at("up"), to_string(up));
    ASSERT_EQ(table.cols(), 9);
    EXPECT_EQ(table.columns[0], "ground_force_1_vx");
    EXPECT_EQ(table.columns[3], "ground_force_1_px");
    EXPECT_EQ(table.columns[8], "ground_torque_1_z");
    const TimeSeriesTable back = read_sto_text(sto_text(table, "grf.mot"), "grf.mot");
    Diagnostics d;
    const std::vector<ForcePlate> plates = force_plates_from_grf_table(back, UpAxis::kAuto, d, "grf.mot");  // `up` from the metadata
    ASSERT_EQ(plates.size(), 1u);
    const ForcePlate& a = src.force_plates[0];
    const ForcePlate& b = plates[0];
    for (int s = 0; s < a.samples(); ++s) {
      EXPECT_LT((a.force_W[s] - b.force_W[s]).norm(), 1e-8 * a.force_W[s].norm());
      EXPECT_LT((a.cop_W[s] - b.cop_W[s]).norm(), 1e-8);
      EXPECT_NEAR(a.free_moment_nm[s], b.free_moment_nm[s], 1e-8 * (1 + std::abs(a.free_moment_nm[s])));
      EXPECT_NEAR(b.force_W[s].z(), 650.0 + 10 * s, 1e-6);
    }
  }
}

TEST(StoGrf, SamplesBelowTheThresholdAreZeros) {
  Trial t = test::synthetic_trial(2);
  const TimeSeriesTable table = grf_table(t.force_plates, UpAxis::kY, 655.0);  // 650, 660, 670, 680 N
  EXPECT_EQ(table.values.row(0).norm(), 0.0);
  EXPECT_GT(table.values.row(1).norm(), 600.0);
  EXPECT_NEAR(table.values(1, 1), 660.0, 1e-9);  // vy is vertical in OpenSim's frame
}

TEST(StoTables, WriteAndReadBack) {
  TimeSeriesTable t;
  t.columns = {"knee_angle_r", "pelvis_tx"};
  t.units = {"deg", "m"};
  t.time_s = {0.0, 0.01};
  t.values.resize(2, 2);
  t.values << 10.5, 0.25, NAN, -1e-7;
  t.in_degrees = true;
  t.metadata["DataRate"] = "100";
  const std::string text = sto_text(t, "ik.mot");
  EXPECT_EQ(text.substr(0, text.find("endheader")), "ik.mot\nversion=1\nnRows=2\nnColumns=3\ninDegrees=yes\nDataRate=100\n");
  const TimeSeriesTable r = read_sto_text(text, "ik.mot");
  EXPECT_EQ(r.columns, t.columns);
  EXPECT_TRUE(r.in_degrees);
  EXPECT_DOUBLE_EQ(r.values(0, 0), 10.5);
  EXPECT_TRUE(std::isnan(r.values(1, 0)));
  EXPECT_DOUBLE_EQ(r.values(1, 1), -1e-7);
}

TEST(StoBadInput, ErrorsNameTheLine) {
  auto expect_error = [](const std::string& text, const std::string& fragment) {
    try {
      (void)read_sto_text(text, "bad.sto");
      ADD_FAILURE() << "accepted " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("version=1\ntime\ta\n0\t1\n", "bad.sto:3: no 'endheader' line");
  expect_error("endheader\n", "bad.sto:1: the file ends after 'endheader'");
  expect_error("endheader\ntime\ta\tb\n0\t1\n", "bad.sto:3: 2 values on a row of a table with 3 columns");
  expect_error("endheader\ntime\ta\n0\tx1\n", "bad.sto:3: field 2 ('x1', column 'a') is not a number");
  expect_error("endheader\ntime\t\ta\n", "bad.sto:2: column 2 has no label");
  Trial t;
  EXPECT_THROW((void)read_grf_trial("/nonexistent/grf.mot"), Error);
}

TEST(StoBadInput, TableWithoutGrfColumnsIsNotATrial) {
  HDM_SHARED_FILE_OR_SKIP(path, "opensim-gait2354-subject01/Pipelines/Gait2354_Simbody/OutputReference/subject01_walk1_ik.mot");
  try {
    (void)read_grf_trial(path);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no ground-reaction column sets"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace hdm
