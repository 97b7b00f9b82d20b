// The BVH reader and writer: a file read back as written, and broken files refused with the file and line.
#include "hdm/io/bvh.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "hdm/core/error.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(Bvh, BrokenFilesNameTheLine) {
  const std::string good = "HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 2\n"
                           "Frame Time: 0.5\n1 2 3\n4 5 6\n";
  const BvhMotion m = read_bvh_text(good, "good.bvh");
  EXPECT_EQ(m.frames(), 2);
  EXPECT_DOUBLE_EQ(m.values(1, 2), 6.0);
  EXPECT_EQ(read_bvh_text(bvh_text(m), "again.bvh").values, m.values);
  const auto refuses = [](const std::string& text, const std::string& message) {
    EXPECT_THAT([&] { read_bvh_text(text, "bad.bvh"); }, ThrowsMessage<Error>(HasSubstr(message))) << text;
  };
  refuses(good.substr(0, good.size() - 6), "2 frames of 3 channels need 6 values but 3 follow");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 x\n", "line 4: an OFFSET value 'x' is not a finite number");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 2 Xposition Wobble\n}\n", "line 5: 'Wobble' is not a BVH channel");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  SPIN 3\n}\n", "line 5: unexpected 'SPIN' in joint a");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n", "the file ends where");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 1 Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 0\n1\n",
          "Frame Time: 0 s must be positive");
  refuses("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 2 Xposition Yposition\n}\nMOTION\nFrames: 2\nFrame Time: 1\n1\n2 3\n4\n",
          "line 10: frame 1 has 1 values; the hierarchy has 2 channels");
}

// A hostile file nesting joints a million deep is refused, not read into a stack overflow.
TEST(Bvh, AbsurdNestingIsRefused) {
  std::string text = "HIERARCHY\nROOT a\n{\n";
  for (int i = 0; i < 1000000; ++i) text += "JOINT j {\n";
  EXPECT_THAT([&] { read_bvh_text(text, "deep.bvh"); }, ThrowsMessage<Error>(HasSubstr("nested 257 deep; hdm reads skeletons of at most 256")));
}

TEST(Bvh, RotationChannelsApplyInTheirOrder) {
  const double v[] = {90.0, 90.0};
  const Mat3 R = bvh_rotation({"Zrotation", "Xrotation"}, v);
  const Mat3 expected = exp_so3(Vec3(0, 0, std::numbers::pi / 2)) * exp_so3(Vec3(std::numbers::pi / 2, 0, 0));
  EXPECT_LT((R - expected).norm(), 1e-12);
  const double w[] = {5.0, 90.0};  // a position channel is skipped
  EXPECT_LT((bvh_rotation({"Xposition", "Yrotation"}, w) - exp_so3(Vec3(0, std::numbers::pi / 2, 0))).norm(), 1e-12);
}

}  // namespace
}  // namespace hdm
