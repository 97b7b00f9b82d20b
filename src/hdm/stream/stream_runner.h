#pragma once
// `hdm stream`'s loop (docs/stream.md): a receiving thread reads packets from a source into a short
// queue; the calling thread takes the newest frames from it, runs the live analysis and publishes each
// record, timing receive -> publish.
//
// Policy, stated: a frame whose number is not above the last one taken is late and dropped; when the
// queue holds more than queue_frames frames the oldest are dropped (the analysis keeps up with the
// newest; while the first frame is placed and settled, up to ten seconds of frames wait instead, and
// are caught up with after it); a gap in the frame numbers restarts inverse dynamics (live_analysis.h); a packet that does not decode, or a
// frame whose marker count differs from the labels', is a counted error. A labels packet (re)starts the analysis with its order; so does a
// frame number that goes back by more than a second's frames (a sender that restarted without one). Every drop and error is counted;
// nothing stops the stream but the end of a replay, max_frames, the idle timeout or the stop flag.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "hdm/stream/live_analysis.h"
#include "hdm/stream/stream_io.h"

namespace hdm {

struct StreamOptions {
  LiveOptions live;
  double rate_hz = 0.0;             // the frames' rate; 0: the source's (a replay's)
  std::vector<std::string> labels;  // the marker order until a labels packet; empty: the model's markers
  std::size_t queue_frames = 4;
  long max_frames = -1;         // stop after publishing this many records (-1: no limit)
  double idle_timeout_s = 0.0;  // stop when nothing arrives for this long after the first packet (0: never)
};

struct StreamStats {
  long packets = 0;  // received
  long frames_received = 0;
  long frames_processed = 0;
  long records_published = 0;
  long dropped_late = 0;        // not newer than the last frame taken
  long dropped_queue = 0;       // pushed out of a full queue by newer frames
  long bad_packets = 0;         // did not decode
  long wrong_marker_count = 0;  // decoded, but not as many markers as the labels
  long restarts = 0;            // the analysis started again (labels, or a sender that restarted)
  std::string last_error;       // the last refused packet's reason
  long dropped_start = 0;       // pushed out while the first frame was placed and settled (beyond 10 s of frames)
  long gaps = 0;                // records after a gap in the frame numbers (no dynamics; live_analysis.h)
  std::size_t queue_depth_max = 0;
  // Per record whose frame arrived after the first record was out (the start's backlog is not timed):
  std::vector<double> latency_ms;     // receive -> publish
  std::vector<double> processing_ms;  // taken off the queue -> published (the analysis and the sink)
  double seconds = 0.0;
  [[nodiscard]] double percentile_ms(double p) const;  // of latency_ms; 0 <= p <= 1; NaN without records
  [[nodiscard]] double processing_percentile_ms(double p) const;
};

// Runs until the source ends, max_frames, the idle timeout or *stop; `on_second` (when given) gets the
// stats once a second. Throws hdm::Error for unusable options or a source or sink that failed.
StreamStats run_stream(const BodyModel& model, const Params& params, const StreamOptions& options, PacketSource& source, RecordSink& sink,
                       const std::atomic<bool>* stop = nullptr, const std::function<void(const StreamStats&)>& on_second = {});

// The published objects: {"type": "header", ...} at each (re)start and again after every second of
// records (for subscribers that join late), and {"type": "frame", ...} per record.
nlohmann::json live_header_json(const LiveAnalyzer& live, double rate_hz, const LiveOptions& options);
nlohmann::json live_record_json(const LiveRecord& record, std::int64_t receive_us, std::int64_t publish_us);
nlohmann::json stream_stats_json(const StreamStats& stats);
std::string stream_stats_text(const StreamStats& stats);

}  // namespace hdm
