#!/usr/bin/python3
"""Statistics of a fused-sweep log (silodem_reference_bench --sweep-log F.csv, 2+ threads).

Per sweep direction and overall: each thread's mean sweep time and share, the mean of
t1 - t0 (thread 1's sweep minus thread 0's), its median and 90th percentile of |t1 - t0|, and
the lag-1 autocorrelation of t1 - t0 (whether one step's imbalance predicts the next).
Where the log names the block at which the runs meet (first_block_1), also per direction
and parity of that block (the sweep pairs an odd and an even seam block in different
orders, block_sweep.hpp). Last, the longer sweep's mean per step, as the threads meet now
(every step) and as it would be if they met only every w steps (the larger of the threads'
sums over w steps, per step; the sweeps' times as logged): what steps that waited for each
other less often could gain, at most; and how much of the imbalance the steps above 10 and
50 us of it hold, how often the block where the runs meet moved, and the longer sweep of the
steps after a move against the others (a move hands a block's lines to the other core).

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
    print(f"{'sweeps':>9} {'n':>6} {'t0 us':>8} {'t1 us':>8} {'share0':>7} {'mean t1-t0':>11} "
          f"{'med |d|':>8} {'p90 |d|':>8} {'lag-1':>6}")
    groups = [("up", d["direction"] == "up"), ("down", d["direction"] == "down")]
    if "first_block_1" in d.dtype.names:
        odd = d["first_block_1"] % 2 == 1
        for direction in ("up", "down"):
            for parity, sel in (("even", ~odd), ("odd", odd)):
                groups.append((f"{direction}/{parity}", (d["direction"] == direction) & sel))
    groups.append(("all", np.ones(d.size, bool)))
    for name, sel in groups:
        if not sel.any():
            continue
        t0, t1 = d["sweep_us_0"][sel], d["sweep_us_1"][sel]
        diff = t1 - t0
        print(f"{name:>9} {sel.sum():>6} {t0.mean():>8.2f} {t1.mean():>8.2f} "
              f"{d['share_0'][sel].mean():>7.3f} {diff.mean():>11.2f} "
              f"{np.median(np.abs(diff)):>8.2f} {np.percentile(np.abs(diff), 90):>8.2f} "
              f"{lag1(diff):>6.2f}")
    t0, t1 = d["sweep_us_0"], d["sweep_us_1"]
    longer = np.maximum(t0, t1)
    if "first_block_1" in d.dtype.names and d.size > 1:
        fb = d["first_block_1"]
        moved = np.concatenate(([False], fb[1:] != fb[:-1]))
        print(f"runs' meeting block moved {1000 * np.count_nonzero(moved) / d.size:.1f}"
              " times per 1000 steps")
        # A move hands a block's lines to the other core: what the step after one costs.
        if moved.any() and (~moved).any():
            print(f"longer sweep of a step after the meeting block moved {longer[moved].mean():.2f} us "
                  f"(median {np.median(longer[moved]):.2f}), after it stayed "
                  f"{longer[~moved].mean():.2f} (median {np.median(longer[~moved]):.2f})")
    longest = max(t0.mean(), t1.mean())
    parts = [f"every step {longer.mean():.2f} us"]
    for w in (2, 4, 16):
        n = t0.size // w * w
        if n == 0:
            continue
        s0, s1 = t0[:n].reshape(-1, w).sum(1), t1[:n].reshape(-1, w).sum(1)
        parts.append(f"every {w} {np.maximum(s0, s1).mean() / w:.2f}")
    parts.append(f"never (the slower thread's mean) {longest:.2f}")
    print("longer sweep per step, meeting " + ", ".join(parts))
    wait = np.abs(t1 - t0)
    if wait.sum() > 0:
        print("steps with |t1 - t0| above 10 / 50 us: "
              f"{100 * (wait > 10).mean():.1f} / {100 * (wait > 50).mean():.1f} % of them, "
              f"{100 * wait[wait > 10].sum() / wait.sum():.1f} / "
              f"{100 * wait[wait > 50].sum() / wait.sum():.1f} % of the total |t1 - t0|")


if __name__ == "__main__":
    main()
