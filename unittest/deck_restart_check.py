#!/usr/bin/env python3
"""A full-size deck's restart path, on its reduced scene: a run split by its own restart files
(-var restart_every N, then -var from a|b on another number of ranks) must equal the run made
in one go, snapshot by snapshot (fix pdem/damage HDF5 files): the same steps, the same times,
the same damage, positions to round-off.

usage: deck_restart_check.py DECK H5NAME SPLIT_T END_T EVERY [-var NAME VALUE ...]
  DECK     the input deck (in.laminated_plate, in.brittle_cylinder)
  H5NAME   its snapshot file in -var outdir (laminated_hybrid.h5, brittle_cylinder.h5)
  SPLIT_T  tmax of the first leg (s); END_T: tmax of the whole run (s)
  EVERY    -var restart_every of the first leg; the continuation reads the newer of its two files
The straight run and the first leg run on 1 rank, the continuation on 2. Exit 1 on a difference.

Tolerances: times to 1e-12 relative (the elapsed time is a sum of the same steps; LAMMPS loses
part of it after read_restart unless fix pdem/adapt gives it back, a difference of order 1), positions
to 1e-12 m (the continuation sums forces in another order on 2 ranks: round-off of 1e-17 m
grows to ~1e-16 m over these ~100 steps, far below the bound, while a state the restart file
failed to carry, a bond, a contact spring, an alpha raise, moves impacted points by far more:
the unit tests of the styles measure 1e-7 m and more for each), damage exactly (a bond breaks in
both runs or in neither).
"""
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))     # the pdem package
from pdem import runner  # noqa: E402
from pdem.snapshots import iter_snapshots  # noqa: E402


def run(deck, ranks, outdir, log, variables):
    try:
        runner.run(deck, ranks, [("outdir", outdir)], log=log, screen="none", args=variables)
    except runner.RunError as err:
        sys.exit(f"deck_restart_check: {err}")


def snapshots(path):
    return {s["name"]: (s["time"], s["id"], s["x"], s["damage"]) for s in iter_snapshots(path, "all", ("id", "x", "damage"))}


def main():
    deck, h5name, split_t, end_t, every = sys.argv[1:6]
    variables = sys.argv[6:]
    with tempfile.TemporaryDirectory() as tmp:
        straight, split = Path(tmp) / "straight", Path(tmp) / "split"
        straight.mkdir(), split.mkdir()
        # create_atoms numbers atoms by rank: the straight run and the first leg run on 1 rank, so
        # that the IDs of the two histories name the same points.
        run(deck, 1, straight, straight / "log.lammps", variables + ["-var", "tmax", end_t])
        run(deck, 1, split, split / "log.lammps", variables + ["-var", "tmax", split_t, "-var", "restart_every", every])
        newest = max(split.glob("*.restart.[ab]"), key=lambda f: f.stat().st_mtime_ns)
        run(deck, 2, split, split / "log.lammps.2", variables + ["-var", "tmax", end_t, "-var", "from", newest.name[-1]])
        a, b = snapshots(straight / h5name), snapshots(split / h5name)
    failed = sorted(a) != sorted(b)
    print(f"snapshots: straight {len(a)}, split {len(b)}{' (different steps)' if failed else ''}")
    for name in sorted(set(a) & set(b)):
        (ta, ida, xa, da), (tb, idb, xb, db) = a[name], b[name]
        same_ids = np.array_equal(ida, idb)
        dt = abs(ta - tb) / max(abs(ta), 1e-300)
        dx = float(np.abs(xa - xb).max()) if same_ids else float("inf")
        same_damage = same_ids and np.array_equal(da, db)
        ok = same_ids and dt <= 1e-12 and dx <= 1e-12 and same_damage
        failed |= not ok
        print(f"{name}: t {ta:.6e} s (relative difference {dt:.1e}), positions {dx:.1e} m, damage "
              f"{'equal' if same_damage else 'DIFFERENT'}, max {da.max():.3f}: {'ok' if ok else 'FAIL'}")
    print("FAIL" if failed else "PASS")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
