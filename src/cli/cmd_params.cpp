// hdm params show | write: the simulation parameter set (softness and strength of every constraint).
#include <fmt/format.h>

#include <memory>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/file_util.h"
#include "hdm/core/output_folder.h"

namespace hdm::cli {

void register_params_command(CLI::App& app) {
  auto* params = app.add_subcommand("params", "show or write the simulation parameters (CFM, ERP, friction, motor and residual limits)");
  params->require_subcommand(1);

  struct ShowOpts {
    ParamOptions params;
    bool json = false;
  };
  auto show_opts = std::make_shared<ShowOpts>();
  auto* show = params->add_subcommand("show", "print every parameter with its value, unit and meaning (after --params and --set)");
  add_param_options(show, show_opts->params);
  show->add_flag("--json", show_opts->json, "print JSON: {section: {key: value}}");
  show->callback([show_opts] {
    const Params p = load_params(show_opts->params);
    if (show_opts->json) {
      print_json(params_to_json(p));
    } else {
      fmt::print("{}", format_params(p));
    }
  });

  struct WriteOpts {
    std::string path;
    ParamOptions params;
  };
  auto write_opts = std::make_shared<WriteOpts>();
  auto* write = params->add_subcommand("write", "write the parameters (defaults, or after --params/--set) to a TOML file to edit");
  write->add_option("FILE", write_opts->path, "output parameter file (.toml)")->required();
  add_param_options(write, write_opts->params);
  write->callback([write_opts] {
    check_output_files({write_opts->path}, {write_opts->params.file});
    write_text_file(write_opts->path, format_params(load_params(write_opts->params)));
    fmt::print("wrote {}\n", write_opts->path);
  });
}

}  // namespace hdm::cli
