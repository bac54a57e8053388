#include "resume_command.hpp"

#include <omp.h>
#include <unistd.h>

#include <filesystem>

#include <fmt/format.h>

#include "checkpoint.hpp"
#include "config.hpp"
#include "run_command.hpp"
#include "run_directory.hpp"
#include "run_log.hpp"
#include "run_records.hpp"
#include "scene_builder.hpp"

namespace silodem {

namespace {

/// The cell-grid rectangle the run used (from the config alone, as at its start).
Domain run_domain(const Config& c) {
  return c.initial.source == InitialSource::kLammpsData ? make_initial_state(c).domain
                                                        : scene_domain(c);
}

}  // namespace

int resume_command(const ResumeOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  RunLog log(isatty(fileno(stdout)) != 0);
  std::optional<RunDirectory> dir;
  Config c;
  std::optional<std::pair<std::string, CheckpointData>> ck;
  std::vector<std::string> refused;
  try {
    dir = RunDirectory::open(o.run_dir);
    c = load_config(dir->file(RunDirectory::kConfigFile).string());
    ck = newest_valid_checkpoint(dir->file(RunDirectory::kCheckpointDir).string(), &refused);
  } catch (const std::exception& e) {
    log.error(e.what());
    return kExitConfigError;
  }
  for (const std::string& r : refused) log.warn(fmt::format("refused checkpoint: {}", r));
  if (!ck) {
    log.error(fmt::format("{}: no valid checkpoint to resume from",
                          dir->file(RunDirectory::kCheckpointDir).string()));
    return kExitConfigError;
  }
  const std::string toml = to_toml(c);
  if (ck->second.config_hash != RunRecords::config_hash(toml)) {
    log.error(fmt::format("{}: written for another config (config hash differs from {})",
                          ck->first, dir->file(RunDirectory::kConfigFile).string()));
    return kExitConfigError;
  }
  try {
    log.open(dir->file(RunDirectory::kLogFile).string(), true);
    for (const std::string& r : refused) log.file_only(fmt::format("warning: refused checkpoint: {}", r));
    log.info(fmt::format("silodem {}: {}", SILODEM_VERSION, o.command_line));
    log.info(fmt::format("resuming {} from {} (step {}), threads {}", dir->path().string(),
                         ck->first, ck->second.step, omp_get_max_threads()));
    const Domain domain = run_domain(c);
    Simulation sim(sim_params(c, domain), ck->second.store);
    restore_checkpoint(sim, ck->second);
    RunRecords records(c, *dir, toml);
    install_stop_signals();
    return drive_run(log, c, *dir, domain, sim, records, &ck->second);
  } catch (const std::exception& e) {
    log.error(e.what());
    return kExitFailure;
  }
}

}  // namespace silodem
