#include "replay_command.hpp"

#include <omp.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "checkpoint.hpp"
#include "config.hpp"
#include "event_log.hpp"
#include "lammps_io.hpp"
#include "run_command.hpp"
#include "run_directory.hpp"
#include "run_records.hpp"
#include "scene_builder.hpp"
#include "state_hash.hpp"

namespace silodem {

namespace fs = std::filesystem;

namespace {

/// The newest checkpoint at or before `step` that reads and verifies (older ones tried next).
std::optional<CheckpointData> checkpoint_before(const std::string& dir, Step step) {
  const std::vector<std::string> all = list_checkpoints(dir);
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    const std::string name = fs::path(*it).stem().string();
    if (std::stoll(name.substr(name.find('-') + 1)) > step) continue;
    try {
      return read_checkpoint(*it);
    } catch (const CheckpointError& e) {
      std::fprintf(stderr, "warning: refused checkpoint: %s\n", e.what());
    }
  }
  return std::nullopt;
}

}  // namespace

int replay_command(const ReplayOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  try {
    const RunDirectory dir = RunDirectory::open(o.run_dir);
    const Config c = load_config(dir.file(RunDirectory::kConfigFile).string());
    const auto events = read_event_log(dir.file(RunDirectory::kEventsFile).string());
    const nlohmann::json* ev = nullptr;
    for (const auto& e : events)
      if (e.contains("seq") && e["seq"] == o.event) ev = &e;
    if (!ev || !ev->contains("step") || !ev->contains("hash")) {
      std::fprintf(stderr, "error: --event %ld: no such event with a step and a hash in %s (%zu events)\n",
                   o.event, dir.file(RunDirectory::kEventsFile).c_str(), events.size());
      return kExitConfigError;
    }
    const double dt = c.contact.dt;
    const Step at = (*ev)["step"].get<Step>();
    const Step first = std::max<Step>(0, at - std::llround(o.before / dt));
    const Step last = at + std::llround(o.after / dt);
    const Step every = std::max<Step>(1, std::llround(o.every / dt));
    const std::string ckdir = dir.file(RunDirectory::kCheckpointDir).string();
    std::optional<CheckpointData> ck = checkpoint_before(ckdir, first);
    if (!ck) ck = checkpoint_before(ckdir, at);
    if (!ck) {
      std::fprintf(stderr, "error: %s: no valid checkpoint at or before step %lld\n", ckdir.c_str(),
                   static_cast<long long>(at));
      return kExitConfigError;
    }
    const Domain domain = c.initial.source == InitialSource::kLammpsData
                              ? make_initial_state(c).domain
                              : scene_domain(c);
    Simulation sim(sim_params(c, domain), ck->store);
    restore_checkpoint(sim, *ck);
    const fs::path out = o.out.empty() ? dir.path() / fmt::format("replay-{}", o.event) : fs::path(o.out);
    fs::create_directories(out);
    const std::string dump = (out / "dump.lammpstrj").string();
    std::ofstream frames(dump, std::ios::trunc);
    std::printf("replay of event %ld (%s%s) at step %lld, t %.6g tau, from %s (step %lld), "
                "frames every %lld steps from step %lld to %lld, threads %d\n",
                o.event, (*ev)["event"].get<std::string>().c_str(),
                ev->contains("orifice") ? (", " + (*ev)["orifice"].get<std::string>() + " orifice").c_str() : "",
                static_cast<long long>(at), static_cast<double>(at) * dt, ck->source.c_str(),
                static_cast<long long>(ck->step), static_cast<long long>(every),
                static_cast<long long>(std::max(first, ck->step)), static_cast<long long>(last),
                omp_get_max_threads());
    std::string replayed;
    long written = 0;
    auto visit = [&] {
      const Step s = sim.step_count();
      if (s >= first && (s - first) % every == 0) {
        write_lammps_dump_frame(frames, sim.store(), s, domain.x_lo, domain.x_hi, domain.y_lo,
                                domain.y_hi, c.output.dump_frozen);
        ++written;
      }
      if (s == at) replayed = hash_hex(state_hash(sim.store(), sim.list(), s));
    };
    visit();
    sim.advance(last - sim.step_count(), [&] {
      visit();
      return true;
    });
    frames.close();
    const std::string logged = (*ev)["hash"].get<std::string>();
    std::printf("wrote %ld frames to %s\n", written, dump.c_str());
    if (replayed != logged) {
      std::fprintf(stderr,
                   "error: MISMATCH: the replayed state hash at step %lld is %s, the run logged %s; "
                   "this replay does not reproduce the run\n",
                   static_cast<long long>(at), replayed.c_str(), logged.c_str());
      return kExitHashMismatch;
    }
    std::printf("state hash at step %lld: %s matches the logged hash\n", static_cast<long long>(at),
                replayed.c_str());
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return kExitFailure;
  }
}

}  // namespace silodem
