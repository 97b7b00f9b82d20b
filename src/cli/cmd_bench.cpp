// hdm bench: frames per second of each stage, shipped configuration against the paper's plain one,
// measured in the same run on one thread.
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/pipeline/benchmark.h"

namespace hdm::cli {

void register_bench_command(CLI::App& app) {
  struct Opts {
    BenchmarkOptions bench;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* bench =
      app.add_subcommand("bench",
                         "measure frames per second of pose fitting and inverse dynamics with the shipped configurations and "
                         "with their baselines (the paper's plain ones, the ball-joint marker links, the two-pass distributed "
                         "support) in the same run, on one thread, what the faster ones trade in accuracy, the whole hdm analyze "
                         "of the trial (s) now and as it ran before, and the live stream's latency (ms); docs/performance.md");
  bench->add_option("--trial", o->bench.trial,
                    "marker trial to fit (default: the CMU 02_01 walk from ../shared/data, else a synthetic walk)");
  bench->add_option("--repeats", o->bench.repeats, "runs of each configuration; the fastest counts")
      ->check(CLI::Range(1, 20))
      ->capture_default_str();
  bench->add_flag("!--no-calibrate", o->bench.calibrate, "fit the default model as it is instead of calibrating it to the trial first");
  bench->add_flag("--json", o->json, "print JSON: fit_fps, fit_fps_plain, fit_fps_ball_joints, id_fps_default, id_fps_default_two_pass, "
                  "analyze_s, analyze_s_before, peak_rss_mb, ik_fps, id_fps, stream_p99_ms, ... (frames/s, s, MB, ms)");
  bench->callback([o] {
    if (o->bench.trial.empty()) o->bench.trial = find_shared_file("cmu-02_01-walk/examples/cooper-motion.c3d");
    const nlohmann::json j = run_benchmark(o->bench, [o](const std::string& line) {
      if (!o->json) fmt::print("{}\n", line);
    });
    if (o->json)
      print_json(j);
    else
      fmt::print("{}", benchmark_text(j, o->bench.repeats));
  });
}

}  // namespace hdm::cli
