#pragma once
// The registry of `vantage` commands. Each command file defines one register_*
// function that adds its CLI11 subcommand(s) and the function to run when selected.
#include <CLI/CLI.hpp>

#include <functional>
#include <string>

#include "vantage/jobs/mission.hpp"

namespace vantage::cli {

/// Flags every command accepts (before or after the command name).
struct GlobalOptions {
  int threads = 0;     ///< --threads N: cpu worker threads, 0 = all cores
  std::string trace;   ///< --trace FILE: Chrome trace of the jobs run
};

/// The function a selected command runs; returns the exit status.
using CommandRunner = std::function<int()>;

/// Registers `run` as what the subcommand `sub` does when it is the one selected.
void add_command(CLI::App* sub, CommandRunner run);

void add_global_options(CLI::App& app, GlobalOptions& globals);
/// Calls every register_* function below.
void register_commands(CLI::App& app, GlobalOptions& globals);
/// Runs the deepest selected subcommand that has a runner.
int run_selected(CLI::App& app, const GlobalOptions& globals);

// One per command file.
void register_store_commands(CLI::App& app, const GlobalOptions& globals);
void register_map_command(CLI::App& app, const GlobalOptions& globals);
void register_integrate_command(CLI::App& app, const GlobalOptions& globals);
void register_nbv_command(CLI::App& app, const GlobalOptions& globals);
void register_path_command(CLI::App& app, const GlobalOptions& globals);
void register_plan_views_command(CLI::App& app, const GlobalOptions& globals);
void register_tour_command(CLI::App& app, const GlobalOptions& globals);
void register_sim_command(CLI::App& app, const GlobalOptions& globals);
/// `sim survey`, under the `sim` command.
void register_sim_survey_command(CLI::App& sim, const GlobalOptions& globals);
void register_align_command(CLI::App& app, const GlobalOptions& globals);
void register_register_command(CLI::App& app, const GlobalOptions& globals);
void register_batch_command(CLI::App& app, const GlobalOptions& globals);
void register_model_command(CLI::App& app, const GlobalOptions& globals);
void register_mission_command(CLI::App& app, const GlobalOptions& globals);
void register_evaluate_command(CLI::App& app, const GlobalOptions& globals);
/// The mission's settings shared by `mission` and `evaluate` (budgets, stage-2 stop rules,
/// samples, scanner step, faults, the ceiling cache, --config, --print-config),
/// cli/mission_command.cpp. Call the returned function before the run: it reads the
/// --config file (BadInput naming the file and key) and applies the flags given over it.
std::function<void()> add_mission_settings(CLI::App* cmd, jobs::MissionRequest& request);
void register_localize_command(CLI::App& app, const GlobalOptions& globals);
/// `map crop` (cli/map_crop_command.cpp), added to the `map` group.
void add_map_crop_command(CLI::App& map);
/// `localize wifi-eval` (cli/localize_wifi_eval.cpp), added to the `localize` group.
void add_localize_wifi_eval_command(CLI::App& localize, const GlobalOptions& globals);
/// `store import-bag`, `store export-bag` and `sim ros` (cli/ros_commands.cpp), under `store`
/// and `sim`; only in a build with the ROS bridge (VANTAGE_WITH_ROS).
void register_ros_commands(CLI::App& app, const GlobalOptions& globals);

}  // namespace vantage::cli
