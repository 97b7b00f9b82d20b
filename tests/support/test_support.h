#pragma once
// Helpers shared by the tests: where the shared real-data folder is, and the skip that names it.
#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hdm/model/pose_track.h"

namespace hdm::test {

// ../shared/data beside the checkout, or $HDM_SHARED_DATA.
std::string shared_data_dir();
// Full path of a file under the shared data folder, or nullopt when it is absent.
std::optional<std::string> shared_file(const std::string& relative);
// Path of the built hdm executable.
std::string hdm_executable();
// The project's source folder (absolute, whatever the compiler was told the sources' paths are).
std::string source_dir();
// A fresh empty temporary directory for one test.
std::string temp_dir(const std::string& name);
// Writes `text` to `path` as it is (binary), replacing the file: the set-up of a test, not the writer
// under test.
void write_file(const std::string& path, const std::string& text);

// Runs the hdm executable with `args` (shell words) and returns its exit status and what it printed:
// stdout, plus stderr when with_stderr.
struct CliRun {
  int status = -1;
  std::string out;
};
CliRun run_hdm(const std::string& args, bool with_stderr = true);

// How two equally long series agree: the mean of x - y, Pearson's r and the RMS of x - y.
struct Agreement {
  double bias = 0.0, r = 0.0, rmse = 0.0;
};
Agreement agree(const std::vector<double>& x, const std::vector<double>& y);

// Poses at a rate as a track starting at t = 0.
inline PoseTrack track_of(std::vector<Pose> poses, double rate_hz) {
  PoseTrack t;
  t.rate_hz = rate_hz;
  t.poses = std::move(poses);
  return t;
}

}  // namespace hdm::test

// Skips the current test, naming the missing folder, when a shared data file is absent.
#define HDM_SHARED_FILE_OR_SKIP(var, relative)                                                          \
  const auto var##_opt = ::hdm::test::shared_file(relative);                                            \
  if (!var##_opt)                                                                                       \
    GTEST_SKIP() << "shared data " << relative << " is absent under " << ::hdm::test::shared_data_dir() \
                 << "; this test needs that folder";                                                    \
  const std::string var = *var##_opt
