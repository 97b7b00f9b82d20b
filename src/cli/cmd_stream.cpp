// hdm stream: a marker stream in, angles, torques, ground forces, power and work out, frame by frame
// (docs/stream.md). hdm stream-send: a trial sent as such a stream (demos, tests, a lab's first check).
#include <fmt/format.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/io/trial_io.h"
#include "hdm/stream/frame_protocol.h"
#include "hdm/stream/stream_runner.h"

namespace hdm::cli {
namespace {

std::atomic<bool> g_stop{false};

void on_stop_signal(int) {
  g_stop = true;
}

void install_stop_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

void register_stream_command(CLI::App& app) {
  struct Opts {
    ModelOptions model;
    ParamOptions params;
    std::string in, out = "jsonl:-";
    std::string support = "distributed";
    StreamOptions stream;
    bool stats = false;
    std::string stats_json;
    std::vector<std::string> labels;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand(
      "stream",
      "live analysis of a marker stream: per incoming frame, causally, pose fitting, inverse dynamics, per-foot ground force, joint "
      "power and the work so far, published as JSON (docs/stream.md)");
  add_model_options(cmd, o->model);
  add_param_options(cmd, o->params);
  cmd->add_option("--in", o->in, "source: udp://HOST:PORT (bind), zmq+tcp://HOST:PORT (SUB connect) or replay:FILE[?rate=HZ&loop]")
      ->required();
  cmd->add_option("--out", o->out, "sink: jsonl:- (stdout), jsonl:FILE, udp://HOST:PORT or zmq+tcp://HOST:PORT (PUB bind)")
      ->capture_default_str();
  cmd->add_option("--rate", o->stream.rate_hz, "frame rate of the stream (Hz); default: a replay's own")->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--delay-frames", o->stream.live.delay_frames,
                  "fixed delay k (frames): a frame's record is published when frame j + k arrives, with the central difference of "
                  "the pelvis (k = 0: the backward difference, no delay)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  cmd->add_option("--filter-hz", o->stream.live.filter_hz,
                  "causal 2nd-order Butterworth low-pass of the angles before inverse dynamics (Hz; 0 = off)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--support", o->support, "what holds the body in inverse dynamics: distributed (default), contact or residual")
      ->check(CLI::IsMember({"distributed", "contact", "residual"}))
      ->capture_default_str();
  cmd->add_option("--labels", o->labels,
                  "marker order of the frames until the sender's labels packet (comma separated); default: the model's markers")
      ->delimiter(',');
  cmd->add_option("--queue", o->stream.queue_frames, "frames waiting beyond this are dropped, oldest first (counted)")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--max-frames", o->stream.max_frames, "stop after this many records (default: no limit)");
  cmd->add_option("--idle-timeout", o->stream.idle_timeout_s,
                  "stop when nothing arrives for this long after the first packet (s; 0 = never)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--stats", o->stats, "print the latency, drops and queue depth to stderr once a second");
  cmd->add_option("--stats-json", o->stats_json, "write the final statistics as JSON to this file");
  cmd->footer("Ctrl-C stops the stream and prints the statistics. Every record is one JSON object (a header first): docs/stream.md.");
  cmd->callback([o] {
    const Params params = load_params(o->params);
    const BodyModel model = load_model(o->model);
    o->stream.live.support = parse_support(o->support);
    o->stream.labels = o->labels;
    auto source = open_source(o->in);
    auto sink = open_sink(o->out);
    if (const int port = bound_udp_port(*source); port >= 0) fmt::print(stderr, "stream: listening on udp port {}\n", port);
    install_stop_handler();
    std::function<void(const StreamStats&)> every_second;
    if (o->stats) every_second = [](const StreamStats& s) { fmt::print(stderr, "{}\n", stream_stats_text(s)); };
    const StreamStats stats = run_stream(model, params, o->stream, *source, *sink, &g_stop, every_second);
    fmt::print(stderr, "{}\n", stream_stats_text(stats));
    if (!o->stats_json.empty()) write_text_file(o->stats_json, stream_stats_json(stats).dump(2) + "\n");
  });
}

void register_stream_send_command(CLI::App& app) {
  struct Opts {
    std::string trial, to;
    double rate_hz = 0.0;
    bool loop = false, no_labels = false;
    long frames = -1;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("stream-send",
                                 "send a trial as a live marker stream (hdm's frame packets, docs/stream.md) at its own rate, for demos "
                                 "and tests of hdm stream");
  cmd->add_option("TRIAL", o->trial, "marker trial (.c3d, .trc, .csv)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--to", o->to, "udp://HOST:PORT (datagrams) or zmq+tcp://HOST:PORT (PUB bind)")->required();
  cmd->add_option("--rate", o->rate_hz, "frames per second (default: the trial's rate)")->check(CLI::Range(1.0, 10000.0));
  cmd->add_option("--frames", o->frames, "send this many frames (default: the trial's)");
  cmd->add_flag("--loop", o->loop, "start again at the end (frame numbers go on)");
  cmd->add_flag("--no-labels", o->no_labels, "send no labels packet (the receiver takes the model's marker order)");
  cmd->callback([o] {
    const Trial trial = read_trial(o->trial);
    const double rate = o->rate_hz > 0 ? o->rate_hz : trial.markers.rate_hz;
    auto sender = open_packet_sender(o->to);
    if (!o->no_labels) sender->send(encode_labels(trial.markers.labels));
    const long total = o->frames >= 0 ? o->frames : (o->loop ? -1 : trial.markers.frames());
    const auto start = std::chrono::steady_clock::now();
    install_stop_handler();
    for (long k = 0; (total < 0 || k < total) && !g_stop; ++k) {
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(k / rate)));
      sender->send(encode_frame(trial_frame(trial.markers, static_cast<std::uint64_t>(k), rate)));
    }
    fmt::print(stderr, "stream-send: sent {} to {}\n", o->trial, o->to);
  });
}

}  // namespace hdm::cli
