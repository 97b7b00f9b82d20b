#pragma once
// Progress on the console: a one-line bar on stderr, and one bar per stage of a library call.
#include <chrono>
#include <memory>
#include <string>

namespace hdm::cli {

// Whether progress goes on stderr: HDM_PROGRESS=1 or 0 says, else only when stderr is a terminal.
bool progress_wanted();

// A one-line progress bar on stderr (only when stderr is a terminal, or HDM_PROGRESS=1), with frames
// per second when the caller counts frames.
class Progress {
 public:
  Progress(std::string label, bool enabled = true);
  ~Progress();
  void update(double fraction, long frames_done = -1);
  void done();

 private:
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

// Progress bars for a library call that reports (stage, done, total): one bar per stage, in turn.
// Calibration counts rounds, not frames.
class StageBars {
 public:
  explicit StageBars(bool enabled) : enabled_(enabled) {}
  void operator()(const std::string& stage, int done, int total);
  void done();

 private:
  bool enabled_;
  std::string current_;
  std::unique_ptr<Progress> bar_;
};

}  // namespace hdm::cli
