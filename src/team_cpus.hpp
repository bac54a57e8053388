#pragma once
#include <vector>

namespace silodem {

/// The CPUs of all OpenMP places, each once, when OMP_PROC_BIND binds threads to places
/// (empty when it does not). libgomp binds the initial thread to the first place as the
/// program loads, so this, not the thread's mask, is where the whole team may run.
std::vector<int> bound_team_cpus();

/// The number of CPUs a team of this process can run on: those of bound_team_cpus(), else
/// those of the calling thread's affinity mask. Not omp_get_num_procs() alone: once places
/// are set, libgomp gives the CPUs of the process's first mask, even when every place is the
/// same CPU (OMP_PLACES={0}) and a team of two is oversubscribed.
int team_cpus();

/// Lets the calling thread run on every CPU of the bound team again (bound_team_cpus; no-op
/// when unbound), so that a program it executes sees every place usable: a new image
/// inherits the mask, and libgomp drops the places outside it.
void unbind_for_exec();

}  // namespace silodem
