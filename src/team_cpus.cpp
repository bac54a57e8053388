#include "team_cpus.hpp"

#include <omp.h>
#include <sched.h>

#include <algorithm>

namespace silodem {

std::vector<int> bound_team_cpus() {
  const int places = omp_get_num_places();
  if (omp_get_proc_bind() == omp_proc_bind_false || places <= 0) return {};
  std::vector<int> ids;
  for (int p = 0; p < places; ++p) {
    std::vector<int> place(static_cast<std::size_t>(omp_get_place_num_procs(p)));
    omp_get_place_proc_ids(p, place.data());
    ids.insert(ids.end(), place.begin(), place.end());
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

int team_cpus() {
  const std::vector<int> bound = bound_team_cpus();
  return bound.empty() ? omp_get_num_procs() : static_cast<int>(bound.size());
}

void unbind_for_exec() {
  const std::vector<int> bound = bound_team_cpus();
  if (bound.empty()) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : bound)
    if (cpu >= 0 && cpu < CPU_SETSIZE) CPU_SET(cpu, &set);
  sched_setaffinity(0, sizeof set, &set);  // on failure the new image runs as bound before
}

}  // namespace silodem
