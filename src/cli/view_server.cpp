#include "cli/view_server.h"

#include <fmt/format.h>
#include <httplib.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <shared_mutex>
#include <random>
#include <sstream>
#include <thread>

#include "cli/common.h"
#include "cli/tar_gz.h"
#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/dynamics/inverse_dynamics.h"
#include "hdm/model/model_file.h"
#include "hdm/sim/params.h"
#include "hdm/view/view_edits.h"
#include "hdm/view/view_runs.h"

namespace hdm::cli {

namespace {

namespace fs = std::filesystem;

// The front end's files: request name -> (file in the web folder, content type).
const std::map<std::string, std::pair<std::string, std::string>>& assets() {
  static const std::map<std::string, std::pair<std::string, std::string>> m{
      {"app.js", {"app.js", "text/javascript"}},
      {"style.css", {"style.css", "text/css"}},
      {"three.module.js", {"three.module.min.js", "text/javascript"}},
      {"OrbitControls.js", {"OrbitControls.js", "text/javascript"}},
      {"uPlot.esm.js", {"uPlot.esm.js", "text/javascript"}},
      {"uPlot.min.css", {"uPlot.min.css", "text/css"}},
  };
  return m;
}

struct Asset {
  std::string content, gzip, type, etag;
};

// The page's files carry an ETag of their content and must be revalidated (no-cache): a reload gets
// 304 and the browser keeps its copy, and the compiled code it cached for it.
void send(const Asset& a, const httplib::Request& req, httplib::Response& res) {
  res.set_header("Cache-Control", "no-cache");
  res.set_header("ETag", a.etag);
  if (req.get_header_value("If-None-Match") == a.etag) {
    res.status = 304;
    return;
  }
  if (!a.gzip.empty() && req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos) {
    res.set_header("Content-Encoding", "gzip");
    res.set_content(a.gzip, a.type);
  } else {
    res.set_header("Content-Encoding", "identity");  // keeps httplib from compressing it again
    res.set_content(a.content, a.type);
  }
}

}  // namespace

std::string random_hex(int digits) {
  std::random_device rd;
  std::string t;
  for (int i = 0; i < digits; ++i) t += "0123456789abcdef"[rd() % 16];
  return t;
}

std::string resolve_inside(const std::string& root, const std::string& relative) {
  if (relative.empty() || relative.front() == '/' || relative.find('\0') != std::string::npos) return {};
  const fs::path rel(relative);
  for (const auto& part : rel)
    if (part == "..") return {};
  std::error_code ec;
  const fs::path base = fs::canonical(root, ec);
  if (ec) return {};
  const fs::path target = fs::canonical(base / rel, ec);  // follows symlinks
  if (ec) return {};
  const std::string b = base.string() + "/", t = target.string();
  if (t.compare(0, b.size(), b) != 0) return {};
  if (!fs::is_regular_file(target, ec)) return {};
  return t;
}

std::string find_web_dir() {
  std::vector<std::string> tried;
  auto ok = [&](const fs::path& p) {
    tried.push_back(p.string());
    return fs::exists(p / "index.html");
  };
  if (const char* env = std::getenv("HDM_WEB_DIR"); env != nullptr && *env != '\0' && ok(env)) return env;
  const fs::path exe = executable_path();
  if (!exe.empty()) {
    if (ok(exe.parent_path() / "web")) return (exe.parent_path() / "web").string();
    if (ok(exe.parent_path() / "../share/hdm/web")) return (exe.parent_path() / "../share/hdm/web").string();
  }
  std::string where;
  for (const auto& t : tried) where += (where.empty() ? "" : ", ") + t;
  fail(
      "hdm view: the front end is not built (no index.html in {}); build the project (cmake, which copies web/ and its npm "
      "packages, installed by scripts/install-deps.sh), or set HDM_WEB_DIR",
      where.empty() ? std::string("the web folder") : where);
}

namespace {

// A cookie's value from the Cookie header ("" when absent).
std::string cookie(const httplib::Request& req, const std::string& name) {
  const std::string all = req.get_header_value("Cookie");
  for (std::size_t at = 0; at < all.size();) {
    while (at < all.size() && (all[at] == ' ' || all[at] == ';')) ++at;
    const auto end = all.find(';', at);
    const std::string pair = all.substr(at, end == std::string::npos ? std::string::npos : end - at);
    if (pair.compare(0, name.size() + 1, name + "=") == 0) return pair.substr(name.size() + 1);
    if (end == std::string::npos) break;
    at = end + 1;
  }
  return {};
}

// Which page (or program) made a request: its hdm_client cookie, given with the page, or an X-HDM-Client
// header; "" for neither.
std::string client_of(const httplib::Request& req) {
  if (req.has_header("X-HDM-Client")) return req.get_header_value("X-HDM-Client");
  return cookie(req, "hdm_client");
}

void refuse(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(message, "text/plain");
}

// The figures of a run the page compares side by side.
nlohmann::json run_figures(const ViewSession& s, const std::string& stage, double seconds) {
  nlohmann::json j{{"run", s.run}, {"stage", stage}, {"results_dir", s.results_dir}, {"seconds", seconds}, {"marker_rms_m", s.marker_rms_m}};
  for (const char* key : {"mass_kg", "mean_vertical_grf_over_weight", "peak_vertical_grf_over_weight", "total_positive_work_j",
                          "total_negative_work_j", "residual_force_rms_n", "residual_torque_rms_nm"})
    if (s.summary.contains(key)) j[key] = s.summary[key];
  j["kinetics_current"] = s.kinetics_current;
  return j;
}

}  // namespace

struct ViewServer::Impl {
  ViewSession session;
  ViewServerOptions options;
  httplib::Server server;
  std::string description;             // JSON
  std::string frames;                  // float32 blob
  nlohmann::json series;               // view_series
  nlohmann::json previous_series;      // the series before the last run, for comparison (null at first)
  std::vector<nlohmann::json> runs;    // run_figures of each run, the analysis as loaded first
  std::map<std::string, Asset> files;  // the page and its assets, read and compressed once
  std::shared_mutex lock;              // readers share the session; a run or an edit replaces it
  std::atomic<bool> running{false};    // one run at a time (a fit, a stage run)
  int port = 0;

  // A run of a stage from the page, on its own thread; its state is what /api/run and /api/events
  // report. A client that goes away does not stop it; cancel does.
  struct RunState {
    int id = 0;
    std::string stage, state = "idle";  // idle, running, done, failed, cancelled
    std::string step;                   // the analysis stage at work
    int done = 0, total = 0;
    std::string message;
    double seconds = 0.0;
    int session_run = 0;  // the run the session shows (kept here so that the event stream needs no session lock)
  };
  std::mutex run_lock;
  std::condition_variable run_changed;
  RunState run_state;
  int run_version = 0;  // changes with each change of run_state
  int runs_started = 0;
  std::thread worker;
  std::atomic<bool> cancel{false}, stopping{false};
  std::atomic<int> listeners{0};  // open event streams (at most kMaxListeners)
  static constexpr int kMaxListeners = 6;

  // One page edits, the others look: the first client seen owns the session until it has made no
  // request for kOwnerLapse, when the next client seen takes it.
  std::mutex owner_lock;
  std::string owner;
  std::chrono::steady_clock::time_point owner_seen;
  static constexpr std::chrono::seconds kOwnerLapse{120};

  void rebuild() {
    series = view_series(session);
    description = view_description(session, series).dump();
    frames = view_frames_blob(session);
  }
  // Puts `next` in place of the session (the lock held for writing).
  void replace(ViewSession next, const std::string& stage, double seconds) {
    previous_series = series;
    session = std::move(next);
    rebuild();
    runs.push_back(run_figures(session, stage, seconds));
  }

  bool authorized(const httplib::Request& req) const {
    if (options.token.empty()) return true;
    if (req.has_param("token") && req.get_param_value("token") == options.token) return true;
    if (req.get_header_value("Authorization") == "Bearer " + options.token) return true;
    // The page's own requests (its scripts, styles and API calls) carry the cookie the page was given.
    return cookie(req, "hdm_token") == options.token;
  }
  // Notes the client's request; it becomes the owner when there is none. Returns its role.
  bool note_client(const std::string& client) {
    const std::lock_guard l(owner_lock);
    const auto now = std::chrono::steady_clock::now();
    if (!client.empty() && (owner.empty() || (client != owner && now - owner_seen > kOwnerLapse))) owner = client;
    if (client == owner && !owner.empty()) owner_seen = now;
    return !owner.empty() && client == owner;
  }
  bool is_owner(const httplib::Request& req) {
    const std::string client = client_of(req);
    const std::lock_guard l(owner_lock);
    return !client.empty() && client == owner;
  }
  // A change of the session: only its owner, and not while a run goes. Refuses it otherwise.
  bool may_change(const httplib::Request& req, httplib::Response& res) {
    if (!is_owner(req)) {
      refuse(res, 403,
             "hdm view: this page is read-only: another page opened the session first and edits it (it becomes editable here "
             "two minutes after that page closes)");
      return false;
    }
    if (running) {
      refuse(res, 409, "hdm view: a run is going; wait for it or cancel it");
      return false;
    }
    return true;
  }

  nlohmann::json run_json() const {
    const RunState& r = run_state;
    return {{"id", r.id},           {"stage", r.stage}, {"state", r.state},     {"step", r.step},
            {"done", r.done},       {"total", r.total}, {"message", r.message}, {"seconds", r.seconds},
            {"session_run", r.session_run}};
  }
  void set_run(const std::function<void(RunState&)>& change) {
    {
      const std::lock_guard l(run_lock);
      change(run_state);
      ++run_version;
    }
    run_changed.notify_all();
  }

  // Runs `stage` on a copy of the session and puts the result in its place.
  void run_stage(ViewStage stage, const std::string& support) {
    const auto t0 = std::chrono::steady_clock::now();
    int last_percent = -1;
    std::string last_step;
    auto progress = [&](const std::string& step, int done, int total) {
      if (cancel) throw Cancelled("hdm view: the run was cancelled");
      const int percent = total > 0 ? 100 * done / total : 0;
      if (percent == last_percent && step == last_step) return;
      last_percent = percent;
      last_step = step;
      set_run([&](RunState& r) {
        r.step = step;
        r.done = done;
        r.total = total;
      });
    };
    try {
      ViewSession copy;
      {
        const std::shared_lock read(lock);
        copy = session;
      }
      ViewSession next = run_view_stage(copy, stage, next_view_run_dir(copy), support, progress);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      int now = 0;
      std::string dir;
      {
        const std::unique_lock write(lock);
        replace(std::move(next), std::string(to_string(stage)), seconds);
        now = session.run;
        dir = session.results_dir;
      }
      set_run([&](RunState& r) {
        r.state = "done";
        r.seconds = seconds;
        r.session_run = now;
        r.message = fmt::format("run {} ({}) in {:.2f} s, written to {}", now, to_string(stage), seconds, dir);
        running = false;  // with the state, so a page that saw "done" may start the next run
      });
    } catch (const Cancelled&) {
      set_run([this](RunState& r) {
        r.state = "cancelled";
        r.message = "cancelled; the session is as it was";
        running = false;
      });
    } catch (const std::exception& e) {
      const std::string what = e.what();
      set_run([&](RunState& r) {
        r.state = "failed";
        r.message = what;
        running = false;
      });
    }
  }
};

ViewServer::ViewServer(ViewSession session, ViewServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.session = std::move(session);
  s.options = std::move(options);
  s.rebuild();
  s.runs.push_back(run_figures(s.session, "analysis", 0.0));
  s.server.set_payload_max_length(s.options.max_request_bytes);
  // Each open connection holds a worker: a page's event stream for as long as it is open, and its
  // idle keep-alive connections until they time out. Enough workers that a reloaded page is not kept
  // waiting by the connections of the page before it, and idle ones released soon.
  s.server.new_task_queue = [] { return new httplib::ThreadPool(24); };
  s.server.set_keep_alive_timeout(2);
  auto load = [&](const std::string& key, const std::string& file, const std::string& type) {
    Asset a;
    a.content = read_text_file((fs::path(s.options.web_dir) / file).string());
    a.gzip = gzipped(a.content);
    a.type = type;
    a.etag = fmt::format("\"{:016x}\"", std::hash<std::string>{}(a.content));
    s.files[key] = std::move(a);
  };
  load("index.html", "index.html", "text/html");
  for (const auto& [name, file] : assets()) load(name, file.first, file.second);
  s.server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (impl_->authorized(req)) {
      impl_->note_client(client_of(req));
      return httplib::Server::HandlerResponse::Unhandled;
    }
    res.status = 401;
    res.set_content("hdm view: this server needs its access token (printed when it started): add ?token=...", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  auto file = [](const std::string& path, const std::string& type, httplib::Response& res) {
    try {
      res.set_content(read_text_file(path), type);
    } catch (const Error& e) {
      res.status = 404;
      res.set_content(e.what(), "text/plain");
    }
  };
  s.server.Get("/", [this](const httplib::Request& req, httplib::Response& res) {
    send(impl_->files.at("index.html"), req, res);
    if (!impl_->options.token.empty())
      res.set_header("Set-Cookie", "hdm_token=" + impl_->options.token + "; HttpOnly; SameSite=Strict; Path=/");
    if (client_of(req).empty()) {
      // The page's own name, so that the server tells its pages apart (the first edits, the others look).
      const std::string id = random_hex(16);
      res.set_header("Set-Cookie", "hdm_client=" + id + "; SameSite=Strict; Path=/");
      impl_->note_client(id);
    }
  });
  s.server.Get(R"(/assets/([A-Za-z.]+))", [this](const httplib::Request& req, httplib::Response& res) {
    const auto it = impl_->files.find(req.matches[1].str());
    if (it == impl_->files.end() || it->first == "index.html") {
      res.status = 404;
      res.set_content("no such asset", "text/plain");
      return;
    }
    send(it->second, req, res);
  });
  s.server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  s.server.Get("/api/session", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_content(impl_->description, "application/json");
  });
  s.server.Get("/api/frames", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_content(impl_->frames, "application/octet-stream");
  });
  // This client's role and the run's state: {"role": "owner"|"viewer", "session_run": n, "run": {...}}.
  s.server.Get("/api/state", [this](const httplib::Request& req, httplib::Response& res) {
    const bool owner = impl_->is_owner(req);
    const std::shared_lock read(impl_->lock);
    const std::lock_guard l(impl_->run_lock);
    res.set_content(nlohmann::json{{"role", owner ? "owner" : "viewer"}, {"session_run", impl_->session.run}, {"run", impl_->run_json()}}.dump(),
                    "application/json");
  });
  // Fit the poses again without some markers: {"detached": ["LKNE", ...]}. One run at a time (409
  // while one runs); a bad request is 400 with the library's message.
  s.server.Post("/api/fit", [this](const httplib::Request& req, httplib::Response& res) {
    if (!impl_->is_owner(req)) return static_cast<void>(impl_->may_change(req, res));
    bool idle = false;
    if (!impl_->running.compare_exchange_strong(idle, true)) return refuse(res, 409, "hdm view: a run is going; wait for it or cancel it");
    struct Done {
      std::atomic<bool>& flag;
      ~Done() { flag = false; }
    } done{impl_->running};
    std::vector<std::string> detached;
    try {
      const nlohmann::json body = nlohmann::json::parse(req.body);
      if (body.contains("detached")) detached = body.at("detached").get<std::vector<std::string>>();
    } catch (const std::exception& e) {
      return refuse(res, 400, fmt::format("hdm view: the fit request is not {{\"detached\": [marker names]}}: {}", e.what()));
    }
    try {
      const auto t0 = std::chrono::steady_clock::now();
      ViewSession next;
      {
        const std::shared_lock read(impl_->lock);
        next = impl_->session;
      }
      refit_view_session(next, detached);
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::unique_lock write(impl_->lock);
      impl_->replace(std::move(next), "re-fit", seconds);
      impl_->set_run([&](Impl::RunState& r) { r.session_run = impl_->session.run; });
      res.set_content(
          nlohmann::json{{"run", impl_->session.run}, {"marker_rms_m", impl_->session.marker_rms_m}, {"seconds", seconds}}.dump(),
          "application/json");
    } catch (const Error& e) {
      refuse(res, 400, e.what());
    }
  });
  // Run a stage again on the server: {"stage": "calibrate" | "fit" | "id", "support": "contact" | ...
  // (optional)} (view_runs.h). 202 with the run's id; its progress comes on /api/events and /api/run;
  // one run at a time (409).
  s.server.Post("/api/run", [this](const httplib::Request& req, httplib::Response& res) {
    if (!impl_->may_change(req, res)) return;
    ViewStage stage{};
    std::string support;
    try {
      const nlohmann::json body = nlohmann::json::parse(req.body);
      stage = parse_view_stage(body.at("stage").get<std::string>());
      support = body.value("support", "");
      if (!support.empty()) parse_support(support);  // refused here, not in the run
    } catch (const Error& e) {
      return refuse(res, 400, e.what());
    } catch (const std::exception& e) {
      return refuse(res, 400, fmt::format("hdm view: the request is not {{\"stage\": \"calibrate\" | \"fit\" | \"id\"}}: {}", e.what()));
    }
    bool idle = false;
    if (!impl_->running.compare_exchange_strong(idle, true)) return refuse(res, 409, "hdm view: a run is going; wait for it or cancel it");
    if (impl_->worker.joinable()) impl_->worker.join();  // the run before, ended
    impl_->cancel = false;
    int id = 0;
    impl_->set_run([&](Impl::RunState& r) {
      const int shown = r.session_run;
      r = Impl::RunState{};
      r.session_run = shown;
      r.id = id = ++impl_->runs_started;
      r.stage = to_string(stage);
      r.state = "running";
    });
    impl_->worker = std::thread([this, stage, support] { impl_->run_stage(stage, support); });
    res.status = 202;
    res.set_content(nlohmann::json{{"id", id}, {"stage", to_string(stage)}}.dump(), "application/json");
  });
  s.server.Get("/api/run", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    const std::lock_guard l(impl_->run_lock);
    res.set_content(impl_->run_json().dump(), "application/json");
  });
  s.server.Post("/api/cancel", [this](const httplib::Request& req, httplib::Response& res) {
    if (!impl_->is_owner(req)) return static_cast<void>(impl_->may_change(req, res));
    if (!impl_->running) return refuse(res, 409, "hdm view: no run is going");
    impl_->cancel = true;
    res.set_content(R"({"cancelling": true})", "application/json");
  });
  // Server-sent events: "run" with /api/run's state at each change, a comment each second between.
  s.server.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    if (++impl_->listeners > Impl::kMaxListeners) {
      --impl_->listeners;
      return refuse(res, 503, "hdm view: too many pages are listening; close one");
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("Content-Encoding", "identity");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, seen = -1](std::size_t, httplib::DataSink& sink) mutable {
          std::string message;
          {
            std::unique_lock l(impl_->run_lock);
            impl_->run_changed.wait_for(l, std::chrono::seconds(1), [&] { return impl_->run_version != seen || impl_->stopping; });
            if (impl_->stopping) return false;
            if (impl_->run_version != seen) {
              seen = impl_->run_version;
              message = "event: run\ndata: " + impl_->run_json().dump() + "\n\n";
            } else {
              message = ": waiting\n\n";
            }
          }
          return sink.write(message.data(), message.size());  // false when the page went away
        },
        [this](bool) { --impl_->listeners; });
  });
  // The runs so far, each with its figures, for the page's side-by-side comparison.
  s.server.Get("/api/runs", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_content(nlohmann::json(impl_->runs).dump(), "application/json");
  });
  // An edit of the model (view_edits.h), refused with the library's message (400):
  //   {"edit": "marker", "marker": M, "segment": S, "offset_m": [x, y, z] (or absent: kept where it is at "frame")}
  //   {"edit": "anchor", "markers": [M...] (empty: all seen), "frame": k}
  //   {"edit": "dof_range", "dof": D, "lo_deg": a, "hi_deg": b}
  //   {"edit": "segment_length", "segment": S, "length_m": l}
  s.server.Post("/api/model", [this](const httplib::Request& req, httplib::Response& res) {
    if (!impl_->may_change(req, res)) return;
    nlohmann::json body;
    try {
      body = nlohmann::json::parse(req.body);
    } catch (const std::exception& e) {
      return refuse(res, 400, fmt::format("hdm view: the edit is not JSON: {}", e.what()));
    }
    const std::unique_lock write(impl_->lock);
    ViewSession next = impl_->session;
    nlohmann::json answer;
    try {
      const std::string edit = body.value("edit", "");
      const int frame = body.value("frame", 0);
      if (edit == "marker") {
        std::optional<Vec3> offset;
        if (body.contains("offset_m") && !body["offset_m"].is_null()) {
          const auto v = body["offset_m"].get<std::vector<double>>();
          if (v.size() != 3) fail("hdm view: offset_m must be three numbers (m)");
          offset = Vec3(v[0], v[1], v[2]);
        }
        set_view_marker(next, body.at("marker").get<std::string>(), body.at("segment").get<std::string>(), offset, frame);
      } else if (edit == "anchor") {
        answer["moved"] = anchor_view_markers(next, body.value("markers", std::vector<std::string>{}), frame);
      } else if (edit == "dof_range") {
        set_view_dof_range(next, body.at("dof").get<std::string>(), body.at("lo_deg").get<double>(), body.at("hi_deg").get<double>());
      } else if (edit == "segment_length") {
        set_view_segment_length(next, body.at("segment").get<std::string>(), body.at("length_m").get<double>());
      } else {
        fail("hdm view: '{}' is not an edit; give marker, anchor, dof_range or segment_length", edit);
      }
    } catch (const Error& e) {
      return refuse(res, 400, e.what());
    } catch (const nlohmann::json::exception& e) {
      return refuse(res, 400, fmt::format("hdm view: the edit lacks a field or has one of the wrong type: {}", e.what()));
    }
    impl_->session = std::move(next);
    impl_->rebuild();
    answer["model_edits"] = impl_->session.model_edits;
    res.set_content(answer.dump(), "application/json");
  });
  // The model as edited, as a model file (loadable by --model).
  s.server.Get("/api/model.toml", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_header("Content-Disposition", "attachment; filename=\"subject.toml\"");
    res.set_content(format_model(impl_->session.model->spec()), "application/toml");
  });
  // The results folder shown (the analysis, or the last run's), as a .tar.gz.
  s.server.Get("/api/results.tar.gz", [this](const httplib::Request&, httplib::Response& res) {
    std::string dir;
    {
      const std::shared_lock read(impl_->lock);
      dir = impl_->session.results_dir;
    }
    const std::string top = fs::path(dir).lexically_normal().filename().string().empty()
                                ? fs::path(dir).lexically_normal().parent_path().filename().string()
                                : fs::path(dir).lexically_normal().filename().string();
    try {
      res.set_header("Content-Disposition", "attachment; filename=\"" + top + ".tar.gz\"");
      res.set_header("Content-Encoding", "identity");
      res.set_content(tar_gz_folder(dir, top), "application/gzip");
    } catch (const std::exception& e) {
      refuse(res, 500, fmt::format("hdm view: could not pack {}: {}", dir, e.what()));
    }
  });
  // The parameters the next fit uses: every one with its unit, meaning and value (GET); one changed with
  // a "section.key=value" assignment, validated by the library (POST {"set": ...}: 400 with its message);
  // and the set as a TOML parameter file (GET params.toml, loadable by --params).
  s.server.Get("/api/params", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    const nlohmann::json values = params_to_json(impl_->session.params);
    nlohmann::json out = nlohmann::json::array();
    for (const ParamInfo& p : param_table()) {
      const auto dot = p.key.find('.');
      const nlohmann::json* v = nullptr;
      if (dot != std::string::npos && values.contains(p.key.substr(0, dot)) && values[p.key.substr(0, dot)].contains(p.key.substr(dot + 1)))
        v = &values[p.key.substr(0, dot)][p.key.substr(dot + 1)];
      out.push_back({{"key", p.key}, {"unit", p.unit}, {"help", p.help}, {"value", v != nullptr ? *v : nlohmann::json()}});
    }
    res.set_content(out.dump(), "application/json");
  });
  s.server.Post("/api/params", [this](const httplib::Request& req, httplib::Response& res) {
    if (!impl_->may_change(req, res)) return;
    std::string assignment;
    try {
      assignment = nlohmann::json::parse(req.body).at("set").get<std::string>();
    } catch (const std::exception& e) {
      return refuse(res, 400, fmt::format("hdm view: the request is not {{\"set\": \"section.key=value\"}}: {}", e.what()));
    }
    const std::unique_lock write(impl_->lock);
    Params next = impl_->session.params;
    try {
      apply_param_override(next, assignment);
      validate(next);
    } catch (const Error& e) {
      return refuse(res, 400, e.what());
    }
    impl_->session.params = next;
    res.set_content(nlohmann::json{{"set", assignment}}.dump(), "application/json");
  });
  s.server.Get("/api/params.toml", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_header("Content-Disposition", "attachment; filename=\"params.toml\"");
    res.set_content(format_params(impl_->session.params), "application/toml");
  });
  // One series: ?name=<kind>:<name>, e.g. angle_deg:knee_flexion_r, with the run before's as "previous".
  s.server.Get("/api/series", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.get_param_value("name");
    const auto colon = name.find(':');
    const std::shared_lock read(impl_->lock);
    const nlohmann::json& all = impl_->series;
    if (colon == std::string::npos || !all.contains(name.substr(0, colon)) ||
        !all[name.substr(0, colon)].contains(name.substr(colon + 1)))
      return refuse(res, 404, fmt::format("hdm view: no series '{}'; /api/session lists them", name));
    const std::string kind = name.substr(0, colon), key = name.substr(colon + 1);
    nlohmann::json out{{"name", name}, {"time_s", all["time_s"]}, {"values", all[kind][key]}};
    const nlohmann::json& before = impl_->previous_series;
    if (before.is_object() && before.contains(kind) && before[kind].contains(key) && before["time_s"].size() == all["time_s"].size())
      out["previous"] = before[kind][key];
    res.set_content(out.dump(), "application/json");
  });
  // One quantity over the gait cycle (gait_cycle.csv): ?quantity=knee_flexion_angle, with its unit and
  // per side the mean, SD and n at 0..100 % of the stride.
  s.server.Get("/api/gait_cycle", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string quantity = req.get_param_value("quantity");
    const std::shared_lock read(impl_->lock);
    const nlohmann::json& all = impl_->session.gait_cycle;
    if (!all.contains(quantity))
      return refuse(res, 404, fmt::format("hdm view: no gait-cycle quantity '{}'; /api/session lists them under gait_cycle", quantity));
    nlohmann::json out = all[quantity];
    out["quantity"] = quantity;
    res.set_content(out.dump(), "application/json");
  });
  s.server.Get(R"(/files/(.+))", [this, file](const httplib::Request& req, httplib::Response& res) {
    std::string dir;
    {
      const std::shared_lock read(impl_->lock);
      dir = impl_->session.results_dir;
    }
    const std::string path = resolve_inside(dir, req.matches[1].str());
    if (path.empty()) return refuse(res, 404, "hdm view: no such file in the results folder");
    file(path, "application/octet-stream", res);
  });
}

ViewServer::~ViewServer() {
  impl_->cancel = true;
  if (impl_->worker.joinable()) impl_->worker.join();
}

int ViewServer::bind() {
  Impl& s = *impl_;
  s.port = s.options.port == 0 ? s.server.bind_to_any_port(s.options.host)
                               : (s.server.bind_to_port(s.options.host, s.options.port) ? s.options.port : -1);
  if (s.port <= 0)
    fail("hdm view: cannot listen on {}:{} (in use, or not an address of this machine); give another --port or --host", s.options.host,
         s.options.port);
  return s.port;
}

void ViewServer::run() {
  impl_->server.listen_after_bind();
}

void ViewServer::stop() {
  {
    const std::lock_guard l(impl_->run_lock);
    impl_->stopping = true;
  }
  impl_->run_changed.notify_all();
  impl_->cancel = true;
  impl_->server.stop();
}

}  // namespace hdm::cli
