#pragma once
// `hdm bench`: frames per second of pose fitting and inverse dynamics on one thread, the shipped
// configurations against the paper's plain one (dense dWorldStep everywhere) measured in the same
// run, and what the faster ones trade in accuracy (marker RMS, the synthetic walk's angle error, the
// torque difference). Speed is measured here, never asserted.
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace hdm {

struct BenchmarkOptions {
  std::string trial;      // a marker trial; "" for the built-in synthetic walk
  int repeats = 3;        // runs of each configuration; the fastest counts
  bool calibrate = true;  // a real trial is fitted with the body calibrated to it first, as a user would
};

// The figures: ik_fps, ik_fps_plain, ik_speedup, ik_fps_dense, id_fps, id_fps_plain, id_speedup,
// id_fps_distributed, their configurations, accuracy and torque differences, and the live stream's
// receive -> publish latency over a real-time replay: stream_p50_ms, stream_p99_ms, stream_max_ms,
// stream_drops at 120 Hz and the same with _240 and _480; and fit_fps (the accurate fit every stage
// uses), fit_fps_plain (the paper's), fit_fps_ball_joints (the same fit with a ball joint per marker),
// id_fps_default (the default support), analyze_s (the whole hdm analyze of the trial, best of the
// repeats) and peak_rss_mb. `log` gets progress lines.
nlohmann::json run_benchmark(const BenchmarkOptions& options, const std::function<void(const std::string&)>& log = {});
// The same as a few lines of text.
std::string benchmark_text(const nlohmann::json& figures, int repeats);

}  // namespace hdm
