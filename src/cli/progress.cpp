#include "cli/progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace hdm::cli {

bool progress_wanted() {
  if (const char* e = std::getenv("HDM_PROGRESS")) return std::string(e) == "1";
  return isatty(fileno(stderr)) != 0;
}

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled && progress_wanted()), start_(std::chrono::steady_clock::now()), last_(start_) {}

Progress::~Progress() {
  if (enabled_ && !finished_) std::fputs("\n", stderr);
}

void Progress::update(double fraction, long frames_done) {
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (fraction < 1.0 && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const int width = 30;
  const int filled = static_cast<int>(fraction * width + 0.5);
  std::string bar(static_cast<std::size_t>(std::clamp(filled, 0, width)), '#');
  bar.resize(width, '.');
  std::string rate;
  if (frames_done >= 0 && elapsed > 0) rate = fmt::format("  {:.0f} frames/s", frames_done / elapsed);
  std::fprintf(stderr, "\r%-16s [%s] %3.0f%%  %.1f s%s   ", label_.c_str(), bar.c_str(), fraction * 100.0, elapsed, rate.c_str());
  std::fflush(stderr);
}

void StageBars::operator()(const std::string& stage, int done, int total) {
  if (stage != current_) {
    if (bar_) bar_->done();
    bar_ = std::make_unique<Progress>(stage, enabled_);
    current_ = stage;
  }
  bar_->update(total > 0 ? static_cast<double>(done) / total : 0.0, stage == "calibration" ? -1 : done);
}

void StageBars::done() {
  if (bar_) bar_->done();
  bar_.reset();
}

void Progress::done() {
  if (!enabled_ || finished_) return;
  update(1.0);
  std::fputs("\n", stderr);
  finished_ = true;
}

}  // namespace hdm::cli
