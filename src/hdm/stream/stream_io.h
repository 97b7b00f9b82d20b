#pragma once
// Where `hdm stream` reads marker packets and writes its records (docs/stream.md):
//
//   sources  udp://HOST:PORT         binds HOST:PORT and reads datagrams (PORT 0: any free port)
//            zmq+tcp://HOST:PORT     a ZeroMQ SUB socket connected to the sender's PUB at HOST:PORT
//            replay:FILE[?rate=R&loop]  a trial played at its own rate (or R Hz), as a live source
//   sinks    jsonl:-  jsonl:FILE      one JSON object a line (stdout, or a file)
//            udp://HOST:PORT         one JSON object a datagram
//            zmq+tcp://HOST:PORT     a ZeroMQ PUB socket bound at HOST:PORT, one JSON object a message
//
// Every socket is non-blocking behind a timeout, so a sender that stops never hangs the stream.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "hdm/io/motion_data.h"

namespace hdm {

class PacketSource {
 public:
  virtual ~PacketSource() = default;
  // Waits up to `timeout` for the next packet: true with its bytes, false when none came. Throws
  // hdm::Error when the source itself failed.
  virtual bool receive(std::vector<std::uint8_t>& bytes, std::chrono::milliseconds timeout) = 0;
  // True once a source with an end (a replay without loop) has given its last packet.
  [[nodiscard]] virtual bool finished() const { return false; }
  // The frame rate the source knows (a replay's), 0 when it does not.
  [[nodiscard]] virtual double rate_hz() const { return 0.0; }
  [[nodiscard]] virtual std::string describe() const = 0;
};

class RecordSink {
 public:
  virtual ~RecordSink() = default;
  // Publishes one record (a JSON object, without the newline). Throws hdm::Error when the sink failed.
  virtual void publish(const std::string& json) = 0;
  [[nodiscard]] virtual std::string describe() const = 0;
};

// Throws hdm::InputError naming the URL when it cannot be parsed or opened.
std::unique_ptr<PacketSource> open_source(const std::string& url);
// A replay of a trial already read, at rate_hz (its own when 0), looping or not, paced in real time
// or as fast as it is read (`fast`).
std::unique_ptr<PacketSource> replay_source(Trial trial, double rate_hz, bool loop, bool fast);

// A sink that keeps nothing (the records are still serialized): for benchmarks.
class NullSink final : public RecordSink {
 public:
  void publish(const std::string& json) override { bytes_ += json.size(); }
  [[nodiscard]] std::string describe() const override { return "null"; }
  [[nodiscard]] std::size_t bytes() const { return bytes_; }

 private:
  std::size_t bytes_ = 0;
};
std::unique_ptr<RecordSink> open_sink(const std::string& url);

// The sending side of a source (hdm stream-send, the tests): marker packets to udp:// or zmq+tcp://.
class PacketSender {
 public:
  virtual ~PacketSender() = default;
  virtual void send(const std::vector<std::uint8_t>& bytes) = 0;
};

// udp://HOST:PORT (one datagram a packet) or zmq+tcp://HOST:PORT (a PUB socket bound there, given a
// moment for subscribers to connect). Throws hdm::InputError naming the URL when it cannot be parsed
// or opened.
std::unique_ptr<PacketSender> open_packet_sender(const std::string& url);

// A UDP sender of marker packets: sends each packet as one datagram.
class UdpSender final : public PacketSender {
 public:
  UdpSender(const std::string& host, int port);
  ~UdpSender() override;
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;
  void send(const std::vector<std::uint8_t>& bytes) override;

 private:
  int fd_ = -1;
  std::vector<std::uint8_t> address_;
};

// The port a udp:// source bound (for PORT 0), -1 for other sources.
int bound_udp_port(const PacketSource& source);

}  // namespace hdm
