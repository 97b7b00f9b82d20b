// hdm: the command-line front end. Every verb is a thin layer over the hdm library.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <exception>
#include <iostream>

#include "cli/commands.h"
#include "cli/common.h"
#include "hdm/core/error.h"
#include "hdm/core/version.h"

int main(int argc, char** argv) {
  CLI::App app{"hdm: human movement analysis with a 48-DOF body in the Open Dynamics Engine.\n"
               "Units are SI (m, kg, s, N, N m) and angles radians unless an option says otherwise."};
  app.footer(hdm::cli::kExitCodesHelp);
  app.set_version_flag("--version", std::string("hdm ") + hdm::kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  hdm::cli::register_model_command(app);
  hdm::cli::register_params_command(app);
  hdm::cli::register_demo_command(app);
  hdm::cli::register_ik_command(app);
  hdm::cli::register_synth_command(app);
  hdm::cli::register_bench_command(app);
  hdm::cli::register_calibrate_command(app);
  hdm::cli::register_id_command(app);
  hdm::cli::register_analyze_command(app);
  hdm::cli::register_experiment_command(app);
  hdm::cli::register_info_command(app);
  hdm::cli::register_convert_command(app);
  hdm::cli::register_verify_command(app);
  hdm::cli::register_export_command(app);
  hdm::cli::register_export_motion_command(app);
  hdm::cli::register_stream_command(app);
  hdm::cli::register_stream_send_command(app);
  hdm::cli::register_view_command(app);
  hdm::cli::register_batch_command(app);
  hdm::cli::register_catalog_command(app);
  hdm::cli::register_prior_command(app);

  hdm::cli::set_command_line(argc, argv);
  hdm::cli::install_interrupt_cleanup();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const hdm::cli::PoorQuality& e) {
    std::cerr << "hdm: poor result: " << e.what() << "\n";
    return hdm::kExitPoorQuality;
  } catch (const hdm::Error& e) {
    std::cerr << "hdm: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "hdm: internal error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
