#!/usr/bin/python3
"""Statistics of a fused-sweep log (silodem_reference_bench --sweep-log F.csv, 2+ threads).

Per sweep direction and overall: each thread's mean sweep time and share, the mean of
t1 - t0 (thread 1's sweep minus thread 0's), its median and 90th percentile of |t1 - t0|, and
the lag-1 autocorrelation of t1 - t0 (whether one step's imbalance predicts the next):

    tools/sweep_log_stats.py F.csv
"""
import argparse
import sys

import numpy as np


def lag1(d):
    d = d - d.mean()
    den = float(np.dot(d, d))
    return float(np.dot(d[:-1], d[1:]) / den) if den > 0 and len(d) > 1 else 0.0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log", help="CSV written by --sweep-log")
    a = ap.parse_args()
    try:
        d = np.genfromtxt(a.log, delimiter=",", names=True, dtype=None, encoding=None)
    except (OSError, ValueError) as e:
        sys.exit(f"{a.log}: cannot read the sweep log ({e})")
    if d.size == 0 or "sweep_us_1" not in (d.dtype.names or ()):
        sys.exit(f"{a.log}: no rows with two threads (columns sweep_us_0, sweep_us_1 expected)")
    d = np.atleast_1d(d)
    print(f"{'sweeps':>8} {'n':>6} {'t0 us':>8} {'t1 us':>8} {'share0':>7} {'mean t1-t0':>11} "
          f"{'med |d|':>8} {'p90 |d|':>8} {'lag-1':>6}")
    for name, sel in (("up", d["direction"] == "up"), ("down", d["direction"] == "down"),
                      ("all", np.ones(d.size, bool))):
        if not sel.any():
            continue
        t0, t1 = d["sweep_us_0"][sel], d["sweep_us_1"][sel]
        diff = t1 - t0
        print(f"{name:>8} {sel.sum():>6} {t0.mean():>8.2f} {t1.mean():>8.2f} "
              f"{d['share_0'][sel].mean():>7.3f} {diff.mean():>11.2f} "
              f"{np.median(np.abs(diff)):>8.2f} {np.percentile(np.abs(diff), 90):>8.2f} "
              f"{lag1(diff):>6.2f}")


if __name__ == "__main__":
    main()
