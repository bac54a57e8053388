#pragma once
#include <string>
#include <vector>

namespace silodem {

/// The arguments of `silodem run`.
struct RunOptions {
  std::string config_path;
  std::vector<std::string> overrides;  // --set key=value, in order
  std::string out_dir;                 // --out (empty: runs/<run.name>-<UTC timestamp>)
  int threads = 0;                     // --threads (0: the OpenMP default)
  std::string command_line;            // for the log
};

/// Process exit codes of the command line.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,      // a run that started failed (unstable, I/O)
  kExitConfigError = 2,  // bad config or inputs: nothing was created
  kExitSettleError = 3,  // sedimentation did not settle
  kExitInterrupted = 130,
};

class RunLog;
class RunDirectory;
class RunRecords;
class Simulation;
struct CheckpointData;
struct Config;
struct Domain;

/// The run loop with every standard observer, from a set-up (or, with `resumed`, restored)
/// simulation to run.steps; logs, records and summarises. Returns the process exit code.
int drive_run(RunLog& log, const Config& c, const RunDirectory& dir, const Domain& domain,
              Simulation& sim, RunRecords& records, const CheckpointData* resumed);

/// SIGINT and SIGTERM end the run after the current step (checkpoint and summary written).
void install_stop_signals();

/// `silodem run`: validates everything, creates the run directory, builds the initial state
/// and runs the loop with the standard observers. Returns the process exit code.
int run_command(const RunOptions& o);

}  // namespace silodem
