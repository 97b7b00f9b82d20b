// hdm view RESULTS: the analysis in the browser (docs/view.md), served on loopback by default.
#include <fmt/format.h>
#include <signal.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>

#include "cli/analyze_run.h"
#include "cli/commands.h"
#include "cli/common.h"
#include "cli/view_server.h"
#include "hdm/core/error.h"

namespace hdm::cli {

namespace {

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
    AnalyzeRun analyze;  // for a TRIAL: analysed first, as hdm analyze would
  };
  auto o = std::make_shared<Opts>();
  auto* cmd =
      app.add_subcommand("view",
                         "show an analysis in the browser: 3-D playback of the fitted body (segments as fitted, measured and model "
                         "markers linked and coloured by distance, the floor, each foot's ground force at its centre of pressure) and "
                         "plots of any DOF's angle (deg), torque (N m) and power (W) and of the ground forces (N), synced to the time "
                         "cursor; the markers (segment, offset, update anchor), joints (ranges, deg), segments (lengths, m) and parameters "
                         "panels, checked by the library; calibration, pose fitting or inverse dynamics run again on the server with progress "
                         "and cancel, the last two runs side by side. Serves on loopback (one page edits, others see it read-only); Ctrl-C "
                         "stops it");
  cmd->add_option("RESULTS", o->results,
                  "an hdm analyze results folder (subject.toml, ik/angles.mot, id/, summary.json), or a TRIAL (.c3d, .trc, .csv, "
                  ".amc, .bvh), which is analysed first as hdm analyze does, into --out")
      ->required()
      ->check(CLI::ExistingPath);
  cmd->add_option("--static", o->analyze.static_trial, "a TRIAL's static trial for calibration")->check(CLI::ExistingFile);
  cmd->add_option("--model", o->analyze.model.model_path, "a TRIAL's body model (TOML; default: calibrated from the trial)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--mass", o->analyze.model.mass_kg, "a TRIAL's subject body mass (kg)")->check(CLI::Range(1.0, 500.0));
  cmd->add_option("-o,--out", o->analyze.out, "where a TRIAL's analysis is written (default: <trial name>_analysis)");
  cmd->add_option("--port", o->port, "TCP port (0: any free port, printed)")->check(CLI::Range(0, 65535))->capture_default_str();
  cmd->add_option("--host", o->host,
                  "address to listen on; anything but loopback (e.g. 0.0.0.0 for a lab server) prints a random access token that every "
                  "request must carry")
      ->capture_default_str();
  cmd->add_flag("--open", o->open, "open the page in the browser (xdg-open)");
  cmd->callback([o] {
    if (!std::filesystem::is_directory(o->results)) {
      AnalyzeRun& a = o->analyze;
      a.trial = o->results;
      if (a.out.empty() || a.out == "analysis") a.out = std::filesystem::path(o->results).stem().string() + "_analysis";
      run_analyze(a);
      o->results = a.out;
    }
    ViewServerOptions so;
    so.host = o->host;
    so.port = o->port;
    so.web_dir = find_web_dir();
    if (!is_loopback(o->host)) so.token = random_hex(32);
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
