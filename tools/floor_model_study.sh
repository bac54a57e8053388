#!/usr/bin/env bash
# Floor model study: the paper's frozen-particle floor against the analytic floor (flat plane
# with orifice edges) on the same config - cost per step and flow rate through each orifice.
#   tools/floor_model_study.sh [CONFIG] [extra --set overrides...]
# Prints one line per model from each run's log and summary.json.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
config="${1:-$root/configs/demo.toml}"
shift || true
bin="$root/build/silodem"
out=$(mktemp -d)
echo "floor model study of $config ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc --all) cores, threads ${OMP_NUM_THREADS:-default})"
for model in particles analytic; do
  "$bin" run "$config" --out "$out/$model" --set "floor.model=\"$model\"" --set output.dump_every=0 "$@" > "$out/$model.log" 2>&1
  perf=$(grep -E "^done: " "$out/$model/log.txt" | sed 's/^done: //')
  /usr/bin/python3 - "$out/$model/summary.json" "$model" "$perf" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
rates = ", ".join(f"{k} {v['flow_rate']:.3f}/tau ({v['exits']} exits)" for k, v in s["exits"].items())
j = s["jamming"]["small"]
print(f"{sys.argv[2]:>9}: {rates}; small n_u {j['n_u']}, <t_j> {j['mean_t_j']:.3g}, <t_f> {j['mean_t_f']:.3g}; {sys.argv[3]}")
PY
done
rm -rf "$out"
