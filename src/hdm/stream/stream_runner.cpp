#include "hdm/stream/stream_runner.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "hdm/core/error.h"
#include "hdm/stream/frame_protocol.h"

namespace hdm {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t micros(Clock::time_point t) {
  return std::chrono::duration_cast<std::chrono::microseconds>(t.time_since_epoch()).count();
}

struct Item {
  StreamPacket packet;
  Clock::time_point received;
};

nlohmann::json vec(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

namespace {
double percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto k =
      static_cast<std::size_t>(std::clamp(std::ceil(p * static_cast<double>(v.size())) - 1.0, 0.0, static_cast<double>(v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}
}  // namespace

double StreamStats::percentile_ms(double p) const {
  return percentile(latency_ms, p);
}
double StreamStats::processing_percentile_ms(double p) const {
  return percentile(processing_ms, p);
}

nlohmann::json live_header_json(const LiveAnalyzer& live, double rate_hz, const LiveOptions& options) {
  return {{"type", "header"},
          {"rate_hz", rate_hz},
          {"delay_frames", options.delay_frames},
          {"filter_hz", options.filter_hz},
          {"support", std::string(support_name(options.support))},
          {"labels", live.labels()},
          {"dof_names", live.dof_names()},
          {"joint_names", live.joint_names()},
          {"foot_names", live.foot_names()},
          {"units",
           {{"q", "rad"},
            {"root", "m, quaternion w x y z"},
            {"tau", "N m"},
            {"grf", "N"},
            {"cop", "m"},
            {"residual", "N (tx ty tz), N m (pitch roll yaw)"},
            {"joint_power", "W"},
            {"work", "J"},
            {"times", "us (capture: the sender's clock; receive and publish: this process's steady clock)"}}}};
}

nlohmann::json live_record_json(const LiveRecord& r, std::int64_t receive_us, std::int64_t publish_us) {
  nlohmann::json j = {{"type", "frame"},
                      {"frame", r.frame},
                      {"capture_time_us", r.capture_time_us},
                      {"receive_time_us", receive_us},
                      {"publish_time_us", publish_us},
                      {"q", vec(r.pose.q)},
                      {"root",
                       {r.pose.root_position_W.x(), r.pose.root_position_W.y(), r.pose.root_position_W.z(), r.pose.root_orientation_W.w(),
                        r.pose.root_orientation_W.x(), r.pose.root_orientation_W.y(), r.pose.root_orientation_W.z()}},
                      {"marker_rms_m", number(r.marker_rms_m)},
                      {"has_dynamics", r.has_dynamics}};
  nlohmann::json grf = nlohmann::json::array(), cop = nlohmann::json::array();
  for (const PlateSample& f : r.feet) {
    grf.push_back({f.force_W.x(), f.force_W.y(), f.force_W.z()});
    cop.push_back({number(f.cop_W.x()), number(f.cop_W.y()), number(f.cop_W.z())});
  }
  j["tau"] = vec(r.tau_nm);
  j["grf"] = grf;
  j["cop"] = cop;
  j["residual"] = std::vector<double>(r.residual.begin(), r.residual.end());
  j["joint_power"] = vec(r.joint_power_w);
  j["work_positive_j"] = vec(r.positive_work_j);
  j["work_negative_j"] = vec(r.negative_work_j);
  j["total_positive_work_j"] = r.total_positive_work_j;
  j["total_negative_work_j"] = r.total_negative_work_j;
  return j;
}

nlohmann::json stream_stats_json(const StreamStats& s) {
  return {{"packets", s.packets},
          {"frames_received", s.frames_received},
          {"frames_processed", s.frames_processed},
          {"records_published", s.records_published},
          {"dropped_late", s.dropped_late},
          {"dropped_queue", s.dropped_queue},
          {"bad_packets", s.bad_packets},
          {"wrong_marker_count", s.wrong_marker_count},
          {"restarts", s.restarts},
          {"last_error", s.last_error},
          {"dropped_start", s.dropped_start},
          {"gaps", s.gaps},
          {"queue_depth_max", s.queue_depth_max},
          {"processing_p50_ms", number(s.processing_percentile_ms(0.5))},
          {"processing_p99_ms", number(s.processing_percentile_ms(0.99))},
          {"processing_max_ms", number(s.processing_percentile_ms(1.0))},
          {"latency_p50_ms", number(s.percentile_ms(0.5))},
          {"latency_p99_ms", number(s.percentile_ms(0.99))},
          {"latency_max_ms", number(s.percentile_ms(1.0))},
          {"seconds", s.seconds}};
}

std::string stream_stats_text(const StreamStats& s) {
  return fmt::format(
      "stream: {} records from {} frames in {:.1f} s; latency receive->publish p50 {:.3f} ms, p99 {:.3f} ms, max {:.3f} ms (processing "
      "p50 {:.3f}, p99 {:.3f} ms); dropped {} late, {} behind (queue max {}), {} during the start; {} bad packets, {} with the wrong "
      "marker count{}; {} gaps; {} restarts",
      s.records_published, s.frames_received, s.seconds, s.percentile_ms(0.5), s.percentile_ms(0.99), s.percentile_ms(1.0),
      s.processing_percentile_ms(0.5), s.processing_percentile_ms(0.99), s.dropped_late, s.dropped_queue, s.queue_depth_max,
      s.dropped_start, s.bad_packets, s.wrong_marker_count, s.last_error.empty() ? "" : " (last: " + s.last_error + ")", s.gaps,
      s.restarts);
}

StreamStats run_stream(const BodyModel& model, const Params& params, const StreamOptions& options, PacketSource& source, RecordSink& sink,
                       const std::atomic<bool>* stop, const std::function<void(const StreamStats&)>& on_second) {
  const double rate = options.rate_hz > 0 ? options.rate_hz : source.rate_hz();
  if (!(rate > 0 && std::isfinite(rate))) fail("stream: give the frame rate (--rate HZ) for {}", source.describe());
  std::vector<std::string> default_labels = options.labels;
  if (default_labels.empty())
    for (const Marker& m : model.markers()) default_labels.push_back(m.name);

  StreamStats stats;
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<Item> queue;
  std::atomic<bool> done{false};
  bool started = false;            // the first record is out (under the mutex)
  Clock::time_point started_at{};  // when
  std::exception_ptr receive_error;
  const auto t_start = Clock::now();

  // The receiving thread: decode, count, queue; never blocks longer than 20 ms.
  std::thread receiver([&] {
    try {
      std::vector<std::uint8_t> bytes;
      auto last_packet = Clock::now();
      bool any = false;
      while (!done && !(stop && *stop)) {
        if (!source.receive(bytes, std::chrono::milliseconds(20))) {
          if (source.finished()) break;
          if (any && options.idle_timeout_s > 0 &&
              std::chrono::duration<double>(Clock::now() - last_packet).count() > options.idle_timeout_s)
            break;
          continue;
        }
        const auto now = Clock::now();
        last_packet = now;
        any = true;
        Item item;
        item.received = now;
        std::string error;
        const bool ok = decode_packet(bytes, item.packet, error);
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.packets;
        if (!ok) {
          ++stats.bad_packets;
          stats.last_error = error;
          continue;
        }
        if (item.packet.kind == PacketKind::kFrame) {
          ++stats.frames_received;
          // Behind: the oldest frames go, the labels stay (they change what the frames mean).
          std::size_t frames = 0;
          for (const Item& i : queue) frames += i.packet.kind == PacketKind::kFrame;
          // During the start (the first frame placed and settled, a few hundred ms) the frames wait,
          // up to ten seconds of them: the analysis catches up after it, with no gap.
          const std::size_t limit = started ? options.queue_frames : static_cast<std::size_t>(std::max(10.0 * rate, 16.0));
          while (frames >= limit) {
            const auto it = std::find_if(queue.begin(), queue.end(), [](const Item& i) { return i.packet.kind == PacketKind::kFrame; });
            queue.erase(it);
            --frames;
            ++(started ? stats.dropped_queue : stats.dropped_start);
          }
        }
        queue.push_back(std::move(item));
        stats.queue_depth_max = std::max(stats.queue_depth_max, queue.size());
        ready.notify_one();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      receive_error = std::current_exception();
    }
    std::lock_guard<std::mutex> lock(mutex);
    done = true;
    ready.notify_one();
  });

  std::optional<LiveAnalyzer> live;
  std::vector<std::string> labels = default_labels;
  std::optional<std::uint64_t> last_frame;
  auto last_report = Clock::now();
  auto start_analysis = [&](const std::vector<std::string>& l) {
    if (live) ++stats.restarts, stats.gaps += live->gaps();
    labels = l;
    live.emplace(model, params, options.live, labels, rate);
    last_frame.reset();
    sink.publish(live_header_json(*live, rate, options.live).dump());
  };
  // `received`: when the record's own frame arrived; `trigger`: when the frame that completed it arrived
  // (the same with no delay), from which the processing latency is measured.
  // (The records the delay still held at the end have no trigger: they are not timed.)
  auto publish = [&](const LiveRecord& r, Clock::time_point received, std::optional<Clock::time_point> trigger, Clock::time_point taken) {
    const auto now = Clock::now();
    sink.publish(live_record_json(r, micros(received), micros(now)).dump());
    const auto out = Clock::now();
    std::lock_guard<std::mutex> lock(mutex);
    ++stats.records_published;
    if (trigger && started && *trigger > started_at) {
      stats.latency_ms.push_back(std::chrono::duration<double, std::milli>(out - *trigger).count());
      stats.processing_ms.push_back(std::chrono::duration<double, std::milli>(out - taken).count());
    }
    // The start ends once the first record is out and the frames that waited for it are caught up.
    if (!started && std::count_if(queue.begin(), queue.end(), [](const Item& i) { return i.packet.kind == PacketKind::kFrame; }) <=
                        static_cast<std::ptrdiff_t>(options.queue_frames))
      started = true, started_at = out;
  };
  long r_count_header = 0;                         // the record count at which the header was last repeated
  std::deque<Clock::time_point> pending_received;  // receive times of the frames the delay holds back
  try {
    while (true) {
      Item item;
      {
        std::unique_lock<std::mutex> lock(mutex);
        ready.wait_for(lock, std::chrono::milliseconds(50), [&] { return !queue.empty() || done; });
        if (queue.empty()) {
          if (done) break;
        } else {
          item = std::move(queue.front());
          queue.pop_front();
        }
      }
      if (on_second && Clock::now() - last_report >= std::chrono::seconds(1)) {
        last_report = Clock::now();
        StreamStats copy;
        {
          std::lock_guard<std::mutex> lock(mutex);
          copy = stats;
        }
        copy.seconds = std::chrono::duration<double>(last_report - t_start).count();
        on_second(copy);
      }
      if (item.received == Clock::time_point{}) continue;  // woke without a packet
      if (item.packet.kind == PacketKind::kLabels) {
        start_analysis(item.packet.labels);
        pending_received.clear();
        continue;
      }
      const auto taken = Clock::now();
      MarkerFrame& f = item.packet.frame;
      if (f.markers_W.size() != labels.size()) {
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.wrong_marker_count;
        stats.last_error = fmt::format("frame {} has {} markers, the labels name {}", f.frame, f.markers_W.size(), labels.size());
        continue;
      }
      if (!live) start_analysis(labels);
      if (last_frame && f.frame <= *last_frame) {
        if (*last_frame - f.frame > static_cast<std::uint64_t>(rate)) {
          start_analysis(labels);  // the sender restarted its numbering
          pending_received.clear();
        } else {
          std::lock_guard<std::mutex> lock(mutex);
          ++stats.dropped_late;
          continue;
        }
      }
      last_frame = f.frame;
      pending_received.push_back(item.received);
      // The header again once a second of records, so that a subscriber that joins late learns the names.
      if (stats.records_published > 0 && stats.records_published % std::max(1L, std::lround(rate)) == 0 &&
          r_count_header != stats.records_published) {
        r_count_header = stats.records_published;
        sink.publish(live_header_json(*live, rate, options.live).dump());
      }
      const LiveRecord* r = live->push(f);
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++stats.frames_processed;
      }
      if (r) {
        publish(*r, pending_received.front(), item.received, taken);
        pending_received.pop_front();
      }
      if (options.max_frames >= 0 && stats.records_published >= options.max_frames) break;
    }
    if (live && (options.max_frames < 0 || stats.records_published < options.max_frames))
      for (const LiveRecord& r : live->flush()) {
        const auto received = pending_received.empty() ? Clock::now() : pending_received.front();
        publish(r, received, std::nullopt, Clock::now());
        if (!pending_received.empty()) pending_received.pop_front();
      }
  } catch (...) {
    done = true;
    receiver.join();
    throw;
  }
  done = true;
  receiver.join();
  if (receive_error) std::rethrow_exception(receive_error);
  if (live) stats.gaps += live->gaps();
  stats.seconds = std::chrono::duration<double>(Clock::now() - t_start).count();
  return stats;
}

}  // namespace hdm
