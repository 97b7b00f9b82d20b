// hdm view's API against the running server (a real `hdm view` process on an ephemeral loopback port,
// spoken to with cpp-httplib's client): the session, the frames and the series are the library's
// numbers; no file outside the results folder is readable ("..", "%2e%2e", absolute paths, symlinks);
// requests are bounded; a client that hangs up mid-request leaves the server serving; beyond loopback
// the printed token is required.
// Eigen (through hdm's headers) comes before httplib.h, whose <resolv.h> defines a macro _res that
// Eigen's headers use as a name; clang-format's regrouping would swap them.
// clang-format off
#include "hdm/io/sto.h"
#include "hdm/model/kinematics.h"
#include "hdm/view/view_session.h"
#include "support/test_support.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>
// clang-format on

extern char** environ;

namespace hdm {
namespace {

using ::testing::HasSubstr;

// `hdm view RESULTS --port 0 ARGS...` as a child process; the URL and token it printed.
struct Served {
  pid_t pid = -1;
  int port = 0;
  std::string token, out;

  Served(const std::string& results, const std::vector<std::string>& args) {
    int fds[2];
    if (pipe(fds) != 0) return;
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
    posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    std::vector<std::string> argv_s{test::hdm_executable(), "view", results, "--port", "0"};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argv_s) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    close(fds[1]);
    // Read until the URL line (and the token line when one is printed) have come.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    char buf[512];
    fcntl(fds[0], F_SETFL, O_NONBLOCK);
    const bool want_token = std::find(args.begin(), args.end(), "--host") != args.end();
    while (std::chrono::steady_clock::now() < until) {
      const ssize_t n = read(fds[0], buf, sizeof buf);
      if (n > 0) out.append(buf, static_cast<std::size_t>(n));
      std::smatch m;
      if (std::regex_search(out, m, std::regex(R"(http://[^:]+:(\d+)/)"))) port = std::stoi(m[1]);
      if (std::regex_search(out, m, std::regex(R"(access token: ([0-9a-f]+))"))) token = m[1];
      if (port > 0 && (!want_token || !token.empty())) break;
      if (n == 0) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    close(fds[0]);
  }
  ~Served() {
    if (pid > 0) {
      kill(pid, SIGTERM);
      int status = 0;
      waitpid(pid, &status, 0);
    }
  }
  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(30, 0);
    return c;
  }
};

// One analysed synthetic walk for the whole suite.
const std::string& results() {
  static const std::string dir = [] {
    const std::string d = test::temp_dir("view_api");
    EXPECT_EQ(test::run_hdm("synth --motion walk --strides 2 -o " + d + "/walk.c3d").status, 0);
    EXPECT_EQ(test::run_hdm("analyze " + d + "/walk.c3d --mass 70 -o " + d + "/results").status, 0);
    return d + "/results";
  }();
  return dir;
}

TEST(ViewApi, TheSessionFramesAndSeriesAreTheLibrarys) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  EXPECT_THAT(s.out, HasSubstr("http://127.0.0.1:"));
  httplib::Client c = s.client();
  const auto session = c.Get("/api/session");
  ASSERT_TRUE(session) << "no answer";
  ASSERT_EQ(session->status, 200);
  const nlohmann::json d = nlohmann::json::parse(session->body);
  const ViewSession lib = load_view_session(results());
  EXPECT_EQ(d["frames"].get<int>(), lib.frames());
  EXPECT_EQ(d["layout"]["segments"].get<int>(), 21);
  EXPECT_EQ(d["layout"]["model_markers"].get<int>(), 41);
  EXPECT_EQ(d["layout"]["measured_markers"].get<int>(), 41);
  EXPECT_EQ(d["layout"]["feet"].get<int>(), 2);
  const int per_frame = d["layout"]["floats_per_frame"].get<int>();
  EXPECT_EQ(per_frame, 21 * 7 + 41 * 3 + 41 * 3 + 2 * 6);

  const auto frames = c.Get("/api/frames");
  ASSERT_TRUE(frames);
  ASSERT_EQ(frames->body.size(), static_cast<std::size_t>(lib.frames()) * static_cast<std::size_t>(per_frame) * sizeof(float));
  // Frame 40's pelvis and a model marker, against the library's forward kinematics of the angles.
  std::vector<float> f(static_cast<std::size_t>(per_frame));
  std::memcpy(f.data(), frames->body.data() + 40u * static_cast<std::size_t>(per_frame) * sizeof(float), f.size() * sizeof(float));
  const SegmentPoses sp = forward_kinematics(*lib.model, lib.track.poses[40]);
  const int root = lib.model->root_segment();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[static_cast<std::size_t>(7 * root + i)], sp.p_W[static_cast<std::size_t>(root)][i], 1e-6);
  const Vec3 m0 = marker_positions(*lib.model, sp)[0];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[static_cast<std::size_t>(21 * 7 + i)], m0[i], 1e-6);
  // The measured marker is the trial's.
  const Vec3& meas = lib.measured.at(40, 0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f[static_cast<std::size_t>(21 * 7 + 41 * 3 + i)], meas[i], 1e-6);

  // A series: the knee angle in degrees, as ik/angles.mot has it.
  const auto knee = c.Get("/api/series?name=angle_deg:knee_flexion_r");
  ASSERT_TRUE(knee);
  ASSERT_EQ(knee->status, 200);
  const nlohmann::json k = nlohmann::json::parse(knee->body);
  const TimeSeriesTable angles = read_sto(results() + "/ik/angles.mot");
  const int col = *angles.find("knee_flexion_r");
  ASSERT_EQ(k["values"].size(), static_cast<std::size_t>(angles.rows()));
  for (int r = 0; r < angles.rows(); r += 17)
    EXPECT_NEAR(k["values"][static_cast<std::size_t>(r)].get<double>(), angles.values(r, col), 1e-6);
  const auto none = c.Get("/api/series?name=angle_deg:no_such_dof");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 404);
  EXPECT_THAT(none->body, HasSubstr("no series 'angle_deg:no_such_dof'"));
}

TEST(ViewApi, NoFileOutsideTheResultsFolderIsReadable) {
  // A symlink in the results folder that points out of it.
  const std::string secret = test::temp_dir("view_secret") + "/secret.txt";
  std::ofstream(secret) << "not for the browser";
  std::filesystem::remove(results() + "/link.txt");
  std::filesystem::create_symlink(secret, results() + "/link.txt");
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const auto inside = c.Get("/files/summary.json");
  ASSERT_TRUE(inside);
  EXPECT_EQ(inside->status, 200);
  EXPECT_THAT(inside->body, HasSubstr("\"frames\""));
  for (const char* path :
       {"/files/../walk.c3d", "/files/%2e%2e/walk.c3d", "/files/ik/%2E%2E/%2e%2e/walk.c3d", "/files//etc/passwd", "/files/%2fetc%2fpasswd",
        "/files/link.txt", "/files/ik", "/assets/..%2f..%2fCMakeCache.txt", "/assets/passwd", "/../../etc/passwd"}) {
    const auto r = c.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_NE(r->status, 200) << path << " was served";
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("not for the browser"))) << path;
    EXPECT_THAT(r->body, ::testing::Not(HasSubstr("root:"))) << path;
  }
  std::filesystem::remove(results() + "/link.txt");
}

TEST(ViewApi, RequestsAreBoundedAndAClientHangingUpLeavesItServing) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const auto big = c.Post("/api/session", std::string(2 << 20, 'x'), "text/plain");
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  // Half a request, then the connection closed.
  for (int k = 0; k < 5; ++k) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(s.port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    const char* half = "GET /api/frames HTTP/1.1\r\nHost: x\r\n";
    ASSERT_GT(write(fd, half, std::strlen(half)), 0);
    close(fd);
  }
  const auto after = c.Get("/api/session");
  ASSERT_TRUE(after);
  EXPECT_EQ(after->status, 200);
}

TEST(ViewApi, BeyondLoopbackThePrintedTokenIsRequired) {
  const Served s(results(), {"--host", "0.0.0.0"});
  ASSERT_GT(s.port, 0) << s.out;
  ASSERT_EQ(s.token.size(), 32u) << s.out;
  httplib::Client c = s.client();
  const auto bare = c.Get("/api/session");
  ASSERT_TRUE(bare);
  EXPECT_EQ(bare->status, 401);
  EXPECT_THAT(bare->body, HasSubstr("access token"));
  const auto wrong = c.Get("/api/session?token=00000000000000000000000000000000");
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  const auto with_query = c.Get("/api/session?token=" + s.token);
  ASSERT_TRUE(with_query);
  EXPECT_EQ(with_query->status, 200);
  const auto with_header = c.Get("/api/frames", httplib::Headers{{"Authorization", "Bearer " + s.token}});
  ASSERT_TRUE(with_header);
  EXPECT_EQ(with_header->status, 200);
  // The page sets a cookie its own requests carry.
  const auto page = c.Get("/?token=" + s.token);
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->get_header_value("Set-Cookie"), HasSubstr("hdm_token=" + s.token));
  const auto asset = c.Get("/assets/app.js", httplib::Headers{{"Cookie", "hdm_token=" + s.token}});
  ASSERT_TRUE(asset);
  EXPECT_EQ(asset->status, 200);
}

// A re-fit without a marker: a new run, the marker untied, the poses moved; bad requests are 400 with
// the library's message.
TEST(ViewApi, ReFittingWithoutAMarkerMakesANewRun) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const auto first = c.Get("/api/frames");
  ASSERT_TRUE(first);
  const auto fit = c.Post("/api/fit", R"({"detached": ["RKNE", "LKNE"]})", "application/json");
  ASSERT_TRUE(fit);
  ASSERT_EQ(fit->status, 200) << fit->body;
  const nlohmann::json r = nlohmann::json::parse(fit->body);
  EXPECT_EQ(r["run"].get<int>(), 1);
  std::printf("re-fit of the synthetic walk without RKNE and LKNE: %.3f s, marker RMS %.2f mm\n", r["seconds"].get<double>(),
              r["marker_rms_m"].get<double>() * 1e3);
  const nlohmann::json d = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(d["run"].get<int>(), 1);
  EXPECT_EQ(d["detached"], nlohmann::json::array({"RKNE", "LKNE"}));
  EXPECT_FALSE(d["kinetics_current"].get<bool>());
  const auto markers = d["model"]["markers"];
  for (std::size_t k = 0; k < markers.size(); ++k)
    if (markers[k]["name"] == "RKNE") {
      EXPECT_TRUE(d["per_marker_rms_m"][k].is_null());
    }
  const auto second = c.Get("/api/frames");
  ASSERT_TRUE(second);
  ASSERT_EQ(second->body.size(), first->body.size());
  EXPECT_NE(second->body, first->body);
  const nlohmann::json knee = nlohmann::json::parse(c.Get("/api/series?name=angle_deg:knee_flexion_r")->body);
  EXPECT_EQ(knee["previous"].size(), knee["values"].size());
  for (const auto& [body, message] : std::vector<std::pair<std::string, std::string>>{
           {R"({"detached": ["NOPE"]})", "'NOPE' is not a marker"}, {"not json", "is not {\"detached\""}}) {
    const auto bad = c.Post("/api/fit", body, "application/json");
    ASSERT_TRUE(bad);
    EXPECT_EQ(bad->status, 400);
    EXPECT_THAT(bad->body, HasSubstr(message));
  }
}

// hdm view TRIAL analyses it first (into --out), as hdm analyze would, then serves the folder.
TEST(ViewApi, ATrialIsAnalysedFirst) {
  const std::string dir = test::temp_dir("view_trial");
  ASSERT_EQ(test::run_hdm("synth --motion walk --strides 1 -o " + dir + "/walk.c3d").status, 0);
  const Served s(dir + "/walk.c3d", {"--mass", "70", "-o", dir + "/out"});
  ASSERT_GT(s.port, 0) << s.out;
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/report.html"));
  const nlohmann::json d = nlohmann::json::parse(s.client().Get("/api/session")->body);
  EXPECT_EQ(d["results_dir"].get<std::string>(), dir + "/out");
  EXPECT_NEAR(d["model"]["mass_kg"].get<double>(), 70.0, 1e-6);
}

TEST(ViewApi, AFolderThatIsNotAnAnalysisIsAClearError) {
  const std::string empty = test::temp_dir("view_empty");
  const test::CliRun r = test::run_hdm("view " + empty + " --port 0");
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.out, HasSubstr("has no subject.toml; is it an hdm analyze results folder?"));
}

}  // namespace
}  // namespace hdm
