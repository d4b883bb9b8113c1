#!/usr/bin/env python3
"""Scene profiler: run any PDEM deck for a window of steps and print where each step's time goes.

The deck is copied into the output folder with its first run command (of more than 0 steps)
replaced by `run WARMUP` (if --warmup > 0), `run STEPS` and `quit`, and run through tools/pdem-lmp
with PDEM_PROFILE=1, which turns on the plugin's section timers (doc/performance.md,
section 7). Printed, in milliseconds per step of the window run:

- LAMMPS's own sections (Pair, Neigh, Comm, Output, Modify, Other), average and slowest rank;
- the plugin's sections: pdem/pmb's lattice-row loop, its list loop, re-listing after atoms
  migrated or were sorted, ghost refresh after a re-neighbouring; the contact loop and its
  candidate list; fix pdem/adapt; compute pdem/damage/atom; fix pdem/damage's HDF5 output;
- the imbalance (slowest rank / average) of each, and the neighbor list builds in the window.

A window in the middle of a run starts from a restart file: pass the deck's own variables for it,
e.g. for examples/brittle-cylinder `--var from b --var outdir DIR` (the folder holding the
restart files; snapshots are appended there).

usage: tools/pdem_profile.py DECK [--np N] [--steps N] [--warmup N] [--var NAME VALUE]...
                             [--outdir DIR] [--keep-log FILE]
"""
import argparse
import re
import shutil
import sys
import tempfile
from pathlib import Path

from pdem import runner
from pdem.logs import Log, sections

RUN_LINE = re.compile(r"^(\s*)run\s+(\S+)(.*)$")


def windowed_deck(text, warmup, steps):
    """The deck with its first run of more than 0 steps replaced by the window runs and quit."""
    out, done = [], False
    for line in text.splitlines():
        m = RUN_LINE.match(line)
        if not done and m and m.group(2) not in ("0",):
            if warmup > 0:
                out.append(f"{m.group(1)}run {warmup}")
            out.append(f"{m.group(1)}run {steps}")
            out.append(f"{m.group(1)}quit 0")
            done = True
        else:
            out.append(line)
    if not done:
        sys.exit("pdem_profile: the deck has no run command of more than 0 steps")
    return "\n".join(out) + "\n"


def last_run_block(log):
    """(text, Loop) of the last run that took steps: the text from its 'Loop time' line to the
    end, with the plugin's table before it."""
    spans = Log(log).loop_spans()
    with_steps = [k for k, (loop, _, _) in enumerate(spans) if loop.steps > 0]
    if not with_steps:
        sys.exit("pdem_profile: the log has no run that took steps")
    k = with_steps[-1]
    loop, start, _ = spans[k]
    # The plugin's table is printed just before the Loop time line of its run.
    head = log.rfind("PDEM profile", 0, start)
    prev = spans[k - 1][1] if k > 0 else 0
    return log[head if head > prev else start:], loop


def parse_sections(block):
    lammps = {name: (avg, mx) for name, (_, avg, mx) in sections(block).items()}
    plugin = {}
    for m in re.finditer(r"^  ([a-z0-9 ]+?)\s+\|\s+([0-9.]+)\s+\|\s+([0-9.]+)\s+\|\s+([0-9.]+)\s+\|\s+(\d+)$", block, re.M):
        plugin[m.group(1)] = (float(m.group(3)), float(m.group(4)), int(m.group(5)))
    builds = re.search(r"^Neighbor list builds = (\d+)", block, re.M)
    return lammps, plugin, int(builds.group(1)) if builds else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("deck")
    ap.add_argument("--np", type=int, default=1, help="MPI ranks")
    ap.add_argument("--steps", type=int, default=100, help="steps of the profiled window")
    ap.add_argument("--warmup", type=int, default=0, help="steps run before the window, not profiled")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                    help="a deck variable (-var NAME VALUE), repeatable")
    ap.add_argument("--outdir", help="folder for the run (default: a temporary one, removed)")
    ap.add_argument("--keep-log", help="copy the LAMMPS log here")
    args = ap.parse_args()
    if args.steps < 1 or args.warmup < 0 or args.np < 1:
        ap.error("--steps and --np must be at least 1, --warmup at least 0")
    deck = Path(args.deck).resolve()
    if not deck.is_file():
        ap.error(f"cannot open deck {args.deck}")

    tmp = None if args.outdir else tempfile.mkdtemp(prefix="pdem-profile-")
    outdir = Path(args.outdir or tmp).resolve()
    outdir.mkdir(parents=True, exist_ok=True)
    try:
        window = outdir / ("profile." + deck.name)
        window.write_text(windowed_deck(deck.read_text(), args.warmup, args.steps))
        log = outdir / "log.profile"
        res = runner.run(window, args.np, args.var, log=log, screen="none", cwd=outdir,
                         env={"PDEM_PROFILE": "1"}, check=False)
        if res.returncode != 0 or not log.exists():
            sys.exit(f"pdem_profile: {res.error()}")
        text = res.log.text
        if args.keep_log:
            shutil.copy(log, args.keep_log)
    finally:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)

    block, run = last_run_block(text)
    loop, procs, steps = run.seconds, run.procs, run.steps
    lammps, plugin, builds = parse_sections(block)
    print(f"{deck.name}: {steps} steps on {procs} ranks, {run.atoms} atoms; "
          f"loop {loop:.3f} s = {1e3 * loop / steps:.2f} ms/step; neighbor list builds {builds}")
    print(f"{'section':<22} {'avg ms/step':>12} {'max ms/step':>12} {'max/avg':>8} {'% of loop':>10} {'calls':>7}")
    for name, (avg, mx) in lammps.items():
        ratio = f"{mx / avg:8.2f}" if avg > 0 and mx == mx else " " * 8
        mxs = f"{1e3 * mx / steps:12.3f}" if mx == mx else " " * 12
        print(f"{name:<22} {1e3 * avg / steps:12.3f} {mxs} {ratio} {100 * avg / loop:10.1f}")
    print("plugin sections (inside the LAMMPS sections above: pmb and contact in Pair, adapt/damage/output in Modify or Output):")
    for name, (avg, mx, calls) in plugin.items():
        ratio = f"{mx / avg:8.2f}" if avg > 0 else " " * 8
        print(f"  {name:<20} {1e3 * avg / steps:12.3f} {1e3 * mx / steps:12.3f} {ratio} {100 * avg / loop:10.1f} {calls:7d}")
    if not plugin:
        print("  (none: the deck uses no PDEM style, or the plugin predates PDEM_PROFILE)")


if __name__ == "__main__":
    main()
