#!/usr/bin/env bash
# Floor model study: the paper's frozen-particle floor against the analytic floor (flat plane
# with orifice edges) on the same config - cost per step and flow rate through each orifice.
#   tools/floor_model_study.sh [CONFIG] [--seeds "1 2 3"] [extra --set overrides...]
# Prints one line per model and seed from each run's log and summary.json; with more than one
# seed, also each model's mean +- standard error over the seeds and the difference in sigma.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
config="$root/configs/demo.toml"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then config="$1"; shift; fi
seeds=""
if [ $# -gt 1 ] && [ "$1" = "--seeds" ]; then seeds="$2"; shift 2; fi
bin="$root/build/silodem"
[ -x "$bin" ] || { echo "build $bin first (tools/build.sh)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "floor model study of $config ($(date -u +%Y-%m-%dT%H:%MZ), $(nproc --all) cores, threads ${OMP_NUM_THREADS:-default}, seeds ${seeds:-from the config})"
for seed in ${seeds:-config}; do
  seed_set=()
  [ "$seed" = config ] || seed_set=(--set "run.seed=$seed")
  for model in particles analytic; do
    dir="$out/${seed}_$model"
    "$bin" run "$config" --out "$dir" --set "floor.model=\"$model\"" --set output.dump_every=0 \
      "${seed_set[@]}" "$@" > "$out/${seed}_$model.log" 2>&1 ||
      { echo "run failed ($model, seed $seed):" >&2; tail -5 "$out/${seed}_$model.log" >&2; exit 1; }
  done
done
/usr/bin/python3 - "$out" <<'PY'
import json, math, pathlib, re, sys
out = pathlib.Path(sys.argv[1])
runs = {}  # model -> list of per-seed values
def order(p):  # seed as run, then the particle floor first
    seed, model = p.name.rsplit("_", 1)
    return (int(seed) if seed.isdigit() else -1, model != "particles")
for d in sorted((p for p in out.iterdir() if p.is_dir()), key=order):
    seed, model = d.name.rsplit("_", 1)
    s = json.load(open(d / "summary.json"))
    done = next(l for l in open(d / "log.txt") if l.startswith("done: "))
    wall = float(re.search(r"([0-9.]+) s wall", done).group(1))
    j = s["jamming"]["small"]
    rates = ", ".join(f"{k} {v['flow_rate']:.3f}/tau ({v['exits']} exits)" for k, v in s["exits"].items())
    print(f"{model:>9} seed {seed}: {rates}; small n_u {j['n_u']}, <t_j> {j['mean_t_j']:.3g}, "
          f"<t_f> {j['mean_t_f']:.3g}; {done[6:].strip()}")
    v = {f"{k} flow rate (/tau)": e["flow_rate"] for k, e in s["exits"].items()}
    v.update({"small n_u": j["n_u"], "small <t_j> (tau)": j["mean_t_j"],
              "small <t_f> (tau)": j["mean_t_f"], "wall time (s)": wall})
    runs.setdefault(model, []).append(v)
if min(len(r) for r in runs.values()) < 2:
    sys.exit(0)
def stats(vals):
    n = len(vals); m = sum(vals) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in vals) / (n - 1))
    return m, sd / math.sqrt(n)
print(f"over {len(runs['particles'])} seeds (mean +- standard error of the seed-to-seed spread):")
for key in runs["particles"][0]:
    (mp, ep), (ma, ea) = (stats([r[key] for r in runs[m]]) for m in ("particles", "analytic"))
    diff, err = ma - mp, math.hypot(ep, ea)
    sigma = f"{diff / err:+.1f} sigma" if err > 0 else "no spread between seeds"
    rel = f"{100 * diff / mp:+.1f} %" if mp else ""
    print(f"  {key:<26} particles {mp:8.3f} +- {ep:.3f}   analytic {ma:8.3f} +- {ea:.3f}   "
          f"analytic - particles {rel} ({sigma})")
PY
