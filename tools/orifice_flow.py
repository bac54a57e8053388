#!/usr/bin/python3
"""Outflow of each orifice over simulated time, from a run's log.txt progress lines.

Usage: tools/orifice_flow.py RUN_DIR/log.txt [--stall 2.0]
Prints t, cumulative exits per orifice, and every interval of at least --stall tau in which
the small orifice let no grain out (a jam), with whether it restarted afterwards.
"""
import argparse
import re

LINE = re.compile(r"progress: step (\d+)/\d+\s+t ([0-9.]+) tau.*out: (.*)$")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("log")
    ap.add_argument("--stall", type=float, default=2.0, help="tau without exits that count as a jam")
    a = ap.parse_args()
    rows = []
    with open(a.log) as f:
        for line in f:
            m = LINE.search(line)
            if m:
                counts = dict((k, int(v)) for k, v in
                              (item.split() for item in m.group(3).split(", ")))
                rows.append((float(m.group(2)), counts))
    if not rows:
        raise SystemExit(f"{a.log}: no progress lines")
    names = list(rows[0][1])
    print("t/tau  " + "  ".join(f"{n:>6}" for n in names))
    for t, c in rows:
        print(f"{t:6.2f} " + "  ".join(f"{c[n]:6d}" for n in names))
    # Stalls of the small orifice: from the last sample with a new exit to the next one.
    small = names[0]
    last_t, last_n, jams = rows[0][0], rows[0][1][small], 0
    for t, c in rows[1:]:
        if c[small] != last_n:
            if t - last_t >= a.stall:
                jams += 1
                print(f"{small} orifice jammed about {last_t:.2f} .. {t:.2f} tau, then flowed again")
            last_t, last_n = t, c[small]
    end = rows[-1][0]
    if end - last_t >= a.stall:
        print(f"{small} orifice jammed from about {last_t:.2f} tau to the end ({end:.2f} tau)")
    print(f"{jams} jam(s) of the {small} orifice that unjammed")


if __name__ == "__main__":
    main()
