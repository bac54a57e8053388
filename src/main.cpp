// silodem command line: run CONFIG [--set key=value]... | resume RUN_DIR | replay RUN_DIR --event K.
#include <string>

#include <CLI/CLI.hpp>

#include "huge_page_heap.hpp"
#include "replay_command.hpp"
#include "resume_command.hpp"
#include "run_command.hpp"

int main(int argc, char** argv) {
  using namespace silodem;
  reexec_with_huge_page_heap(argv);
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

  ResumeOptions resume;
  CLI::App* resume_cmd = app.add_subcommand("resume", "continue a run from its newest valid checkpoint");
  resume_cmd->add_option("run_dir", resume.run_dir, "run directory")->required();
  resume_cmd->add_option("--threads", resume.threads, "OpenMP threads (default: OMP_NUM_THREADS)")
      ->check(CLI::PositiveNumber);

  ReplayOptions replay;
  CLI::App* replay_cmd =
      app.add_subcommand("replay", "re-simulate a logged event bit for bit with dense output");
  replay_cmd->add_option("run_dir", replay.run_dir, "run directory")->required();
  replay_cmd->add_option("--event", replay.event, "event number K (its \"seq\" in events.jsonl)")
      ->required()
      ->check(CLI::NonNegativeNumber);
  replay_cmd->add_option("--before", replay.before, "dense output from T tau before the event")
      ->check(CLI::NonNegativeNumber);
  replay_cmd->add_option("--after", replay.after, "dense output until T tau after the event")
      ->check(CLI::NonNegativeNumber);
  replay_cmd->add_option("--every", replay.every, "frame interval (tau), default 0.01")
      ->check(CLI::PositiveNumber);
  replay_cmd->add_option("--threads", replay.threads, "OpenMP threads")->check(CLI::PositiveNumber);
  replay_cmd->add_option("--out", replay.out, "output folder (default RUN_DIR/replay-K)");

  CLI11_PARSE(app, argc, argv);
  std::string line;
  for (int k = 0; k < argc; ++k) line += (k ? " " : "") + std::string(argv[k]);
  run.command_line = resume.command_line = replay.command_line = line;
  if (run_cmd->parsed()) return run_command(run);
  if (resume_cmd->parsed()) return resume_command(resume);
  if (replay_cmd->parsed()) return replay_command(replay);
  return kExitFailure;
}
