#pragma once
#include <string>

namespace silodem {

/// The arguments of `silodem resume`.
struct ResumeOptions {
  std::string run_dir;
  int threads = 0;
  std::string command_line;
};

/// `silodem resume RUN_DIR`: continues a run from its newest valid checkpoint (skipping, with
/// a message, any that is truncated or corrupted), bit-identical to a run never stopped.
int resume_command(const ResumeOptions& o);

}  // namespace silodem
