// hdm view's API against the running server (a real `hdm view` process on an ephemeral loopback port,
// spoken to with cpp-httplib's client): the session, the frames and the series are the library's
// numbers; no file outside the results folder is readable ("..", "%2e%2e", absolute paths, symlinks);
// requests are bounded; a client that hangs up mid-request leaves the server serving; beyond loopback
// the printed token is required.
// Eigen (through hdm's headers) comes before httplib.h, whose <resolv.h> defines a macro _res that
// Eigen's headers use as a name; clang-format's regrouping would swap them.
// clang-format off
#include "hdm/calibrate/segment_scaling.h"
#include "hdm/core/file_util.h"
#include "hdm/io/sto.h"
#include "hdm/model/kinematics.h"
#include "hdm/model/model_file.h"
#include "hdm/view/view_session.h"
#include "support/test_support.h"

#include <fcntl.h>
#include <fmt/format.h>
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
#include <sstream>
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
    c.set_default_headers({{"X-HDM-Client", "test-owner"}});  // the first client seen: the session's owner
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

// Bytes sent on a fresh connection, which is then closed at once (a page closed mid-request).
void send_and_hang_up(int port, const std::string& bytes) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_GT(write(fd, bytes.data(), bytes.size()), 0);
  close(fd);
}

// The run's state once it is no longer running (polling /api/run), or the last seen after `seconds`.
nlohmann::json run_ended(httplib::Client& c, int seconds = 300) {
  nlohmann::json state;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  while (std::chrono::steady_clock::now() < until) {
    const auto r = c.Get("/api/run");
    if (r && r->status == 200) {
      state = nlohmann::json::parse(r->body);
      if (state["state"] != "running") break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return state;
}

httplib::Result post_json(httplib::Client& c, const std::string& path, const nlohmann::json& body) {
  return c.Post(path, body.dump(), "application/json");
}

// The first page seen edits; a second sees the same session and is refused any change, with a message
// that says why. The page is given its name as a cookie.
TEST(ViewApi, ASecondClientSeesTheSessionReadOnly) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client a = s.client();  // "test-owner"
  httplib::Client b("127.0.0.1", s.port);
  b.set_default_headers({{"X-HDM-Client", "second-page"}});
  EXPECT_EQ(nlohmann::json::parse(a.Get("/api/state")->body)["role"], "owner");
  EXPECT_EQ(nlohmann::json::parse(b.Get("/api/state")->body)["role"], "viewer");
  EXPECT_EQ(b.Get("/api/session")->body, a.Get("/api/session")->body);
  for (const auto& [path, body] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"/api/params", {{"set", "contact.cfm=1e-5"}}},
           {"/api/fit", {{"detached", nlohmann::json::array()}}},
           {"/api/run", {{"stage", "id"}}},
           {"/api/model", {{"edit", "dof_range"}, {"dof", "knee_flexion_r"}, {"lo_deg", 0}, {"hi_deg", 120}}}}) {
    const auto refused = post_json(b, path, body);
    ASSERT_TRUE(refused) << path;
    EXPECT_EQ(refused->status, 403) << path;
    EXPECT_THAT(refused->body, HasSubstr("read-only")) << path;
  }
  const auto ok = post_json(a, "/api/params", {{"set", "contact.cfm=1e-5"}});
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200) << ok->body;
  // A page is named by the server when it first loads.
  httplib::Client fresh("127.0.0.1", s.port);
  const auto page = fresh.Get("/");
  ASSERT_TRUE(page);
  EXPECT_THAT(page->get_header_value("Set-Cookie"), HasSubstr("hdm_client="));
}

// Inverse dynamics run again from the page: progress on the event stream, then the new result in
// place, written as hdm analyze writes it. On the analysis' own poses it gives the analysis' torques.
TEST(ViewApi, AnIdRunStreamsProgressAndGivesTheAnalysisTorques) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const auto started = post_json(c, "/api/run", {{"stage", "id"}});
  ASSERT_TRUE(started);
  ASSERT_EQ(started->status, 202) << started->body;
  const int id = nlohmann::json::parse(started->body)["id"].get<int>();
  // The event stream, read until this run ends.
  std::vector<nlohmann::json> events;
  std::string buffer;
  httplib::Client listen("127.0.0.1", s.port);
  listen.set_read_timeout(60, 0);
  listen.Get("/api/events", [&](const char* data, std::size_t n) {
    buffer.append(data, n);
    for (auto at = buffer.find("\n\n"); at != std::string::npos; at = buffer.find("\n\n")) {
      const std::string event = buffer.substr(0, at);
      buffer.erase(0, at + 2);
      const auto line = event.find("data: ");
      if (line == std::string::npos) continue;
      events.push_back(nlohmann::json::parse(event.substr(line + 6)));
      const nlohmann::json& e = events.back();
      if (e["id"] == id && e["state"] != "running") return false;
    }
    return true;
  });
  ASSERT_FALSE(events.empty());
  const nlohmann::json& last = events.back();
  ASSERT_EQ(last["state"], "done") << last.dump();
  EXPECT_EQ(last["session_run"].get<int>(), 1);
  bool saw_dynamics = false;
  for (const auto& e : events)
    if (e["id"] == id && e["step"] == "inverse dynamics" && e["done"].get<int>() > 0) saw_dynamics = true;
  EXPECT_TRUE(saw_dynamics) << "no progress of inverse dynamics among " << events.size() << " events";
  std::printf("ID run of the synthetic walk from the page: %s (%zu events)\n", last["message"].get<std::string>().c_str(), events.size());

  const nlohmann::json d = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(d["run"].get<int>(), 1);
  EXPECT_TRUE(d["kinetics_current"].get<bool>());
  const std::string run_dir = d["results_dir"].get<std::string>();
  EXPECT_EQ(run_dir, results() + "_view_runs/run-1");
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/summary.json"));
  EXPECT_TRUE(std::filesystem::exists(run_dir + "/subject.toml"));
  // Inverse dynamics on the same poses, model and parameters: the same torques.
  const TimeSeriesTable before = read_sto(results() + "/id/joint_torques.sto");
  const TimeSeriesTable after = read_sto(run_dir + "/id/joint_torques.sto");
  ASSERT_EQ(after.columns, before.columns);
  ASSERT_EQ(after.rows(), before.rows());
  EXPECT_EQ((after.values - before.values).cwiseAbs().maxCoeff(), 0.0);
  // The two runs side by side, and the series of the run before.
  const nlohmann::json runs = nlohmann::json::parse(c.Get("/api/runs")->body);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1]["stage"], "id");
  EXPECT_EQ(runs[0]["mean_vertical_grf_over_weight"], runs[1]["mean_vertical_grf_over_weight"]);
  const nlohmann::json knee = nlohmann::json::parse(c.Get("/api/series?name=torque_nm:knee_flexion_r_moment")->body);
  EXPECT_EQ(knee["previous"], knee["values"]);
  // The same with another contact model: run 2 has it.
  const auto residual = post_json(c, "/api/run", {{"stage", "id"}, {"support", "residual"}});
  ASSERT_TRUE(residual);
  ASSERT_EQ(residual->status, 202) << residual->body;
  EXPECT_EQ(run_ended(c)["state"], "done");
  const nlohmann::json d2 = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(d2["run"].get<int>(), 2);
  EXPECT_EQ(d2["summary"]["support"], "residual");
}

// A run cancelled from the page stops, leaves the session as it was and writes nothing; while one
// runs, a second run and any edit wait (409); a page closed mid-run leaves the server serving.
TEST(ViewApi, ARunCanBeCancelledAndOneRunsAtATime) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const std::string before = c.Get("/api/session")->body;
  // Started by a page that then hangs up at once, then listened to by one that hangs up too.
  const std::string body = R"({"stage": "calibrate"})";
  send_and_hang_up(s.port, fmt::format("POST /api/run HTTP/1.1\r\nHost: x\r\nX-HDM-Client: test-owner\r\nContent-Type: application/json\r\n"
                                       "Content-Length: {}\r\n\r\n{}",
                                       body.size(), body));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  send_and_hang_up(s.port, "GET /api/events HTTP/1.1\r\nHost: x\r\n\r\n");
  const nlohmann::json state = nlohmann::json::parse(c.Get("/api/run")->body);
  ASSERT_EQ(state["state"], "running") << state.dump();
  EXPECT_EQ(state["stage"], "calibrate");
  const auto second = post_json(c, "/api/run", {{"stage", "fit"}});
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 409);
  const auto edit = post_json(c, "/api/model", {{"edit", "dof_range"}, {"dof", "knee_flexion_r"}, {"lo_deg", 0}, {"hi_deg", 120}});
  ASSERT_TRUE(edit);
  EXPECT_EQ(edit->status, 409);
  EXPECT_THAT(edit->body, HasSubstr("a run is going"));
  const auto cancel = c.Post("/api/cancel", "", "application/json");
  ASSERT_TRUE(cancel);
  EXPECT_EQ(cancel->status, 200);
  const nlohmann::json ended = run_ended(c);
  EXPECT_EQ(ended["state"], "cancelled") << ended.dump();
  EXPECT_EQ(c.Get("/api/session")->body, before);
  EXPECT_FALSE(std::filesystem::exists(results() + "_view_runs/run-1"));
  const auto again = c.Post("/api/cancel", "", "application/json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 409);
  const auto bad = post_json(c, "/api/run", {{"stage", "everything"}});
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_THAT(bad->body, HasSubstr("give calibrate, fit or id"));
  const auto hover = post_json(c, "/api/run", {{"stage", "id"}, {"support", "hover"}});
  ASSERT_TRUE(hover);
  EXPECT_EQ(hover->status, 400);
  EXPECT_THAT(hover->body, HasSubstr("unknown support 'hover'"));
}

// The markers, joints and segments panels' edits go through the model's own checks; a good edit shows
// in the description, the frames and the model file.
TEST(ViewApi, ModelEditsGoThroughTheLibrarysChecks) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  for (const auto& [edit, message] : std::vector<std::pair<nlohmann::json, std::string>>{
           {{{"edit", "marker"}, {"marker", "RKNE"}, {"segment", "wing"}}, "wing"},
           {{{"edit", "marker"}, {"marker", "NOPE"}, {"segment", "thigh_r"}}, "'NOPE' is not a marker"},
           {{{"edit", "dof_range"}, {"dof", "knee_flexion_r"}, {"lo_deg", 90}, {"hi_deg", 10}}, "lower limit 90 deg is above upper limit"},
           {{{"edit", "dof_range"}, {"dof", "knee_flexion_r"}, {"lo_deg", 0}, {"hi_deg", 270}}, "within [-180, 180]"},
           {{{"edit", "segment_length"}, {"segment", "thigh_r"}, {"length_m", -1}}, "positive number of metres"},
           {{{"edit", "anchor"}, {"markers", {"RKNE"}}, {"frame", 100000}}, "is not one of the trial's"},
           {{{"edit", "teleport"}}, "is not an edit"},
           {{{"edit", "dof_range"}, {"dof", "knee_flexion_r"}}, "lacks a field"}}) {
    const auto r = post_json(c, "/api/model", edit);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400) << edit.dump();
    EXPECT_THAT(r->body, HasSubstr(message)) << edit.dump();
  }
  const nlohmann::json d0 = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(d0["model_edits"].get<int>(), 0);

  // Update anchor of RKNE at frame 40: the model's RKNE lies on the measured one there.
  const int frame = 40;
  const auto anchored = post_json(c, "/api/model", {{"edit", "anchor"}, {"markers", {"RKNE"}}, {"frame", frame}});
  ASSERT_TRUE(anchored);
  ASSERT_EQ(anchored->status, 200) << anchored->body;
  const nlohmann::json d = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(d["model_edits"].get<int>(), 1);
  const std::string blob = c.Get("/api/frames")->body;
  const int per_frame = d["layout"]["floats_per_frame"].get<int>();
  const auto* f = reinterpret_cast<const float*>(blob.data()) + static_cast<std::ptrdiff_t>(frame) * per_frame;
  int model_k = -1, measured_k = -1;
  for (std::size_t k = 0; k < d["model"]["markers"].size(); ++k)
    if (d["model"]["markers"][k]["name"] == "RKNE") model_k = static_cast<int>(k);
  for (std::size_t k = 0; k < d["measured_labels"].size(); ++k)
    if (d["measured_labels"][k] == "RKNE") measured_k = static_cast<int>(k);
  ASSERT_GE(model_k, 0);
  ASSERT_GE(measured_k, 0);
  const int segs = d["layout"]["segments"].get<int>(), markers = d["layout"]["model_markers"].get<int>();
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(f[7 * segs + 3 * model_k + i], f[7 * segs + 3 * markers + 3 * measured_k + i], 1e-5);

  // The right thigh 2 cm longer, the knee's range narrowed, LANK moved to the left shank keeping its place.
  double thigh = 0.0;
  for (const auto& seg : d["model"]["segments"])
    if (seg["name"] == "thigh_r") thigh = seg["length_m"].get<double>();
  ASSERT_GT(thigh, 0.3);
  ASSERT_EQ(post_json(c, "/api/model", {{"edit", "segment_length"}, {"segment", "thigh_r"}, {"length_m", thigh + 0.02}})->status, 200);
  ASSERT_EQ(post_json(c, "/api/model", {{"edit", "dof_range"}, {"dof", "knee_flexion_r"}, {"lo_deg", -5}, {"hi_deg", 120}})->status, 200);
  ASSERT_EQ(post_json(c, "/api/model", {{"edit", "marker"}, {"marker", "LANK"}, {"segment", "shank_l"}, {"frame", frame}})->status, 200);
  const nlohmann::json e = nlohmann::json::parse(c.Get("/api/session")->body);
  EXPECT_EQ(e["model_edits"].get<int>(), 4);
  for (const auto& seg : e["model"]["segments"])
    if (seg["name"] == "thigh_r") EXPECT_NEAR(seg["length_m"].get<double>(), thigh + 0.02, 1e-12);
  for (const auto& dof : e["model"]["dofs"])
    if (dof["name"] == "knee_flexion_r") EXPECT_NEAR(dof["hi_deg"].get<double>(), 120.0, 1e-9);
  // The saved model is the edited one, and compiles.
  const auto toml = c.Get("/api/model.toml");
  ASSERT_TRUE(toml);
  ASSERT_EQ(toml->status, 200);
  const BodyModel edited = BodyModel::compile(parse_model(toml->body, "subject.toml"));
  const auto lank = edited.find_marker("LANK");
  ASSERT_TRUE(lank);
  EXPECT_EQ(edited.segments()[static_cast<std::size_t>(edited.markers()[static_cast<std::size_t>(*lank)].segment)].name, "shank_l");
  EXPECT_NEAR(segment_lengths_m(edited).at("thigh_r"), thigh + 0.02, 1e-12);
}

// The results folder shown, as a .tar.gz that tar unpacks into the same files.
TEST(ViewApi, TheResultsFolderDownloadsAsATarGz) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const auto r = c.Get("/api/results.tar.gz");
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200);
  EXPECT_THAT(r->get_header_value("Content-Disposition"), HasSubstr("results.tar.gz"));
  const std::string dir = test::temp_dir("view_tar");
  test::write_file(dir + "/r.tar.gz", r->body);
  ASSERT_EQ(std::system(("tar -xzf " + dir + "/r.tar.gz -C " + dir).c_str()), 0);
  int files = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(results())) {
    if (!e.is_regular_file()) continue;
    const auto rel = std::filesystem::relative(e.path(), results());
    EXPECT_EQ(read_text_file((std::filesystem::path(dir) / "results" / rel).string()), read_text_file(e.path().string())) << rel;
    ++files;
  }
  EXPECT_GT(files, 15);
}

// The residual, the marker errors and the gait-cycle curves are the analysis' files, as plotted.
TEST(ViewApi, ResidualsMarkerErrorsAndTheGaitCycleAreTheAnalysis) {
  const Served s(results(), {});
  ASSERT_GT(s.port, 0) << s.out;
  httplib::Client c = s.client();
  const nlohmann::json d = nlohmann::json::parse(c.Get("/api/session")->body);
  for (const char* kind : {"residual_n", "residual_nm", "marker_error_mm"}) EXPECT_TRUE(d["series"].contains(kind)) << kind;
  const nlohmann::json tz = nlohmann::json::parse(c.Get("/api/series?name=residual_n:residual_tz_force")->body);
  const TimeSeriesTable residuals = read_sto(results() + "/id/residuals.sto");
  // One value per frame; inverse dynamics has a step fewer than the poses, and the last is null, not made up.
  ASSERT_EQ(tz["values"].size(), static_cast<std::size_t>(d["frames"].get<int>()));
  ASSERT_EQ(residuals.rows(), d["frames"].get<int>() - 1);
  EXPECT_TRUE(tz["values"].back().is_null());
  for (int r = 0; r < residuals.rows(); r += 37) EXPECT_DOUBLE_EQ(tz["values"][r].get<double>(), residuals.values(r, *residuals.find("residual_tz_force")));
  // LFHD's distance at frame 40 from ik/marker_distances.csv (its 41st data row, 2nd column).
  std::ifstream csv(results() + "/ik/marker_distances.csv");
  std::string line;
  for (int k = 0; k <= 41; ++k) std::getline(csv, line);
  const double lfhd_m = std::stod(line.substr(line.find(',') + 1));
  const nlohmann::json lfhd = nlohmann::json::parse(c.Get("/api/series?name=marker_error_mm:LFHD")->body);
  EXPECT_NEAR(lfhd["values"][40].get<double>(), 1000.0 * lfhd_m, 1e-9);
  const nlohmann::json rms = nlohmann::json::parse(c.Get("/api/series?name=marker_error_mm:rms")->body);
  EXPECT_GT(rms["values"][40].get<double>(), 0.0);
  // The right knee over the gait cycle: gait_cycle.csv's rows.
  ASSERT_TRUE(std::find(d["gait_cycle"].begin(), d["gait_cycle"].end(), "knee_flexion_angle") != d["gait_cycle"].end());
  const nlohmann::json knee = nlohmann::json::parse(c.Get("/api/gait_cycle?quantity=knee_flexion_angle")->body);
  EXPECT_EQ(knee["unit"], "deg");
  ASSERT_EQ(knee["right"]["mean"].size(), 101u);
  std::ifstream cycle(results() + "/gait_cycle.csv");
  int checked = 0;
  while (std::getline(cycle, line)) {
    if (line.rfind("knee_flexion_angle,right,", 0) != 0) continue;
    std::istringstream cells(line);
    std::string quantity, side, percent, mean;
    std::getline(cells, quantity, ',');
    std::getline(cells, side, ',');
    std::getline(cells, percent, ',');
    std::getline(cells, mean, ',');
    EXPECT_DOUBLE_EQ(knee["right"]["mean"][static_cast<std::size_t>(std::stoi(percent))].get<double>(), std::stod(mean));
    ++checked;
  }
  EXPECT_EQ(checked, 101);
  const auto missing = c.Get("/api/gait_cycle?quantity=wing_flap");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

}  // namespace
}  // namespace hdm
