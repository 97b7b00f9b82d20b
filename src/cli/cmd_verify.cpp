// hdm verify FOLDER: checks an output folder against its manifest.json (every file's size and SHA-256,
// nothing missing, nothing added).
#include <fmt/format.h>

#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/manifest.h"

namespace hdm::cli {

void register_verify_command(CLI::App& app) {
  struct Opts {
    std::string folder;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = app.add_subcommand("verify",
                                 "check an output folder (hdm analyze, ik, id, experiment) against its manifest.json: every file listed "
                                 "with the size (bytes) and SHA-256 it was written with, none missing, none added; exit status 1 if not");
  cmd->add_option("FOLDER", o->folder, "output folder holding manifest.json")->required();
  cmd->add_flag("--json", o->json, "print {folder, ok, files, problems, command_line, hdm_version, started_utc, finished_utc}");
  cmd->callback([o] {
    const ManifestCheck c = verify_manifest(o->folder);
    if (o->json) {
      print_json({{"folder", o->folder},
                  {"ok", c.ok()},
                  {"files", c.manifest.files.size()},
                  {"problems", c.problems},
                  {"command_line", c.manifest.command_line},
                  {"hdm_version", c.manifest.hdm_version},
                  {"started_utc", c.manifest.started_utc},
                  {"finished_utc", c.manifest.finished_utc}});
    } else if (c.ok()) {
      fmt::print("{}: {} files as the manifest lists them (hdm {}, finished {}: {})\n", o->folder, c.manifest.files.size(),
                 c.manifest.hdm_version, c.manifest.finished_utc, c.manifest.command_line);
    }
    if (!c.ok()) {
      std::string lines;
      for (const std::string& p : c.problems) lines += "\n  " + p;
      fail("{}: does not match its manifest.json ({} problems, {} files listed):{}", o->folder, c.problems.size(), c.manifest.files.size(), lines);
    }
  });
}

}  // namespace hdm::cli
