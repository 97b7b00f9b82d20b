#pragma once
// hdm view's HTTP server (docs/view.md): a thin layer over the library's view session
// (hdm/view/view_session.h), on cpp-httplib. It serves the front end's files from the web folder by a
// fixed list of names (no path from a request ever reaches the file system but through the results
// folder's checked lookup), the session's description and frames, and the results folder's files.
#include <memory>
#include <string>

#include "hdm/view/view_session.h"

namespace hdm::cli {

struct ViewServerOptions {
  std::string host = "127.0.0.1";
  int port = 8177;      // 0: any free port
  std::string token;    // when set, every request must carry it (?token= or "Authorization: Bearer")
  std::string web_dir;  // the built front end (index.html, app.js, the npm packages' files)
  std::size_t max_request_bytes = 1 << 20;
};

class ViewServer {
 public:
  ViewServer(ViewSession session, ViewServerOptions options);
  ~ViewServer();
  ViewServer(const ViewServer&) = delete;
  ViewServer& operator=(const ViewServer&) = delete;

  // Binds; returns the port (the chosen one for port 0). Throws hdm::Error when it cannot bind.
  int bind();
  // Serves until stop() (from another thread).
  void run();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The web folder: $HDM_WEB_DIR, else web/ beside the executable (the build tree), else
// ../share/hdm/web from it (an install). Throws hdm::Error naming where it looked.
std::string find_web_dir();

// `digits` random hexadecimal digits (std::random_device): the access token, the pages' names.
std::string random_hex(int digits);

// A file of `root` named by a request path (e.g. "ik/angles.mot"), or "" when the path leaves the
// folder: "..", an absolute path, an encoded or symlinked way out, or a file that is not a regular file.
std::string resolve_inside(const std::string& root, const std::string& relative);

}  // namespace hdm::cli
