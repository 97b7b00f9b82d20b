#pragma once
// Each verb registers itself on the top-level app. Add a new verb in its own cmd_<verb>.cpp and list
// its register function here and in main.cpp.
#include <CLI/CLI.hpp>

namespace hdm::cli {

void register_model_command(CLI::App& app);
void register_params_command(CLI::App& app);
void register_demo_command(CLI::App& app);
void register_ik_command(CLI::App& app);
void register_synth_command(CLI::App& app);
void register_bench_command(CLI::App& app);
void register_calibrate_command(CLI::App& app);
void register_id_command(CLI::App& app);
void register_analyze_command(CLI::App& app);
void register_experiment_command(CLI::App& app);
void register_info_command(CLI::App& app);
void register_convert_command(CLI::App& app);
void register_verify_command(CLI::App& app);
void register_export_command(CLI::App& app);
void register_export_motion_command(CLI::App& app);
void register_stream_command(CLI::App& app);
void register_stream_send_command(CLI::App& app);
void register_view_command(CLI::App& app);
void register_batch_command(CLI::App& app);
void register_catalog_command(CLI::App& app);
void register_prior_command(CLI::App& app);

}  // namespace hdm::cli
