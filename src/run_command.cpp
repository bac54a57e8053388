#include "run_command.hpp"

#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <optional>

#include <fmt/format.h>

#include "config.hpp"
#include "dump_writer.hpp"
#include "hash_logger.hpp"
#include "progress_reporter.hpp"
#include "run_directory.hpp"
#include "run_driver.hpp"
#include "lammps_io.hpp"
#include "run_log.hpp"
#include "run_records.hpp"
#include "jam_summary.hpp"
#include "scene_builder.hpp"
#include "state_hash.hpp"

namespace silodem {

namespace {

/// Set by SIGINT / SIGTERM: the run stops after the current step and writes its summary.
std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

/// Thrown from the settling progress callback when the user interrupts.
struct Interrupted {};

void log_header(RunLog& log, const RunOptions& o, const Config& c, const RunDirectory& dir) {
  log.info(fmt::format("silodem {}: {}", SILODEM_VERSION, o.command_line));
  log.info(fmt::format("run directory: {}", dir.path().string()));
  log.info(fmt::format("threads: {}", omp_get_max_threads()));
  std::string holes;
  for (const Orifice& h : c.orifices())
    holes += fmt::format("{}[{:g}, {:g}]", holes.empty() ? "" : " ", h.left(), h.right());
  log.info(fmt::format(
      "scene: width {:g}, floor y {:g} ({}), orifices {}, mu {:g}, dt {:g}, recirculation {}",
      c.silo.width, c.silo.floor_y,
      !c.floor.enabled ? "none"
                       : (c.floor.model == FloorModel::kParticles ? "frozen particles" : "analytic"),
      holes, c.contact.mu, c.contact.dt, c.recirculation.enabled ? "on" : "off"));
  for (const std::string& w : c.warnings) log.warn(w);
}

/// Sedimentation with progress in the log; nullopt (after logging the error) on failure.
std::optional<InitialState> settle(RunLog& log, const Config& c, int& code) {
  log.info(fmt::format("initial: sedimentation of {} grains from a column {:.1f} d high "
                       "(packing fraction {:g}), orifices plugged",
                       fill_grain_count(c), fill_column_height(c), c.initial.packing_fraction));
  using Clock = std::chrono::steady_clock;
  Clock::time_point last_plain = Clock::now(), last_live = last_plain;
  auto progress = [&](const SettleReport& r) {
    if (g_stop.load()) throw Interrupted{};
    const Clock::time_point now = Clock::now();
    const std::string text = fmt::format("settling: t {:.2f} tau  KE per grain {:.3e} (until < {:g})",
                                         r.time, r.ke_per_grain, c.initial.ke_threshold);
    const auto since = [&](Clock::time_point t) {
      return std::chrono::duration<double>(now - t).count();
    };
    if (c.output.progress_every > 0 && since(last_plain) >= c.output.progress_every) {
      last_plain = now;
      if (log.live_enabled())
        log.file_only(text);
      else
        log.info(text);
    }
    if (since(last_live) >= 0.25) {
      last_live = now;
      log.live(text);
    }
  };
  try {
    InitialState st = make_initial_state(c, progress);
    const SettleReport& r = st.settle;
    log.info(fmt::format("settled: t {:.2f} tau ({} steps at dt {:g}), KE per grain {:.3e} < {:g}; "
                         "{} grains on {} floor particles; {} plug particles removed, both "
                         "orifices open",
                         r.time, r.steps, r.dt, r.ke_per_grain, c.initial.ke_threshold, r.grains,
                         r.floor, r.plugs));
    return st;
  } catch (const Interrupted&) {
    log.error("interrupted while settling");
    code = kExitInterrupted;
  } catch (const SettleError& e) {
    log.error(e.what());
    code = kExitSettleError;
  }
  return std::nullopt;
}

int run_with_directory(RunLog& log, const RunOptions& o, const Config& c,
                       std::optional<InitialState> state, const RunDirectory& dir) {
  log_header(log, o, c, dir);
  if (state) {
    log.info(fmt::format("initial: LAMMPS data file {} (frozen type {})", data_file_path(c),
                         c.initial.frozen_type));
  } else {
    int code = kExitOk;
    state = settle(log, c, code);
    if (!state) return code;
  }
  const std::size_t n = state->store.size(), grains = state->store.mobile_count();
  log.info(fmt::format("particles: {} ({} grains, {} frozen); grid x [{:g}, {:g}] y [{:g}, {:g}]",
                       n, grains, n - grains, state->domain.x_lo, state->domain.x_hi,
                       state->domain.y_lo, state->domain.y_hi));

  // The settled packing, reusable as initial.source = "lammps_data" (e.g. for a sweep).
  if (c.initial.source == InitialSource::kSedimentation)
    write_lammps_data(dir.file("initial.data").string(), state->store, state->domain.x_lo,
                      state->domain.x_hi, state->domain.y_lo, state->domain.y_hi, 2,
                      fmt::format("silodem {}: settled packing of run {} (seed {})",
                                  SILODEM_VERSION, c.name, c.seed));
  Simulation sim(sim_params(c, state->domain), std::move(state->store));
  sim.setup();
  RunRecords records(c, dir, to_toml(c));
  return drive_run(log, c, dir, state->domain, sim, records, nullptr);
}

}  // namespace

int drive_run(RunLog& log, const Config& c, const RunDirectory& dir, const Domain& domain,
              Simulation& sim, RunRecords& records, const CheckpointData* resumed) {
  const std::size_t n = sim.store().size();
  RunDriver driver(sim);
  if (resumed) records.resume_from(*resumed);
  records.add_recorders(driver, sim);
  // Exits since the run started (a resumed run's include those before the checkpoint).
  const EventRecorder& exits = *records.recorder();
  driver.emplace<HashLogger>(log, c.output.hash_every);
  const DumpWriter* dumps = nullptr;
  if (c.output.dump_every > 0 || !c.output.dump_steps.empty())
    dumps = &driver.emplace<DumpWriter>(dir.file(RunDirectory::kDumpFile).string(),
                                        c.output.dump_every, c.output.dump_steps,
                                        c.output.dump_frozen, domain);
  records.add_checkpointer(driver);
  if (resumed) load_observer_states(*resumed, {records.recorder(), records.probe()});
  driver.emplace<ProgressReporter>(log, [&exits] { return exits.exit_text(); }, c.steps,
                                   c.output.progress_every);

  const std::string hash0 = hash_hex(state_hash(sim.store(), sim.list(), sim.step_count()));
  nlohmann::json start{{"step", sim.step_count()},
                       {"time", sim.time()},
                       {"logged_step", sim.step_count()},
                       {"config_hash", hash_hex(RunRecords::config_hash(to_toml(c)))},
                       {"seed", c.seed},
                       {"threads", omp_get_max_threads()},
                       {"version", SILODEM_VERSION},
                       {"hash", hash0}};
  if (resumed) start["checkpoint"] = std::filesystem::path(resumed->source).filename().string();
  records.events().write(resumed ? "resume" : "run_start", start);

  log.info(fmt::format("run: {} steps (t = {:g} tau){}", c.steps,
                       static_cast<double>(c.steps) * c.contact.dt,
                       resumed ? fmt::format(", resuming at step {}", sim.step_count()) : ""));
  const RunSummary r = driver.run(c.steps, &g_stop);
  const double steps = static_cast<double>(r.last_step - r.first_step);
  log.info(fmt::format("{}: {} steps, t {:.4f} tau, {:.2f} s wall, {:.0f} steps/s, {:.1f} ns per "
                       "particle-step, {} list rebuilds ({:.2f} s), {} refilters ({:.2f} s), {} steps "
                       "fused ({} of them drifted ahead: no output due after them)",
                       r.stopped_early ? r.stop_reason + " at step " + std::to_string(r.last_step)
                                       : std::string("done"),
                       r.last_step - r.first_step, sim.time(), r.wall_seconds,
                       r.wall_seconds > 0 ? steps / r.wall_seconds : 0.0,
                       steps > 0 ? r.wall_seconds * 1e9 / (steps * static_cast<double>(n)) : 0.0,
                       sim.rebuilds(), sim.rebuild_seconds(), sim.refilters(),
                       sim.refilter_seconds(), sim.fused_steps(), sim.drifts_ahead()));
  log.info(fmt::format("exits: {}", exits.exit_text()));
  if (dumps)
    log.info(fmt::format("dumps: {} frames in {}", dumps->frames(), RunDirectory::kDumpFile));
  const bool interrupted = r.stopped_early && g_stop.load();
  const nlohmann::json summary = records.write_summary(sim, interrupted);
  for (const std::string& line : summary_lines(summary)) log.info(line);
  const std::string hash = hash_hex(state_hash(sim.store(), sim.list(), sim.step_count()));
  log.info(fmt::format("final state hash step={} {}", sim.step_count(), hash));
  records.events().write("run_end", {{"step", sim.step_count()},
                                     {"time", sim.time()},
                                     {"logged_step", sim.step_count()},
                                     {"interrupted", interrupted},
                                     {"hash", hash}});
  if (interrupted)
    log.info(fmt::format("interrupted: checkpoint written; continue with: silodem resume {}",
                         dir.path().string()));
  return interrupted ? kExitInterrupted : kExitOk;
}

void install_stop_signals() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

int run_command(const RunOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  RunLog log(isatty(fileno(stdout)) != 0);

  // Everything that can fail on the inputs fails before the run directory exists.
  Config c;
  std::optional<InitialState> state;
  try {
    c = load_config(o.config_path, o.overrides);
    if (c.initial.source == InitialSource::kLammpsData)
      state = make_initial_state(c);
    else
      check_sedimentation(c);
  } catch (const ConfigError& e) {
    log.error(e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    log.error(e.what());
    return kExitConfigError;
  }
  std::optional<RunDirectory> dir;
  try {
    dir = RunDirectory::create(c, o.out_dir);
    dir->write_config(c);
    log.open(dir->file(RunDirectory::kLogFile).string());
  } catch (const std::exception& e) {
    log.error(e.what());
    return kExitFailure;
  }

  install_stop_signals();
  try {
    return run_with_directory(log, o, c, std::move(state), *dir);
  } catch (const std::exception& e) {
    log.error(e.what());
    return kExitFailure;
  }
}

}  // namespace silodem
