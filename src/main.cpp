// silodem command line: `silodem run CONFIG [--set key=value]... [--out DIR] [--threads N]`.
#include <string>

#include <CLI/CLI.hpp>

#include "run_command.hpp"

int main(int argc, char** argv) {
  using namespace silodem;
  CLI::App app{"silodem: discrete-element simulation of grains draining from a two-orifice silo"};
  app.set_version_flag("--version", SILODEM_VERSION);
  app.require_subcommand(1);

  RunOptions run;
  CLI::App* run_cmd = app.add_subcommand("run", "run a simulation from a TOML config");
  run_cmd->add_option("config", run.config_path, "config file (TOML)")->required();
  run_cmd->add_option("--set", run.overrides, "override a config key, e.g. --set contact.mu=0.2")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  run_cmd->add_option("--out", run.out_dir, "run directory (default runs/<run.name>-<UTC time>)")
      ->type_name("DIR");
  run_cmd->add_option("--threads", run.threads, "OpenMP threads (default: OMP_NUM_THREADS)")
      ->check(CLI::PositiveNumber);
  // `resume RUN_DIR` and `replay RUN_DIR --event K` are added here by later issues.

  CLI11_PARSE(app, argc, argv);
  for (int k = 0; k < argc; ++k) run.command_line += (k ? " " : "") + std::string(argv[k]);
  if (run_cmd->parsed()) return run_command(run);
  return kExitFailure;
}
