#include "cli/view_server.h"

#include <fmt/format.h>
#include <httplib.h>
#include <unistd.h>
#include <zlib.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <shared_mutex>
#include <sstream>

#include "hdm/core/error.h"
#include "hdm/core/file_util.h"
#include "hdm/sim/params.h"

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

// gzip of a text, made once at start: httplib would otherwise compress each answer anew, with brotli
// at its slowest setting when the browser accepts it (2 s for three.js).
std::string gzipped(const std::string& text) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) return {};
  std::string out(deflateBound(&z, static_cast<uLong>(text.size())) + 32, '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
  z.avail_in = static_cast<uInt>(text.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  return rc == Z_STREAM_END ? out : std::string();
}

struct Asset {
  std::string content, gzip, type;
};

void send(const Asset& a, const httplib::Request& req, httplib::Response& res) {
  if (!a.gzip.empty() && req.get_header_value("Accept-Encoding").find("gzip") != std::string::npos) {
    res.set_header("Content-Encoding", "gzip");
    res.set_content(a.gzip, a.type);
  } else {
    res.set_header("Content-Encoding", "identity");  // keeps httplib from compressing it again
    res.set_content(a.content, a.type);
  }
}

}  // namespace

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
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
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

struct ViewServer::Impl {
  ViewSession session;
  ViewServerOptions options;
  httplib::Server server;
  std::string description;             // JSON
  std::string frames;                  // float32 blob
  nlohmann::json series;               // view_series
  std::map<std::string, Asset> files;  // the page and its assets, read and compressed once
  std::shared_mutex lock;              // readers share the session; a re-fit replaces it
  std::atomic<bool> running{false};    // one run at a time

  void rebuild() {
    series = view_series(session);
    description = view_description(session, series).dump();
    frames = view_frames_blob(session);
  }
  int port = 0;

  bool authorized(const httplib::Request& req) const {
    if (options.token.empty()) return true;
    if (req.has_param("token") && req.get_param_value("token") == options.token) return true;
    if (req.get_header_value("Authorization") == "Bearer " + options.token) return true;
    // The page's own requests (its scripts, styles and API calls) carry the cookie the page was given.
    return req.get_header_value("Cookie").find("hdm_token=" + options.token) != std::string::npos;
  }
};

ViewServer::ViewServer(ViewSession session, ViewServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.session = std::move(session);
  s.options = std::move(options);
  s.rebuild();
  s.server.set_payload_max_length(s.options.max_request_bytes);
  auto load = [&](const std::string& key, const std::string& file, const std::string& type) {
    Asset a;
    a.content = read_text_file((fs::path(s.options.web_dir) / file).string());
    a.gzip = gzipped(a.content);
    a.type = type;
    s.files[key] = std::move(a);
  };
  load("index.html", "index.html", "text/html");
  for (const auto& [name, file] : assets()) load(name, file.first, file.second);
  s.server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (impl_->authorized(req)) return httplib::Server::HandlerResponse::Unhandled;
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
  // Fit the poses again without some markers: {"detached": ["LKNE", ...]}. One run at a time (409
  // while one runs); a bad request is 400 with the library's message.
  s.server.Post("/api/fit", [this](const httplib::Request& req, httplib::Response& res) {
    bool idle = false;
    if (!impl_->running.compare_exchange_strong(idle, true)) {
      res.status = 409;
      res.set_content("hdm view: a fit is running; wait for it", "text/plain");
      return;
    }
    struct Done {
      std::atomic<bool>& flag;
      ~Done() { flag = false; }
    } done{impl_->running};
    std::vector<std::string> detached;
    try {
      const nlohmann::json body = nlohmann::json::parse(req.body);
      if (body.contains("detached")) detached = body.at("detached").get<std::vector<std::string>>();
    } catch (const std::exception& e) {
      res.status = 400;
      res.set_content(fmt::format("hdm view: the fit request is not {{\"detached\": [marker names]}}: {}", e.what()), "text/plain");
      return;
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
      impl_->session = std::move(next);
      impl_->rebuild();
      res.set_content(
          nlohmann::json{{"run", impl_->session.run}, {"marker_rms_m", impl_->session.marker_rms_m}, {"seconds", seconds}}.dump(),
          "application/json");
    } catch (const Error& e) {
      res.status = 400;
      res.set_content(e.what(), "text/plain");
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
    std::string assignment;
    try {
      assignment = nlohmann::json::parse(req.body).at("set").get<std::string>();
    } catch (const std::exception& e) {
      res.status = 400;
      res.set_content(fmt::format("hdm view: the request is not {{\"set\": \"section.key=value\"}}: {}", e.what()), "text/plain");
      return;
    }
    const std::unique_lock write(impl_->lock);
    Params next = impl_->session.params;
    try {
      apply_param_override(next, assignment);
      validate(next);
    } catch (const Error& e) {
      res.status = 400;
      res.set_content(e.what(), "text/plain");
      return;
    }
    impl_->session.params = next;
    res.set_content(nlohmann::json{{"set", assignment}}.dump(), "application/json");
  });
  s.server.Get("/api/params.toml", [this](const httplib::Request&, httplib::Response& res) {
    const std::shared_lock read(impl_->lock);
    res.set_header("Content-Disposition", "attachment; filename=\"params.toml\"");
    res.set_content(format_params(impl_->session.params), "application/toml");
  });
  // One series: ?name=<kind>:<name>, e.g. angle_deg:knee_flexion_r.
  s.server.Get("/api/series", [this](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.get_param_value("name");
    const auto colon = name.find(':');
    const std::shared_lock read(impl_->lock);
    const nlohmann::json& all = impl_->series;
    if (colon == std::string::npos || !all.contains(name.substr(0, colon)) ||
        !all[name.substr(0, colon)].contains(name.substr(colon + 1))) {
      res.status = 404;
      res.set_content(fmt::format("hdm view: no series '{}'; /api/session lists them", name), "text/plain");
      return;
    }
    nlohmann::json out{{"name", name}, {"time_s", all["time_s"]}, {"values", all[name.substr(0, colon)][name.substr(colon + 1)]}};
    // The run before, for comparison (angles, once the poses were fitted again).
    const std::string before = "previous_" + name.substr(0, colon);
    if (all.contains(before) && all[before].contains(name.substr(colon + 1))) out["previous"] = all[before][name.substr(colon + 1)];
    res.set_content(out.dump(), "application/json");
  });
  s.server.Get(R"(/files/(.+))", [this, file](const httplib::Request& req, httplib::Response& res) {
    const std::string path = resolve_inside(impl_->session.results_dir, req.matches[1].str());
    if (path.empty()) {
      res.status = 404;
      res.set_content("hdm view: no such file in the results folder", "text/plain");
      return;
    }
    file(path, "application/octet-stream", res);
  });
}

ViewServer::~ViewServer() = default;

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
  impl_->server.stop();
}

}  // namespace hdm::cli
