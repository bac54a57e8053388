#!/usr/bin/python3
"""Compares two LAMMPS text dumps (columns id x y vx vy omegaz) frame by frame.

Usage: tools/compare_dumps.py REFERENCE.dump RUN.dump [--pos-tol 1e-10] [--vel-tol 1e-7]
Prints the largest |dx|, |dv|, |dw| of every step present in both files (grains matched by
id) and exits 1 if a tolerance is exceeded or a step of RUN is missing from REFERENCE.
"""
import argparse
import sys


def read_frames(path):
    """{step: {id: (x, y, vx, vy, omegaz)}}"""
    frames = {}
    with open(path) as f:
        lines = iter(f)
        for line in lines:
            if line.startswith("ITEM: TIMESTEP"):
                step = int(next(lines))
            elif line.startswith("ITEM: NUMBER OF ATOMS"):
                n = int(next(lines))
            elif line.startswith("ITEM: ATOMS"):
                cols = line.split()[2:]
                want = ["id", "x", "y", "vx", "vy", "omegaz"]
                if cols[:6] != want:
                    sys.exit(f"{path}: dump columns {cols} are not {want}")
                atoms = {}
                for _ in range(n):
                    v = next(lines).split()
                    atoms[int(v[0])] = tuple(float(t) for t in v[1:6])
                frames[step] = atoms
    return frames


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("reference")
    ap.add_argument("run")
    ap.add_argument("--pos-tol", type=float, default=1e-10)
    ap.add_argument("--vel-tol", type=float, default=1e-7)
    a = ap.parse_args()
    ref, run = read_frames(a.reference), read_frames(a.run)
    ok = True
    for step in sorted(run):
        if step not in ref:
            print(f"step {step}: not in {a.reference}")
            ok = False
            continue
        r, s = ref[step], run[step]
        if set(r) != set(s):
            print(f"step {step}: different ids ({len(r)} vs {len(s)} grains)")
            ok = False
            continue
        dx = max(max(abs(s[i][0] - r[i][0]), abs(s[i][1] - r[i][1])) for i in r)
        dv = max(max(abs(s[i][2] - r[i][2]), abs(s[i][3] - r[i][3])) for i in r)
        dw = max(abs(s[i][4] - r[i][4]) for i in r)
        good = dx <= a.pos_tol and dv <= a.vel_tol and dw <= a.vel_tol
        ok = ok and good
        print(f"step {step}: {len(r)} grains  max |dx| {dx:.3e}  |dv| {dv:.3e}  |dw| {dw:.3e}"
              f"  {'ok' if good else 'EXCEEDS TOLERANCE'}")
    sys.exit(0 if ok and run else 1)


if __name__ == "__main__":
    main()
