#include "commands.hpp"

#include <iostream>
#include <map>

namespace vantage::cli {

namespace {
std::map<const CLI::App*, CommandRunner>& runners() {
  static std::map<const CLI::App*, CommandRunner> map;
  return map;
}
}  // namespace

void add_command(CLI::App* sub, CommandRunner run) { runners()[sub] = std::move(run); }

void add_global_options(CLI::App& app, GlobalOptions& globals) {
  app.add_option("--threads", globals.threads,
                 "Worker threads for computation (count; default 0 = all cores)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--trace", globals.trace,
                 "Write a Chrome trace of every job run (JSON file; open in chrome://tracing "
                 "or Perfetto)");
}

void register_commands(CLI::App& app, GlobalOptions& globals) {
  register_store_commands(app, globals);
  register_map_command(app, globals);
  register_integrate_command(app, globals);
  register_nbv_command(app, globals);
  register_path_command(app, globals);
  register_plan_views_command(app, globals);
  register_tour_command(app, globals);
  register_sim_command(app, globals);
  register_align_command(app, globals);
  register_register_command(app, globals);
  register_batch_command(app, globals);
  register_model_command(app, globals);
  register_mission_command(app, globals);
  register_evaluate_command(app, globals);
  register_localize_command(app, globals);
#ifdef VANTAGE_WITH_ROS
  register_ros_commands(app, globals);  // under `store` and `sim`
#endif
}

int run_selected(CLI::App& app, const GlobalOptions& globals) {
  (void)globals;
  const CLI::App* current = &app;
  CommandRunner chosen;
  for (;;) {
    auto it = runners().find(current);
    if (it != runners().end()) chosen = it->second;
    auto selected = current->get_subcommands();
    if (selected.empty()) break;
    current = selected.front();
  }
  if (!chosen) {
    std::cerr << current->help();
    return 2;
  }
  return chosen();
}

}  // namespace vantage::cli
