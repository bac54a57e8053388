#pragma once
#include <string>

namespace silodem {

/// The arguments of `silodem replay`.
struct ReplayOptions {
  std::string run_dir;
  long event = -1;      // --event K: the event's "seq" in events.jsonl
  double before = 1.0;  // --before T (tau): dense output from T before the event
  double after = 1.0;   // --after T (tau): ... until T after it
  double every = 0.01;  // --every DT (tau): frame interval
  int threads = 0;
  std::string out;      // --out DIR (default RUN_DIR/replay-K)
  std::string command_line;
};

/// Exit code of a replay whose state hash at the event differs from the logged one.
inline constexpr int kExitHashMismatch = 4;

/// `silodem replay RUN_DIR --event K`: restores the newest checkpoint before the event,
/// re-simulates through it writing dense LAMMPS dump frames, and checks the state hash at the
/// event's step against the logged one (fails loudly on a mismatch).
int replay_command(const ReplayOptions& o);

}  // namespace silodem
