#include "hdm/stream/stream_io.h"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>
#include <zmq.hpp>

#include "hdm/core/error.h"
#include "hdm/io/trial_io.h"
#include "hdm/stream/frame_protocol.h"

namespace hdm {
namespace {

struct HostPort {
  std::string host;
  int port = 0;
};

HostPort parse_host_port(const std::string& url, const std::string& rest) {
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) throw InputError(fmt::format("{}: write HOST:PORT, e.g. 127.0.0.1:9870", url));
  HostPort hp{rest.substr(0, colon), 0};
  const std::string port = rest.substr(colon + 1);
  char* end = nullptr;
  const long p = std::strtol(port.c_str(), &end, 10);
  if (port.empty() || *end != '\0' || p < 0 || p > 65535) throw InputError(fmt::format("{}: '{}' is not a port (0-65535)", url, port));
  hp.port = static_cast<int>(p);
  return hp;
}

sockaddr_in resolve(const std::string& url, const HostPort& hp) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  const std::string host = hp.host == "*" ? "0.0.0.0" : hp.host;
  if (const int rc = getaddrinfo(host.c_str(), nullptr, &hints, &found); rc != 0 || !found)
    throw InputError(fmt::format("{}: cannot resolve '{}': {}", url, hp.host, gai_strerror(rc)));
  sockaddr_in a{};
  std::memcpy(&a, found->ai_addr, sizeof a);
  freeaddrinfo(found);
  a.sin_port = htons(static_cast<std::uint16_t>(hp.port));
  return a;
}

class UdpSource final : public PacketSource {
 public:
  explicit UdpSource(const std::string& url) : url_(url) {
    const HostPort hp = parse_host_port(url, url.substr(6));
    const sockaddr_in a = resolve(url, hp);
    fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw InputError(fmt::format("{}: cannot make a UDP socket: {}", url, std::strerror(errno)));
    const int buffer = 4 << 20;
    setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    if (bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      close(fd_);
      throw InputError(fmt::format("{}: cannot bind {}:{}: {}", url, hp.host, hp.port, std::strerror(e)));
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
    port_ = ntohs(bound.sin_port);
    buffer_.resize(65536);
  }
  ~UdpSource() override { close(fd_); }
  bool receive(std::vector<std::uint8_t>& bytes, std::chrono::milliseconds timeout) override {
    pollfd p{fd_, POLLIN, 0};
    const int rc = poll(&p, 1, static_cast<int>(timeout.count()));
    if (rc < 0 && errno == EINTR) return false;
    if (rc < 0) throw Error(fmt::format("{}: poll failed: {}", url_, std::strerror(errno)));
    if (rc == 0) return false;
    const ssize_t n = recv(fd_, buffer_.data(), buffer_.size(), 0);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return false;
      throw Error(fmt::format("{}: receive failed: {}", url_, std::strerror(errno)));
    }
    bytes.assign(buffer_.begin(), buffer_.begin() + n);
    return true;
  }
  [[nodiscard]] std::string describe() const override { return fmt::format("udp://{} (port {})", url_.substr(6), port_); }
  int port_ = 0;

 private:
  std::string url_;
  int fd_ = -1;
  std::vector<std::uint8_t> buffer_;
};

class ZmqSource final : public PacketSource {
 public:
  explicit ZmqSource(const std::string& url) : url_(url), socket_(context_, zmq::socket_type::sub) {
    const HostPort hp = parse_host_port(url, url.substr(10));
    try {
      socket_.set(zmq::sockopt::subscribe, "");
      socket_.set(zmq::sockopt::rcvhwm, 1000);
      socket_.connect(fmt::format("tcp://{}:{}", hp.host, hp.port));
    } catch (const zmq::error_t& e) {
      throw InputError(fmt::format("{}: cannot connect: {}", url, e.what()));
    }
  }
  bool receive(std::vector<std::uint8_t>& bytes, std::chrono::milliseconds timeout) override {
    zmq::pollitem_t item{static_cast<void*>(socket_), 0, ZMQ_POLLIN, 0};
    try {
      if (zmq::poll(&item, 1, timeout) == 0) return false;
      zmq::message_t msg;
      if (!socket_.recv(msg, zmq::recv_flags::dontwait)) return false;
      const auto* p = static_cast<const std::uint8_t*>(msg.data());
      bytes.assign(p, p + msg.size());
      return true;
    } catch (const zmq::error_t& e) {
      if (e.num() == EINTR) return false;
      throw Error(fmt::format("{}: receive failed: {}", url_, e.what()));
    }
  }
  [[nodiscard]] std::string describe() const override { return url_; }

 private:
  std::string url_;
  zmq::context_t context_;
  zmq::socket_t socket_;
};

class ReplaySource final : public PacketSource {
 public:
  ReplaySource(Trial trial, double rate_hz, bool loop, bool fast)
      : url_("replay:" + trial.source_path),
        trial_(std::move(trial)),
        rate_(rate_hz > 0 ? rate_hz : trial_.markers.rate_hz),
        loop_(loop),
        fast_(fast) {
    if (trial_.markers.frames() < 1) throw InputError(fmt::format("{}: the trial has no frames", url_));
  }
  explicit ReplaySource(const std::string& url) : url_(url) {
    std::string rest = url.substr(7);
    std::string query;
    if (const auto q = rest.find('?'); q != std::string::npos) query = rest.substr(q + 1), rest = rest.substr(0, q);
    if (rest.empty()) throw InputError(fmt::format("{}: name the trial, e.g. replay:walk.c3d?rate=120", url));
    trial_ = read_trial(rest);
    rate_ = trial_.markers.rate_hz;
    std::size_t pos = 0;
    while (pos <= query.size() && !query.empty()) {
      const auto amp = query.find('&', pos);
      const std::string item = query.substr(pos, amp == std::string::npos ? std::string::npos : amp - pos);
      if (item == "loop") {
        loop_ = true;
      } else if (item.rfind("rate=", 0) == 0) {
        char* end = nullptr;
        rate_ = std::strtod(item.c_str() + 5, &end);
        if (*end != '\0' || !(rate_ > 0 && rate_ <= 10000))
          throw InputError(fmt::format("{}: rate '{}' is not 0 to 10000 Hz", url, item.substr(5)));
      } else if (item == "fast") {
        fast_ = true;
      } else if (!item.empty()) {
        throw InputError(fmt::format("{}: unknown option '{}' (rate=HZ, loop, fast)", url, item));
      }
      if (amp == std::string::npos) break;
      pos = amp + 1;
    }
    if (trial_.markers.frames() < 1) throw InputError(fmt::format("{}: the trial has no frames", url));
  }
  bool receive(std::vector<std::uint8_t>& bytes, std::chrono::milliseconds timeout) override {
    if (!sent_labels_) {
      bytes = encode_labels(trial_.markers.labels);
      sent_labels_ = true;
      start_ = std::chrono::steady_clock::now();
      return true;
    }
    if (finished()) {
      std::this_thread::sleep_for(timeout);
      return false;
    }
    if (!fast_) {
      const auto due =
          start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(next_ / rate_));
      const auto now = std::chrono::steady_clock::now();
      if (due > now + timeout) {
        std::this_thread::sleep_for(timeout);
        return false;
      }
      std::this_thread::sleep_until(due);
    }
    const MarkerFrame f = trial_frame(trial_.markers, next_, rate_);
    bytes = encode_frame(f);
    ++next_;
    return true;
  }
  [[nodiscard]] bool finished() const override {
    return sent_labels_ && !loop_ && next_ >= static_cast<std::uint64_t>(trial_.markers.frames());
  }
  [[nodiscard]] double rate_hz() const override { return rate_; }
  [[nodiscard]] std::string describe() const override { return url_; }

 private:
  std::string url_;
  Trial trial_;
  double rate_ = 0.0;
  bool loop_ = false, fast_ = false, sent_labels_ = false;
  std::uint64_t next_ = 0;
  std::chrono::steady_clock::time_point start_;
};

class JsonlSink final : public RecordSink {
 public:
  explicit JsonlSink(const std::string& url) : url_(url) {
    const std::string path = url.substr(6);
    if (path.empty()) throw InputError(fmt::format("{}: write jsonl:- (stdout) or jsonl:FILE", url));
    if (path == "-") {
      file_ = stdout;
    } else {
      file_ = std::fopen(path.c_str(), "we");
      if (!file_) throw InputError(fmt::format("{}: cannot open '{}' for writing: {}", url, path, std::strerror(errno)));
      owned_ = true;
    }
  }
  ~JsonlSink() override {
    if (owned_) std::fclose(file_);
  }
  void publish(const std::string& json) override {
    if (std::fwrite(json.data(), 1, json.size(), file_) != json.size() || std::fputc('\n', file_) == EOF || std::fflush(file_) != 0)
      throw Error(fmt::format("{}: write failed: {}", url_, std::strerror(errno)));
  }
  [[nodiscard]] std::string describe() const override { return url_; }

 private:
  std::string url_;
  std::FILE* file_ = nullptr;
  bool owned_ = false;
};

class UdpSink final : public RecordSink {
 public:
  explicit UdpSink(const std::string& url) : url_(url), sender_(parse(url).host, parse(url).port) {}
  void publish(const std::string& json) override { sender_.send(std::vector<std::uint8_t>(json.begin(), json.end())); }
  [[nodiscard]] std::string describe() const override { return url_; }

 private:
  static HostPort parse(const std::string& url) { return parse_host_port(url, url.substr(6)); }
  std::string url_;
  UdpSender sender_;
};

class ZmqSink final : public RecordSink {
 public:
  explicit ZmqSink(const std::string& url) : url_(url), socket_(context_, zmq::socket_type::pub) {
    const HostPort hp = parse_host_port(url, url.substr(10));
    try {
      socket_.set(zmq::sockopt::sndhwm, 1000);
      socket_.bind(fmt::format("tcp://{}:{}", hp.host, hp.port));
    } catch (const zmq::error_t& e) {
      throw InputError(fmt::format("{}: cannot bind: {}", url, e.what()));
    }
  }
  void publish(const std::string& json) override {
    try {
      (void)socket_.send(zmq::buffer(json), zmq::send_flags::dontwait);  // no subscriber or a full queue: dropped, as PUB does
    } catch (const zmq::error_t& e) {
      throw Error(fmt::format("{}: send failed: {}", url_, e.what()));
    }
  }
  [[nodiscard]] std::string describe() const override { return url_; }

 private:
  std::string url_;
  zmq::context_t context_;
  zmq::socket_t socket_;
};

class ZmqSender final : public PacketSender {
 public:
  explicit ZmqSender(const std::string& url) : socket_(context_, zmq::socket_type::pub) {
    const HostPort hp = parse_host_port(url, url.substr(10));
    try {
      socket_.bind(fmt::format("tcp://{}:{}", hp.host, hp.port));
    } catch (const zmq::error_t& e) {
      throw InputError(fmt::format("{}: cannot bind: {}", url, e.what()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let subscribers connect (PUB drops before that)
  }
  void send(const std::vector<std::uint8_t>& bytes) override { (void)socket_.send(zmq::buffer(bytes), zmq::send_flags::none); }

 private:
  zmq::context_t context_;
  zmq::socket_t socket_;
};

}  // namespace

std::unique_ptr<PacketSender> open_packet_sender(const std::string& url) {
  if (url.rfind("udp://", 0) == 0) {
    const HostPort hp = parse_host_port(url, url.substr(6));
    if (hp.port == 0) throw InputError(fmt::format("{}: '0' is not a port to send to (1-65535)", url));
    return std::make_unique<UdpSender>(hp.host, hp.port);
  }
  if (url.rfind("zmq+tcp://", 0) == 0) return std::make_unique<ZmqSender>(url);
  throw InputError(fmt::format("--to '{}': udp://HOST:PORT or zmq+tcp://HOST:PORT", url));
}

std::unique_ptr<PacketSource> open_source(const std::string& url) {
  if (url.rfind("udp://", 0) == 0) return std::make_unique<UdpSource>(url);
  if (url.rfind("zmq+tcp://", 0) == 0) return std::make_unique<ZmqSource>(url);
  if (url.rfind("replay:", 0) == 0) return rethrow_as<InputError>([&] { return std::make_unique<ReplaySource>(url); });
  throw InputError(fmt::format("--in '{}': a source is udp://HOST:PORT, zmq+tcp://HOST:PORT or replay:FILE[?rate=HZ&loop]", url));
}

std::unique_ptr<PacketSource> replay_source(Trial trial, double rate_hz, bool loop, bool fast) {
  return std::make_unique<ReplaySource>(std::move(trial), rate_hz, loop, fast);
}

std::unique_ptr<RecordSink> open_sink(const std::string& url) {
  if (url.rfind("jsonl:", 0) == 0) return std::make_unique<JsonlSink>(url);
  if (url.rfind("udp://", 0) == 0) return std::make_unique<UdpSink>(url);
  if (url.rfind("zmq+tcp://", 0) == 0) return std::make_unique<ZmqSink>(url);
  throw InputError(fmt::format("--out '{}': a sink is jsonl:- (stdout), jsonl:FILE, udp://HOST:PORT or zmq+tcp://HOST:PORT", url));
}

UdpSender::UdpSender(const std::string& host, int port) {
  const std::string url = fmt::format("udp://{}:{}", host, port);
  const sockaddr_in a = resolve(url, {host, port});
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError(fmt::format("{}: cannot make a UDP socket: {}", url, std::strerror(errno)));
  address_.resize(sizeof a);
  std::memcpy(address_.data(), &a, sizeof a);
}

UdpSender::~UdpSender() {
  if (fd_ >= 0) close(fd_);
}

void UdpSender::send(const std::vector<std::uint8_t>& bytes) {
  // A receiver that is not there (ECONNREFUSED from an earlier datagram) is not an error: UDP is fire and forget.
  sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(address_.data()), static_cast<socklen_t>(address_.size()));
}

int bound_udp_port(const PacketSource& source) {
  if (const auto* u = dynamic_cast<const UdpSource*>(&source)) return u->port_;
  return -1;
}

}  // namespace hdm
