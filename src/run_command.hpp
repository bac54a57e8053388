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

/// `silodem run`: validates everything, creates the run directory, builds the initial state
/// and runs the loop with the standard observers. Returns the process exit code.
int run_command(const RunOptions& o);

}  // namespace silodem
