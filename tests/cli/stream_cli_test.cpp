// hdm stream and hdm stream-send as a user runs them: a replay to a JSON-lines file, a UDP stream
// between the two processes on loopback, and mistaken sources and sinks refused by name.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "support/test_support.h"

namespace hdm {
namespace {

using ::testing::HasSubstr;

std::vector<nlohmann::json> read_jsonl(const std::string& path) {
  std::ifstream f(path);
  std::vector<nlohmann::json> out;
  for (std::string line; std::getline(f, line);) out.push_back(nlohmann::json::parse(line));
  return out;
}

std::string walk() {
  return test::source_dir() + "/data/trials/cmu-02_01-walk.c3d";
}

TEST(StreamCli, AReplayToJsonLines) {
  const std::string dir = test::temp_dir("stream_cli");
  const test::CliRun r = test::run_hdm("stream --mass 70 --in 'replay:" + walk() + "?fast' --out jsonl:" + dir +
                                       "/out.jsonl --queue 1000 --max-frames 100 --stats-json " + dir + "/stats.json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("stream: 100 records"));
  const auto lines = read_jsonl(dir + "/out.jsonl");
  ASSERT_EQ(lines.size(), 101u);
  EXPECT_EQ(lines[0]["type"], "header");
  EXPECT_EQ(lines[0]["dof_names"].size(), 48u);
  EXPECT_EQ(lines[0]["units"]["tau"], "N m");
  for (std::size_t k = 1; k < lines.size(); ++k) {
    EXPECT_EQ(lines[k]["frame"], k - 1);
    EXPECT_EQ(lines[k]["q"].size(), 48u);
    EXPECT_EQ(lines[k]["joint_power"].size(), lines[0]["joint_names"].size());
  }
  std::ifstream s(dir + "/stats.json");
  const nlohmann::json stats = nlohmann::json::parse(s);
  EXPECT_EQ(stats["records_published"], 100);
  EXPECT_TRUE(stats.contains("latency_p99_ms"));
}

TEST(StreamCli, StreamSendToStreamOverUdp) {
  const std::string dir = test::temp_dir("stream_cli_udp");
  // A port that was free a moment ago (the test's own choice; a clash fails loudly, it does not skip).
  const int port = 20000 + static_cast<int>(std::hash<std::string>{}(dir) % 20000);
  std::thread receiver([&] {
    const test::CliRun r = test::run_hdm("stream --mass 70 --rate 120 --in udp://127.0.0.1:" + std::to_string(port) +
                                         " --out jsonl:" + dir + "/out.jsonl --idle-timeout 2");
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_THAT(r.out, HasSubstr("listening on udp port " + std::to_string(port)));
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const test::CliRun s = test::run_hdm("stream-send " + walk() + " --to udp://127.0.0.1:" + std::to_string(port) + " --frames 120");
  EXPECT_EQ(s.status, 0) << s.out;
  receiver.join();
  const auto lines = read_jsonl(dir + "/out.jsonl");
  ASSERT_EQ(lines.size(), 121u);  // the header and every frame sent
  EXPECT_EQ(lines.back()["frame"], 119);
}

TEST(StreamCli, MistakesAreRefusedByName) {
  const test::CliRun a = test::run_hdm("stream --in tcp://1.2.3.4:5");
  EXPECT_EQ(a.status, 1);
  EXPECT_THAT(a.out, HasSubstr("a source is udp://HOST:PORT"));
  const test::CliRun b = test::run_hdm("stream --in udp://127.0.0.1:99999");
  EXPECT_EQ(b.status, 1);
  EXPECT_THAT(b.out, HasSubstr("not a port"));
  const test::CliRun c = test::run_hdm("stream --in 'replay:" + walk() + "?speed=2'");
  EXPECT_EQ(c.status, 1);
  EXPECT_THAT(c.out, HasSubstr("unknown option 'speed=2'"));
  const test::CliRun d = test::run_hdm("stream --in udp://127.0.0.1:0");
  EXPECT_EQ(d.status, 1);
  EXPECT_THAT(d.out, HasSubstr("--rate"));
  const test::CliRun e = test::run_hdm("stream-send " + walk() + " --to udp://127.0.0.1:x");
  EXPECT_EQ(e.status, 1);
  EXPECT_THAT(e.out, HasSubstr("not a port"));
  const test::CliRun z = test::run_hdm("stream-send " + walk() + " --to zmq+tcp://256.1.1.1:5");
  EXPECT_EQ(z.status, 1);
  EXPECT_THAT(z.out, HasSubstr("cannot bind"));
  const test::CliRun h = test::run_hdm("stream --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_THAT(h.out, HasSubstr("--delay-frames"));
}

}  // namespace
}  // namespace hdm
