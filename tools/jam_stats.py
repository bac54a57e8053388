#!/usr/bin/python3
"""Jam statistics of a run directory recomputed from exits.csv for several quiet times.

The online detector (src/jam_detector.cpp) uses one t_quiet; this replays the same state
machine offline (flowing -> jammed when no exit for t_quiet, backdated to the last exit;
jammed -> flowing at the next exit; the first flow starts at the run start) so the choice of
t_quiet can be judged:

    tools/jam_stats.py RUN_DIR [--orifice small] [--t-quiet 0.25 0.5 1 2 4]
"""
import argparse
import csv
import json
import os
import sys


def exit_times(path, orifice):
    with open(path, newline="") as f:
        return [float(r["time"]) for r in csv.DictReader(f) if r["orifice"] == orifice]


def jam_statistics(times, t_quiet, t_start, t_end):
    """n_u, jam durations, flow durations and the open state for one quiet time."""
    jams, flows = [], []
    jammed, start, last = False, t_start, t_start
    for t in times + [None]:
        now = t_end if t is None else t
        if not jammed and now - last >= t_quiet:  # the quiet time ran out before this exit
            flows.append(last - start)
            jammed, start = True, last
        if t is None:
            break
        if jammed:
            jams.append(t - start)
            jammed, start = False, t
        last = t
    return {"t_quiet": t_quiet, "n_u": len(jams), "jams": len(flows),
            "mean_t_j": sum(jams) / len(jams) if jams else 0.0,
            "mean_t_f": sum(flows) / len(flows) if flows else 0.0,
            "last_state": "jammed" if jammed else "flowing", "censored": t_end - start}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--orifice", default="small")
    ap.add_argument("--t-quiet", type=float, nargs="+", default=[0.25, 0.5, 1.0, 2.0, 4.0])
    a = ap.parse_args()
    exits = os.path.join(a.run_dir, "exits.csv")
    if not os.path.exists(exits):
        sys.exit(f"error: {exits}: no such file (is {a.run_dir} a silodem run directory?)")
    with open(os.path.join(a.run_dir, "summary.json")) as f:
        t_end = json.load(f)["time"]
    times = exit_times(exits, a.orifice)
    gaps = [b - x for x, b in zip(times, times[1:])]
    rate = len(times) / t_end if t_end > 0 else 0.0
    print(f"{a.run_dir}: {len(times)} exits of the {a.orifice} orifice in {t_end:g} tau "
          f"({rate:.3g} per tau; median gap {sorted(gaps)[len(gaps) // 2] if gaps else 0:.3g} tau)")
    print(f"{'t_quiet':>8} {'n_u':>6} {'jams':>6} {'<t_j>':>10} {'<t_f>':>10}  last state")
    for q in a.t_quiet:
        s = jam_statistics(times, q, 0.0, t_end)
        print(f"{q:8.3g} {s['n_u']:6d} {s['jams']:6d} {s['mean_t_j']:10.4g} {s['mean_t_f']:10.4g}"
              f"  {s['last_state']} ({s['censored']:.3g} tau)")


if __name__ == "__main__":
    main()
