// hdm view RESULTS: the analysis in the browser (docs/view.md), served on loopback by default.
#include <fmt/format.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <thread>

#include "cli/commands.h"
#include "cli/common.h"
#include "cli/view_server.h"
#include "hdm/core/error.h"

namespace hdm::cli {

namespace {

std::string random_token() {
  std::random_device rd;
  std::string t;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 32; ++i) t += hex[rd() % 16];
  return t;
}

bool is_loopback(const std::string& host) {
  return host == "127.0.0.1" || host == "localhost" || host == "::1";
}

}  // namespace

void register_view_command(CLI::App& app) {
  struct Opts {
    std::string results;
    std::string host = "127.0.0.1";
    int port = 8177;
    bool open = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd =
      app.add_subcommand("view",
                         "show an analysis in the browser: 3-D playback of the fitted body (segments as fitted, measured and model "
                         "markers linked and coloured by distance, the floor, each foot's ground force at its centre of pressure) and "
                         "plots of any DOF's angle (deg), torque (N m) and power (W) and of the ground forces (N), synced to the time "
                         "cursor. Serves on loopback; Ctrl-C stops it");
  cmd->add_option("RESULTS", o->results, "an hdm analyze results folder (subject.toml, ik/angles.mot, id/, summary.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--port", o->port, "TCP port (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->add_option("--host", o->host,
                  "address to listen on; anything but loopback (e.g. 0.0.0.0 for a lab server) prints a random access token that every "
                  "request must carry")
      ->capture_default_str();
  cmd->add_flag("--open", o->open, "open the page in the browser (xdg-open)");
  cmd->callback([o] {
    ViewServerOptions so;
    so.host = o->host;
    so.port = o->port;
    so.web_dir = find_web_dir();
    if (!is_loopback(o->host)) so.token = random_token();
    ViewServer server(load_view_session(o->results), so);
    const int port = server.bind();
    const std::string url = fmt::format("http://{}:{}/{}", o->host == "0.0.0.0" ? "127.0.0.1" : o->host, port,
                                        so.token.empty() ? std::string() : "?token=" + so.token);
    fmt::print("hdm view: {} ({}); Ctrl-C stops it\n", url, o->results);
    if (!so.token.empty()) fmt::print("access token: {} (every request needs it)\n", so.token);
    std::fflush(stdout);
    // SIGINT and SIGTERM are waited for here; the server runs in its own thread.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread serving([&] { server.run(); });
    if (o->open) {
      const std::string command = "xdg-open '" + url + "' >/dev/null 2>&1 &";
      if (std::system(command.c_str()) != 0) fmt::print(stderr, "hdm view: could not start a browser; open {}\n", url);
    }
    int sig = 0;
    sigwait(&set, &sig);
    server.stop();
    serving.join();
    fmt::print("hdm view: stopped\n");
  });
}

}  // namespace hdm::cli
