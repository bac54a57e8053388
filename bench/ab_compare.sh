#!/usr/bin/env bash
# Compares two builds of silodem_reference_bench, or one build with and without an
# environment switch, in alternating back-to-back runs (the machine's speed drifts by a third
# within minutes, so only paired figures mean anything).
#
# usage: bench/ab_compare.sh A_BINARY B_BINARY [--threads T] [--pairs N] [--steps S] [--metric M] [--env-a VAR=VALUE] [--env-b VAR=VALUE] [-- BENCH_ARGS...]
# Prints each pair's ns per particle-step (A/B), the median of the paired ratios A/B, each
# binary's best run and the ratio of the bests. Which binary runs first alternates by pair.
# --metric best_chunk: each run's fastest chunk of 100 steps instead of its whole loop.
# --env-a / --env-b (repeatable): an environment variable for A's or B's runs only. Two
# builds differ by their code's layout too (about 2 % on 2 threads here, bench/RESULTS.md
# 2026-12-22): a change of a few per cent is best measured in one binary, switched by a
# variable, with the same path given as A and B.
set -euo pipefail

usage() {
  sed -n '5,8p' "$0" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

[ $# -ge 2 ] || usage
a=$1 b=$2
shift 2
threads=1 pairs=10 steps=2000 metric=ns_per_particle_step
extra=() env_a=() env_b=()
while [ $# -gt 0 ]; do
  case $1 in
    --threads) threads=${2:?--threads needs a value}; shift 2 ;;
    --pairs) pairs=${2:?--pairs needs a value}; shift 2 ;;
    --steps) steps=${2:?--steps needs a value}; shift 2 ;;
    --metric)
      case ${2:-} in
        whole) metric=ns_per_particle_step ;;
        best_chunk) metric=best_chunk_ns_per_particle_step ;;
        *) echo "ab_compare.sh: --metric '${2:-}' (allowed: whole, best_chunk)" >&2; exit 2 ;;
      esac
      shift 2 ;;
    --env-a|--env-b)
      [[ ${2:-} =~ ^[A-Za-z_][A-Za-z0-9_]*=.*$ ]] ||
        { echo "ab_compare.sh: $1 '${2:-}' (allowed: VAR=VALUE)" >&2; exit 2; }
      if [ "$1" = --env-a ]; then env_a+=("$2"); else env_b+=("$2"); fi
      shift 2 ;;
    --) shift; extra=("$@"); break ;;
    *) echo "ab_compare.sh: unknown option '$1' (allowed: --threads, --pairs, --steps, --metric, --env-a, --env-b, --)" >&2; exit 2 ;;
  esac
done
for bin in "$a" "$b"; do
  [ -x "$bin" ] || { echo "ab_compare.sh: '$bin' is not an executable benchmark" >&2; exit 2; }
done
for v in "$threads" "$pairs" "$steps"; do
  [[ $v =~ ^[1-9][0-9]*$ ]] || { echo "ab_compare.sh: '$v' is not a positive integer" >&2; exit 2; }
done

# ns per particle-step of one run of binary $1, with the environment variables after it.
measure() {
  local bin=$1 out
  shift
  out=$(env "$@" OMP_NUM_THREADS="$threads" "$bin" --steps "$steps" "${extra[@]}")
  local v
  v=$(printf '%s\n' "$out" | tr ' ' '\n' | sed -n "s/^$metric=//p")
  [ -n "$v" ] || { echo "ab_compare.sh: '$bin' printed no $metric" >&2; exit 1; }
  echo "$v"
}

echo "A: $a ${env_a[*]}"
echo "B: $b ${env_b[*]}"
echo "threads $threads, $steps steps, $pairs pairs, $metric, $(date -u +%Y-%m-%dT%H:%MZ)"
for p in $(seq "$pairs"); do
  if [ $((p % 2)) = 1 ]; then
    ta=$(measure "$a" "${env_a[@]}"); tb=$(measure "$b" "${env_b[@]}")
  else
    tb=$(measure "$b" "${env_b[@]}"); ta=$(measure "$a" "${env_a[@]}")
  fi
  echo "$ta $tb"
done | awk '
  { r[NR] = $1 / $2; if (NR == 1 || $1 < ma) ma = $1; if (NR == 1 || $2 < mb) mb = $2;
    printf "pair %d: A %.2f  B %.2f ns per particle-step\n", NR, $1, $2 }
  END {
    n = NR
    for (i = 1; i <= n; i++) for (j = i + 1; j <= n; j++) if (r[j] < r[i]) { t = r[i]; r[i] = r[j]; r[j] = t }
    med = (n % 2) ? r[(n + 1) / 2] : 0.5 * (r[n / 2] + r[n / 2 + 1])
    printf "median of the paired ratios A/B: %.3f\nbest: A %.2f  B %.2f  (A/B %.3f)\n", med, ma, mb, ma / mb
  }'
