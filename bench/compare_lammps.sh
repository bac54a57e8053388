#!/usr/bin/env bash
# Times silodem and LAMMPS on the shared reference scene in the same invocation, alternating
# them, and prints ns per particle-step of each and their ratio.
#   bench/compare_lammps.sh [--steps N] [--repeats R] [--threads "1 2"] [--build DIR] [--data FILE]
# --data: another settled state with the reference orifice layout (small 4 d orifice at x = 25,
# large 8 d at x = 65), e.g. a paper-scale run's initial.data; its box gives the wall distance.
# Installs Debian's lammps if `lmp` is missing. LAMMPS runs on 1 MPI rank (and on as many ranks
# as the largest thread count, for reference).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/.." && pwd)"
steps=20000
repeats=3
threads="1 2"
build="$root/build"
data="$root/tests/data/settled_w40_mu0.1.data"
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
if ! command -v lmp >/dev/null; then
  echo "lmp not found: installing Debian's lammps" >&2
  [ "$(id -u)" -eq 0 ] && apt-get install -y lammps || sudo apt-get install -y lammps
fi
bin="$build/bench/silodem_reference_bench"
[ -x "$bin" ] || { echo "build $bin first (tools/build.sh)" >&2; exit 1; }
[ -f "$data" ] || { echo "--data $data: no such file (a LAMMPS data file of a settled silo)" >&2; exit 2; }
data="$(realpath "$data")"
width=$(awk '/ xlo xhi$/{print $2 - $1; exit}' "$data")
particles=$(awk '/ atoms$/{print $1; exit}' "$data")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

lammps_ns() {  # ranks -> ns per particle-step
  local ranks=$1 out
  if [ "$ranks" -eq 1 ]; then
    out=$(cd "$work" && lmp -in "$here/lammps_silo_bench.in" -var in "$data" -var W "$width" -var N "$steps" -log "$work/l.log" >/dev/null 2>&1; cat "$work/l.log")
  else
    out=$(cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in "$here/lammps_silo_bench.in" -var in "$data" -var W "$width" -var N "$steps" -log "$work/l.log" >/dev/null 2>&1; cat "$work/l.log")
  fi
  echo "$out" | awk -v n="$particles" -v s="$steps" '/^Loop time of/{printf "%.3f", $4*1e9/(n*s)}'
}
silodem_ns() {  # threads -> ns per particle-step (wall clock)
  OMP_NUM_THREADS=$1 "$bin" --steps "$steps" --data "$data" | sed -n 's/.* ns_per_particle_step=\([0-9.]*\).*/\1/p'
}

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc --all) cores; date: $(date -u +%Y-%m-%dT%H:%MZ)"
echo "scene: $data ($particles particles), $steps steps, dt 2.5e-5"
declare -A best
for r in $(seq 1 "$repeats"); do
  for t in $threads; do
    l=$(lammps_ns "$t"); s=$(silodem_ns "$t")
    echo "repeat $r: lammps np=$t ${l} ns/particle-step | silodem threads=$t ${s} ns/particle-step"
    for key in "l$t:$l" "s$t:$s"; do
      k=${key%%:*}; v=${key#*:}
      if [ -z "${best[$k]:-}" ] || awk -v a="$v" -v b="${best[$k]}" 'BEGIN{exit !(a<b)}'; then best[$k]=$v; fi
    done
  done
done
echo "best of $repeats (ns per particle-step):"
for t in $threads; do
  printf "  threads/ranks=%s  lammps %s  silodem %s  lammps(np=1)/silodem = %.2fx  lammps(np=%s)/silodem = %.2fx\n" \
    "$t" "${best[l$t]}" "${best[s$t]}" \
    "$(awk -v a="${best[l1]}" -v b="${best[s$t]}" 'BEGIN{print a/b}')" "$t" \
    "$(awk -v a="${best[l$t]}" -v b="${best[s$t]}" 'BEGIN{print a/b}')"
done
