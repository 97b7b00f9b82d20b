#include "hdm/stream/stream_runner.h"

#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <zmq.hpp>

#include "hdm/core/error.h"
#include "hdm/io/trial_io.h"
#include "hdm/model/default_model.h"
#include "support/test_support.h"

namespace hdm {
namespace {

using namespace std::chrono_literals;

const Trial& walk() {
  static const Trial t = read_trial(test::source_dir() + "/data/trials/cmu-02_01-walk.c3d");
  return t;
}

const BodyModel& model() {
  static const BodyModel m = [] {
    ModelSpec spec = default_model_spec();
    spec.subject.mass_kg = 70;
    return BodyModel::compile(spec);
  }();
  return m;
}

class MemorySink final : public RecordSink {
 public:
  void publish(const std::string& json) override {
    std::lock_guard<std::mutex> lock(mutex_);
    lines_.push_back(nlohmann::json::parse(json));
  }
  [[nodiscard]] std::string describe() const override { return "memory"; }
  std::vector<nlohmann::json> frames() {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<nlohmann::json> out;
    for (const auto& j : lines_)
      if (j["type"] == "frame") out.push_back(j);
    return out;
  }
  std::vector<nlohmann::json> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  std::mutex mutex_;
  std::vector<nlohmann::json> lines_;
};

MarkerFrame frame_of(int k, std::uint64_t number) {
  MarkerFrame f;
  f.frame = number;
  const int M = walk().markers.markers();
  f.markers_W.assign(walk().markers.positions_W.begin() + k * M, walk().markers.positions_W.begin() + (k + 1) * M);
  return f;
}

// Runs the stream on `source` in a thread until it has been idle for two seconds.
struct Running {
  Running(PacketSource& source, MemorySink& sink, StreamOptions o = {}) {
    o.rate_hz = 120;
    o.idle_timeout_s = 2.0;
    o.queue_frames = 1000;  // these tests send faster than real time; nothing is to be dropped
    thread = std::thread([&, o] { stats = run_stream(model(), Params{}, o, source, sink); });
  }
  StreamStats join() {
    thread.join();
    return stats;
  }
  std::thread thread;
  StreamStats stats;
};

void expect_equal_to_the_offline_causal_run(const std::vector<nlohmann::json>& frames, int n) {
  const auto offline = live_analyze_trial(model(), Params{}, LiveOptions{}, walk());
  ASSERT_EQ(static_cast<int>(frames.size()), n);
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(frames[static_cast<std::size_t>(k)]["frame"].get<int>(), k);  // every frame, in order
    const std::vector<double> q = frames[static_cast<std::size_t>(k)]["q"];
    const Eigen::VectorXd& expected = offline[static_cast<std::size_t>(k)].pose.q;
    for (int i = 0; i < expected.size(); ++i) ASSERT_EQ(q[static_cast<std::size_t>(i)], expected[i]) << "frame " << k << " dof " << i;
    if (k > 0) {
      const std::vector<double> tau = frames[static_cast<std::size_t>(k)]["tau"];
      for (int i = 0; i < expected.size(); ++i) ASSERT_EQ(tau[static_cast<std::size_t>(i)], offline[static_cast<std::size_t>(k)].tau_nm[i]);
    }
  }
}

TEST(StreamRunner, UdpLoopbackGivesTheOfflineCausalRunExactly) {
  auto source = open_source("udp://127.0.0.1:0");
  const int port = bound_udp_port(*source);
  ASSERT_GT(port, 0);
  MemorySink sink;
  Running run(*source, sink);
  UdpSender sender("127.0.0.1", port);
  sender.send(encode_labels(walk().markers.labels));
  const int n = 150;
  sender.send(encode_frame(frame_of(0, 0)));
  // The first frame places and settles the body; the others follow once its record is out.
  for (int wait = 0; wait < 1000 && sink.frames().empty(); ++wait) std::this_thread::sleep_for(10ms);
  for (int k = 1; k < n; ++k) {
    sender.send(encode_frame(frame_of(k, static_cast<std::uint64_t>(k))));
    std::this_thread::sleep_for(1ms);
  }
  const StreamStats stats = run.join();
  EXPECT_EQ(stats.frames_received, n);
  EXPECT_EQ(stats.dropped_late + stats.dropped_queue + stats.dropped_start + stats.bad_packets, 0);
  // Every record after the start is timed (the start's own is not).
  EXPECT_GE(static_cast<int>(stats.latency_ms.size()), n - 2);
  EXPECT_EQ(stats.latency_ms.size(), stats.processing_ms.size());
  expect_equal_to_the_offline_causal_run(sink.frames(), n);
  EXPECT_EQ(sink.lines().front()["type"], "header");
}

TEST(StreamRunner, ZeroMqLoopbackGivesTheOfflineCausalRunExactly) {
  zmq::context_t context;
  zmq::socket_t pub(context, zmq::socket_type::pub);
  pub.bind("tcp://127.0.0.1:*");
  const std::string endpoint = pub.get(zmq::sockopt::last_endpoint);  // tcp://127.0.0.1:PORT
  auto source = open_source("zmq+tcp://" + endpoint.substr(6));
  MemorySink sink;
  Running run(*source, sink);
  std::this_thread::sleep_for(300ms);  // the subscription reaches the publisher
  auto send = [&](const std::vector<std::uint8_t>& b) { (void)pub.send(zmq::buffer(b), zmq::send_flags::none); };
  send(encode_labels(walk().markers.labels));
  const int n = 100;
  for (int k = 0; k < n; ++k) send(encode_frame(frame_of(k, static_cast<std::uint64_t>(k))));
  const StreamStats stats = run.join();
  EXPECT_EQ(stats.frames_received, n);
  expect_equal_to_the_offline_causal_run(sink.frames(), n);
}

TEST(StreamRunner, GarbageIsCountedAndTheStreamGoesOn) {
  auto source = open_source("udp://127.0.0.1:0");
  MemorySink sink;
  Running run(*source, sink);
  UdpSender sender("127.0.0.1", bound_udp_port(*source));
  sender.send(encode_labels(walk().markers.labels));
  for (int k = 0; k < 20; ++k) sender.send(encode_frame(frame_of(k, static_cast<std::uint64_t>(k))));
  sender.send({'H', 'D'});                            // short
  sender.send(std::vector<std::uint8_t>(500, 0xAB));  // noise
  MarkerFrame few = frame_of(20, 20);
  few.markers_W.resize(5);
  sender.send(encode_frame(few));  // the wrong marker count
  MarkerFrame storm = frame_of(20, 20);
  for (Vec3& m : storm.markers_W) m.setConstant(std::nan(""));
  sender.send(encode_frame(storm));             // every marker missing: processed, released
  sender.send(encode_frame(frame_of(10, 10)));  // late
  for (int k = 21; k < 40; ++k) sender.send(encode_frame(frame_of(k, static_cast<std::uint64_t>(k))));
  const StreamStats stats = run.join();
  EXPECT_EQ(stats.bad_packets, 2);
  EXPECT_EQ(stats.wrong_marker_count, 1);
  EXPECT_EQ(stats.dropped_late, 1);
  EXPECT_EQ(stats.records_published, 40);
  for (const auto& f : sink.frames()) EXPECT_TRUE(f["q"][0].is_number());
}

TEST(StreamRunner, ItResumesAfterASenderRestart) {
  auto source = open_source("udp://127.0.0.1:0");
  MemorySink sink;
  Running run(*source, sink);
  const int port = bound_udp_port(*source);
  for (int session = 0; session < 2; ++session) {
    UdpSender sender("127.0.0.1", port);  // a new sender process, numbering from 0 again
    sender.send(encode_labels(walk().markers.labels));
    for (int k = 0; k < 30; ++k) sender.send(encode_frame(frame_of(k, static_cast<std::uint64_t>(k))));
    std::this_thread::sleep_for(100ms);
  }
  const StreamStats stats = run.join();
  EXPECT_EQ(stats.restarts, 1);
  EXPECT_EQ(stats.records_published, 60);
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), 60u);
  EXPECT_EQ(frames[30]["frame"], 0);
  EXPECT_EQ(frames[30]["q"], frames[0]["q"]);  // a fresh analysis: the same numbers again
}

TEST(StreamRunner, AReplaySourceEndsAndPublishesEveryFrame) {
  auto source = open_source("replay:" + test::source_dir() + "/data/trials/cmu-02_01-walk.c3d?fast");
  EXPECT_EQ(source->rate_hz(), 120.0);
  MemorySink sink;
  StreamOptions o;
  o.live.delay_frames = 1;
  o.queue_frames = 1000;
  const StreamStats stats = run_stream(model(), Params{}, o, *source, sink);
  EXPECT_EQ(stats.records_published, walk().markers.frames());
  EXPECT_EQ(sink.lines().front()["delay_frames"], 1);
  // With a delay, too, the stream gives the offline causal run of the same options exactly.
  const auto offline = live_analyze_trial(model(), Params{}, o.live, walk());
  const auto frames = sink.frames();
  ASSERT_EQ(frames.size(), offline.size());
  for (std::size_t k = 1; k < frames.size(); ++k) {
    const std::vector<double> tau = frames[k]["tau"];
    for (int i = 0; i < offline[k].tau_nm.size(); ++i) ASSERT_EQ(tau[static_cast<std::size_t>(i)], offline[k].tau_nm[i]) << k;
  }
  EXPECT_THROW(open_source("replay:/no/such.c3d"), InputError);
  EXPECT_THROW(open_source("tcp://x"), InputError);
  EXPECT_THROW(open_sink("jsonl:"), InputError);
}

}  // namespace
}  // namespace hdm
