#!/usr/bin/env bash
# Times silodem and LAMMPS on the shared reference scene in the same invocation, alternating
# them, and prints ns per particle-step of each and their ratio.
#   bench/compare_lammps.sh [--steps N] [--repeats R] [--threads "1 2"] [--build DIR] [--data FILE]
#                           [--cpus "0 1"] [--lammps-heap huge|plain] [--ceiling] [--interleaved]
# --data: another settled state with the reference orifice layout (small 4 d orifice at x = 25,
# large 8 d at x = 65), e.g. a paper-scale run's initial.data; its box gives the wall distance.
# --cpus: also run the one-process pair (LAMMPS np=1 and silodem on 1 thread) pinned to each
# listed CPU in turn (taskset), and print their ratio per CPU: the vCPUs of a VM can differ
# in speed by 20 %, which an unpinned pair may straddle.
# --lammps-heap: silodem re-executes itself with glibc's huge-page heap (GLIBC_TUNABLES=
# glibc.malloc.hugetlb=1, src/huge_page_heap.hpp; its step's arrays come from its own
# huge-page arena, src/array_arena.hpp); LAMMPS gets the same heap (huge, the default) or
# runs as Debian ships it (plain).
# --ceiling: each repeat also runs two 1-thread silodem processes at once, one pinned to each
# of CPUs 0 and 1, and prints how much more the two do together than one alone (the mean of
# the repeat's 1-thread run before them and another right after): the 2-thread speed-up the
# machine gives two streams that share nothing, against which threads=1/threads=2 reads.
# --interleaved: each repeat also runs silodem_param_ab with 1 thread against the largest
# thread count, one simulation of the scene advanced 1000 steps at a time by either team in
# turn, and prints the median of the rounds' speed-ups: the ratio threads=1/threads=N with
# the host's drift between two runs taken out.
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
cpus=""
lammps_heap=huge
ceiling=0
interleaved=0
while [ $# -gt 0 ]; do
  case "$1" in
    --steps) steps="$2"; shift 2 ;;
    --repeats) repeats="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --data) data="$2"; shift 2 ;;
    --cpus) cpus="$2"; shift 2 ;;
    --ceiling) ceiling=1; shift ;;
    --interleaved) interleaved=1; shift ;;
    --lammps-heap)
      case "$2" in
        huge|plain) lammps_heap="$2"; shift 2 ;;
        *) echo "--lammps-heap '$2': allowed are huge and plain" >&2; exit 2 ;;
      esac ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
if ! command -v lmp >/dev/null; then
  echo "lmp not found: installing Debian's lammps" >&2
  [ "$(id -u)" -eq 0 ] && apt-get install -y lammps || sudo apt-get install -y lammps
fi
bin="$build/bench/silodem_reference_bench"
[ -x "$bin" ] || { echo "build $bin first (tools/build.sh)" >&2; exit 1; }
# Ascending, so that each repeat's LAMMPS np=1 time exists before the ratios that use it.
threads=$(printf '%s\n' $threads | sort -n | uniq | xargs)
case " $threads " in
  *" 1 "*) ;;
  *) echo "--threads \"$threads\": must include 1 (every ratio is taken against LAMMPS on 1 process)" >&2; exit 2 ;;
esac
for c in $cpus; do
  taskset -c "$c" true 2>/dev/null || { echo "--cpus: cannot run on CPU $c (this machine has CPUs 0-$(($(nproc --all) - 1)))" >&2; exit 2; }
done
[ -f "$data" ] || { echo "--data $data: no such file (a LAMMPS data file of a settled silo)" >&2; exit 2; }
data="$(realpath "$data")"
width=$(awk '/ xlo xhi$/{print $2 - $1; exit}' "$data")
particles=$(awk '/ atoms$/{print $1; exit}' "$data")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

lammps_ns() {  # ranks [pin prefix...] -> ns per particle-step
  local ranks=$1 out
  shift
  # The heap silodem runs with (the ranks inherit it from mpirun).
  if [ "$lammps_heap" = huge ]; then export GLIBC_TUNABLES=glibc.malloc.hugetlb=1; else unset GLIBC_TUNABLES; fi
  if [ "$ranks" -eq 1 ]; then
    out=$(cd "$work" && "$@" lmp -in "$here/lammps_silo_bench.in" -var in "$data" -var W "$width" -var N "$steps" -log "$work/l.log" >/dev/null 2>&1; cat "$work/l.log")
  else
    out=$(cd "$work" && mpirun --allow-run-as-root --oversubscribe -np "$ranks" lmp -in "$here/lammps_silo_bench.in" -var in "$data" -var W "$width" -var N "$steps" -log "$work/l.log" >/dev/null 2>&1; cat "$work/l.log")
  fi
  echo "$out" | awk -v n="$particles" -v s="$steps" '/^Loop time of/{printf "%.3f", $4*1e9/(n*s)}'
}
silodem_ns() {  # threads [pin prefix...] -> ns per particle-step (wall clock)
  local t=$1
  shift
  OMP_NUM_THREADS=$t "$@" "$bin" --steps "$steps" --data "$data" >"$work/s.out"
  sed -n 's/.* ns_per_particle_step=\([0-9.]*\).*/\1/p' "$work/s.out"
}
silodem_two_at_once() {  # -> "a b": ns per particle-step of two 1-thread runs on CPUs 0 and 1 at once
  OMP_NUM_THREADS=1 taskset -c 0 "$bin" --steps "$steps" --data "$data" >"$work/c0.out" &
  local other=$!
  OMP_NUM_THREADS=1 taskset -c 1 "$bin" --steps "$steps" --data "$data" >"$work/c1.out"
  wait "$other"
  local a b
  a=$(sed -n 's/.* ns_per_particle_step=\([0-9.]*\).*/\1/p' "$work/c0.out")
  b=$(sed -n 's/.* ns_per_particle_step=\([0-9.]*\).*/\1/p' "$work/c1.out")
  echo "$(measured "silodem 1 thread on CPU 0 (two at once)" "$a") $(measured "silodem 1 thread on CPU 1 (two at once)" "$b")"
}
sweep_wait() {  # -> ", faster thread waits N % of a sweep" for the last multi-thread silodem run
  sed -n 's/.* spread_over_longest=\([0-9.]*\).*/\1/p' "$work/s.out" |
    awk '{printf ", faster thread waits %.1f %% of a sweep", 100 * $1}'
}

echo "machine: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc --all) cores; date: $(date -u +%Y-%m-%dT%H:%MZ)"
# The 2-thread step slows when the cores are far apart (the VM's vCPUs move on the host):
# their round trip, before and after the runs and before each repeat (the state can change
# between two repeats, and a repeat's ratios belong to the state it ran in).
core_latency() {
  local probe="$build/bench/silodem_core_latency_bench"
  [ "$(nproc)" -ge 2 ] && [ -x "$probe" ] && echo "core round trip $1: $("$probe" | sed -n 's/^core_round_trip_ns=\([0-9]*\).*/\1/p') ns"
  return 0
}
core_latency before
echo "scene: $data ($particles particles), $steps steps, dt 2.5e-5"
# silodem takes the huge-page heap unless the environment turns it off (huge_page_heap.hpp),
# and its step's arrays come from its own huge-page arena (array_arena.hpp).
silodem_heap="glibc's huge pages (glibc.malloc.hugetlb=1), the step's arrays in its huge-page arena"
case "${SILODEM_HUGE_PAGES:-}:${GLIBC_TUNABLES:-}" in
  0:*) silodem_heap="plain (SILODEM_HUGE_PAGES=0 in this environment)" ;;
  *glibc.malloc.hugetlb=0*) silodem_heap="plain heap (GLIBC_TUNABLES), the step's arrays in its huge-page arena" ;;
esac
echo "heap: silodem $silodem_heap; LAMMPS $([ "$lammps_heap" = huge ] && echo "glibc's huge pages" || echo "as shipped (plain)")"
declare -A best ratios
keep_best() {  # key value
  if [ -z "${best[$1]:-}" ] || awk -v a="$2" -v b="${best[$1]}" 'BEGIN{exit !(a<b)}'; then best[$1]=$2; fi
}
# The machine's speed drifts within minutes, so the ratio of the two runs of one pair (taken
# back to back) is steadier than the ratio of two bests: their median is printed too.
keep_ratio() {  # key numerator denominator
  ratios[$1]="${ratios[$1]:-} $(awk -v a="$2" -v b="$3" 'BEGIN{print a/b}')"
}
median() {  # values... -> median
  printf '%s\n' "$@" | sort -g | awk '{v[NR]=$1} END{printf "%.2f", NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2}'
}
measured() {  # what value -> the value, or an error naming the run that printed no time
  [ -n "$2" ] || { echo "$1 printed no time (run it alone to see why)" >&2; exit 1; }
  echo "$2"
}
run_pair() {  # tag label ranks-and-threads [pin prefix...]: one LAMMPS and one silodem run
  local tag=$1 label=$2 n=$3
  shift 3
  l=$(measured "lammps np=$n$label" "$(lammps_ns "$n" "$@")")
  s=$(measured "silodem threads=$n$label" "$(silodem_ns "$n" "$@")")
  echo "repeat $r:$label lammps np=$n ${l} ns/particle-step | silodem threads=$n ${s} ns/particle-step$(sweep_wait)"
  keep_best "l$tag" "$l"
  keep_best "s$tag" "$s"
}
for r in $(seq 1 "$repeats"); do
  [ "$r" -gt 1 ] && core_latency "before repeat $r"
  for t in $threads; do
    run_pair "$t" "" "$t"
    [ "$t" -eq 1 ] && l1_now=$l && s1_now=$s
    keep_ratio "np1/s$t" "$l1_now" "$s"
    keep_ratio "s1/s$t" "$s1_now" "$s"
  done
  team=$(printf '%s\n' $threads | tail -1)
  if [ "$interleaved" -eq 1 ] && [ "$team" -gt 1 ]; then
    "$build/bench/silodem_param_ab" --a "threads=1,data=$data" --b "threads=$team,data=$data" \
      --rounds $(((steps + 999) / 1000)) --chunk 1000 >"$work/a.out"
    # The rounds' time ratios B/A, inverted: speed-ups, the quartiles swapped.
    read -r med q1 q3 <<<"$(sed -n 's/^B\/A median \([0-9.]*\) (quartiles \([0-9.]*\) \([0-9.]*\)).*/\1 \2 \3/p' "$work/a.out")"
    up=$(measured "silodem_param_ab threads=1 against threads=$team" "$(awk -v m="${med:-}" 'BEGIN{if (m > 0) printf "%.3f", 1 / m}')")
    echo "repeat $r: interleaved in one process, threads=1/threads=$team $up (quartiles $(awk -v a="$q3" -v b="$q1" 'BEGIN{printf "%.3f-%.3f", 1 / a, 1 / b}'))"
    ratios[interleaved]="${ratios[interleaved]:-} $up"
  fi
  if [ "$ceiling" -eq 1 ]; then
    pair=$(silodem_two_at_once)
    read -r c0 c1 <<<"$pair"
    after=$(measured "silodem threads=1 after the two at once" "$(silodem_ns 1)")
    # Together they do 1/c0 + 1/c1 particle-steps per ns: that over one alone's.
    both=$(awk -v a="$c0" -v b="$c1" -v s="$s1_now" -v t="$after" 'BEGIN{printf "%.2f", 0.5 * (s + t) * (1 / a + 1 / b)}')
    echo "repeat $r: two 1-thread silodem at once, CPU 0 ${c0} and CPU 1 ${c1} ns/particle-step (one alone: ${s1_now} before, ${after} after): together ${both}x one alone"
    ratios[ceiling]="${ratios[ceiling]:-} $both"
  fi
  for c in $cpus; do
    run_pair "1@$c" " on CPU $c:" 1 taskset -c "$c"
    keep_ratio "np1/s1@$c" "$l" "$s"
  done
done
core_latency after
echo "best of $repeats (ns per particle-step), and the median over the repeats of each pair's ratio:"
for t in $threads; do
  printf "  threads/ranks=%s  lammps %s  silodem %s  lammps(np=1)/silodem = %.2fx  lammps(np=%s)/silodem = %.2fx\n" \
    "$t" "${best[l$t]}" "${best[s$t]}" \
    "$(awk -v a="${best[l1]}" -v b="${best[s$t]}" 'BEGIN{print a/b}')" "$t" \
    "$(awk -v a="${best[l$t]}" -v b="${best[s$t]}" 'BEGIN{print a/b}')"
  # shellcheck disable=SC2086  # the list is split on purpose
  echo "    median of the repeats' lammps(np=1)/silodem(threads=$t): $(median ${ratios[np1/s$t]})x;" \
    "silodem threads=1/threads=$t: $(median ${ratios[s1/s$t]})x"
done
if [ "$interleaved" -eq 1 ] && [ -n "${ratios[interleaved]:-}" ]; then
  # shellcheck disable=SC2086
  echo "  median of the repeats' interleaved threads=1/threads=$team: $(median ${ratios[interleaved]})x"
fi
if [ "$ceiling" -eq 1 ]; then
  # shellcheck disable=SC2086
  echo "  median of the repeats' two 1-thread processes at once over one alone (the machine's ceiling for threads=1/threads=2): $(median ${ratios[ceiling]})x"
fi
for c in $cpus; do
  printf "  pinned to CPU %s:  lammps np=1 %s  silodem 1 thread %s  lammps(np=1)/silodem = %.2fx\n" \
    "$c" "${best[l1@$c]}" "${best[s1@$c]}" "$(awk -v a="${best[l1@$c]}" -v b="${best[s1@$c]}" 'BEGIN{print a/b}')"
  # shellcheck disable=SC2086
  echo "    median of the repeats' ratio on CPU $c: $(median ${ratios[np1/s1@$c]})x"
done
