#!/usr/bin/env python3
"""What the time step costs and changes in the brittle cylinder (examples/brittle-cylinder).

Runs the case deck once per setting of its largest step (dtmax) and of fix pdem/adapt's contact
resolution (csteps, steps per contact half period), each on the same cylinder, speed and end time,
and prints a table: wall time, steps, and the measures compare.py reports at the end time (cone
or not, cone angle, ring radius, cone depth, damaged volume above 0.5, the share of damage within
R of the impact, the peak contact force) plus the sphere's velocity at the end, each next to the
finest setting's (the reference: the first setting listed). Runs already in --workdir are reused.

The spread that a change of the step may bring is judged against a change that should not matter
at all: --ranks-spread also runs the reference on 1 rank, whose round-off differs from 2 ranks'
(the bonds are summed in another order), and prints that spread as its own row.

usage: tools/timestep_study.py --workdir DIR [--settings 5e-9:100,1e-8:50,2e-8:10,5e-8:10]
                               [--diam 0.04] [--thick 0.02] [--speed 160] [--tmax 10e-6]
                               [--time 9e-6] [--ranks 2] [--ranks-spread]
"""
import argparse
import math
import re
import subprocess
import sys
from pathlib import Path

from pdem import runner
from pdem.logs import Log

DECK = runner.ROOT / "examples" / "brittle-cylinder" / "in.brittle_cylinder"
COMPARE = runner.ROOT / "examples" / "brittle-cylinder" / "compare.py"

MEASURES = [  # (label, the compare.py row it is read from: its "ours" column)
    ("angle (deg)", "cone angle to the surface"),
    ("ring (mm)", "ring radius at the surface"),
    ("depth (mm)", "cone depth below the surface"),
    ("damaged (mm^3)", "damaged volume, damage > 0.5"),
    ("share in R", "share of damage within R of impact"),
    ("peak F (kN)", "peak contact force until then"),
]


def run_setting(workdir, name, dtmax, csteps, args, ranks):
    out = workdir / name
    log = out / "log.lammps"
    if log.exists() and "Total wall time" in log.read_text():
        return out
    out.mkdir(parents=True, exist_ok=True)
    variables = {"speed": args.speed, "diam": args.diam, "thick": args.thick, "tmax": args.tmax, "tsnap": "1e-6",
                 "dmin": 0, "dtmax": dtmax, "csteps": csteps, "outdir": out}
    try:
        res = runner.run(DECK, ranks, variables, log=log, screen="none", cwd=out)
    except runner.RunError as err:
        sys.exit(f"timestep_study: run {name}: {err}")
    (out / "wall.txt").write_text(f"{res.wall_s:.1f}\n")
    return out


def measures(out, at_time):
    res = subprocess.run([sys.executable, str(COMPARE), str(out), "--time", str(at_time)],
                         capture_output=True, text=True)
    text = res.stdout
    row = {"cone": "no"}
    for line in text.splitlines():
        cols = re.split(r"\s{2,}", line.strip())
        if len(cols) < 3:
            continue
        if cols[0].startswith("cone crack forms"):
            row["cone"] = cols[2]
        for label, prefix in MEASURES:
            if cols[0].startswith(prefix):
                try:
                    row[label] = float(cols[2].replace(",", ""))
                except ValueError:
                    row[label] = float("nan")
    for label, _ in MEASURES:
        row.setdefault(label, float("nan"))
    log = Log.read(out / "log.lammps")
    last = log.rows("Step", "vz")[-1:]
    row["steps"] = int(last[0][0]) if last else 0
    row["vz end (m/s)"] = last[0][1] if last else math.nan
    row["loop (s)"] = sum(loop.seconds for loop in log.loops())
    wall = out / "wall.txt"
    row["wall (s)"] = float(wall.read_text()) if wall.exists() else float("nan")
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--settings", default="5e-9:100,1e-8:50,2e-8:50,2e-8:10,5e-8:10,5e-8:5",
                    help="dtmax:csteps pairs, the reference first")
    ap.add_argument("--diam", type=float, default=0.04)
    ap.add_argument("--thick", type=float, default=0.02)
    ap.add_argument("--speed", type=float, default=160)
    ap.add_argument("--tmax", type=float, default=10e-6)
    ap.add_argument("--time", type=float, default=9e-6, help="time of the measures (compare.py --time)")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--ranks-spread", action="store_true", help="also run the reference on 1 rank")
    args = ap.parse_args()
    workdir = Path(args.workdir).resolve()
    settings = [tuple(s.split(":")) for s in args.settings.split(",")]
    rows = []
    for dtmax, csteps in settings:
        name = f"dtmax{dtmax}_c{csteps}_np{args.ranks}"
        rows.append((f"dtmax {dtmax}, contact {csteps}, {args.ranks} ranks",
                     measures(run_setting(workdir, name, dtmax, csteps, args, args.ranks), args.time)))
    if args.ranks_spread:
        dtmax, csteps = settings[0]
        name = f"dtmax{dtmax}_c{csteps}_np1"
        rows.append((f"dtmax {dtmax}, contact {csteps}, 1 rank",
                     measures(run_setting(workdir, name, dtmax, csteps, args, 1), args.time)))
    keys = ["cone"] + [m[0] for m in MEASURES] + ["vz end (m/s)", "steps", "loop (s)", "wall (s)"]
    ref = rows[0][1]
    print(f"brittle cylinder {args.diam * 1e3:g} x {args.thick * 1e3:g} mm, {args.speed:g} m/s, measured at "
          f"{args.time * 1e6:g} us; differences against the first row")
    print("| setting | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for label, row in rows:
        cells = []
        for k in keys:
            v = row[k]
            if isinstance(v, str) or k in ("steps", "loop (s)", "wall (s)") or row is ref:
                cells.append(f"{v:.4g}" if isinstance(v, float) else str(v))
            else:
                d = 100 * (v - ref[k]) / abs(ref[k]) if ref[k] else float("nan")
                cells.append(f"{v:.4g} ({d:+.1f}%)")
        print(f"| {label} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
