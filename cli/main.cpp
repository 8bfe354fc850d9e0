// vantage: the command line. Each command lives in its own file and registers itself
// with the app (cli/commands.hpp); main() maps errors to exit statuses (DESIGN.md).
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdio>
#include <iostream>

#include "commands.hpp"
#include "vantage/engine/error.hpp"

int main(int argc, char** argv) {
  // A file beyond RLIMIT_FSIZE raises SIGXFSZ, which kills the process mid-write. Ignored,
  // the write fails with EFBIG instead, and every writer reports it like a full disk:
  // "no space left on device" naming the file, exit 1 (storage/atomic_file.hpp).
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"vantage: autonomous 3-D site modeling by a mobile robot"};
  app.set_version_flag("--version", std::string("vantage ") + VANTAGE_VERSION);
  app.require_subcommand(1);
  // Global flags (--threads, --trace) are accepted after the command name too.
  app.fallthrough();
  vantage::cli::GlobalOptions globals;
  vantage::cli::add_global_options(app, globals);
  vantage::cli::register_commands(app, globals);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {  // --print-config and the like: printed, done
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "vantage: error: " << e.what() << "\n"
              << "Run 'vantage --help' for usage.\n";
    return 2;
  }
  try {
    return vantage::cli::run_selected(app, globals);
  } catch (const vantage::Error& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return e.kind() == vantage::ErrorKind::BadInput ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "vantage: error: " << e.what() << "\n";
    return 1;
  }
}
