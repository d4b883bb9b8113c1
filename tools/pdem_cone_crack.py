#!/usr/bin/env python3
"""Measure the cone crack under a normal impact from a fix pdem/damage HDF5 snapshot.

The impact axis is the z axis through (xc, yc) (default: the centre of the points' reference
x-y extent); the impact surface is the plane z = z_top (default: the highest reference z). All
geometry is taken in the reference configuration x0, so points that moved or flew off are
counted where the material was. Each PD point has a radial distance r from the axis and a depth
d = z_top - z0 below the surface.

Measured (threshold phi_c, default 0.5, on the damage phi):
  damaged volume     all points with phi > phi_c, times the point volume (spacing^3)
  impact cluster     the damaged points connected (26-neighbour lattice connectivity) to the damage
                     at the impact site: the damaged points of the top two layers within --seed-radius
                     of the axis (default: half the distance from the axis to the nearest edge of the
                     points' x-y extent; give it when the file holds only damaged points). Damage
                     elsewhere (spalling at the far face, cracks from the edges) is left out
  envelope r_e(d)    per lattice layer of the cluster, the --envelope percentile (default 95) of r:
                     the outer edge of the damage, i.e. the cone surface when the damage flares out
  ring radius        r_e at the surface layer (d = 0): the radius of the ring of damage
  depth              the deepest layer of the cluster (d of its deepest points)
  cone fit           r_e(d) = r_0 + m d, least squares over the cluster's layers (those with at
                     least --min-points points, optionally restricted by --fit-depth)
  cone angles        theta = atan(m): the half-apex angle, measured from the load axis;
                     alpha = 90 deg - theta: the angle between the cone and the specimen surface.
                     Indentation literature quotes alpha (Frank & Lawn 1967; Lawn, Fracture of
                     Brittle Solids, 1993: about 22 deg in soda-lime glass, i.e. theta = 68 deg, an
                     included apex angle of about 136 deg). m <= 0 means the damage narrows with
                     depth (a crushed bowl, not a flaring cone): reported as "flaring: no".

usage: pdem_cone_crack.py FILE.h5 [--step last|first|all|S] [--threshold 0.5] [--centre X,Y]
                          [--surface Z] [--spacing DX] [--seed-radius R] [--envelope P]
                          [--fit-depth D1,D2] [--png DIR] [--view3d] [--json FILE]
       pdem_cone_crack.py --self-test
Lengths are in the file's units (SI: m); the table prints mm. Needs numpy, h5py, matplotlib.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

from pdem.cone import measure, plot_3d, plot_section, synthetic_cone, table
from pdem.snapshots import iter_snapshots


def self_test():
    failures = 0
    for alpha in (22.0, 45.0, 60.0):
        x0, dmg, truth = synthetic_cone(alpha_deg=alpha)
        res = measure(x0, dmg, centre=(0.0, 0.0))
        c = res["cone"]
        dx = truth["dx"]
        # The envelope sits at the outer edge of the shell: at most shell/sin(alpha) + dx/2 outside r.
        band = truth["shell"] / np.sin(np.radians(alpha)) + 0.5 * dx
        checks = [
            ("angle to surface", abs(c["angle_to_surface_deg"] - alpha) <= 2.0, c["angle_to_surface_deg"], alpha),
            ("depth", abs(res["depth"] - truth["depth"]) <= 0.5 * dx + 1e-12, res["depth"], truth["depth"]),
            ("ring radius", truth["ring"] - 0.5 * dx <= res["ring_radius"] <= truth["ring"] + band,
             res["ring_radius"], truth["ring"]),
            ("spall layer excluded", res["cluster_points"] < res["damaged_points"], res["cluster_points"],
             res["damaged_points"]),
            ("volume", abs(res["damaged_volume"] - np.sum(dmg > 0.5) * dx ** 3) < 1e-18, res["damaged_volume"],
             np.sum(dmg > 0.5) * dx ** 3),
            ("flaring", c["flaring"], c["flaring"], True),
        ]
        for label, ok, got, want in checks:
            failures += not ok
            print(f"self-test alpha {alpha:4.1f}: {label:<22} got {got:.6g} want {want:.6g}  {'PASS' if ok else 'FAIL'}")
    # A crushed bowl (damage narrowing with depth) is not a flaring cone.
    i = np.arange(-20, 21)
    I, J, K = np.meshgrid(i, i, np.arange(15), indexing="ij")
    x0 = np.column_stack([I.ravel(), J.ravel(), K.ravel()]).astype(float) * 1e-3
    rr = np.sqrt(x0[:, 0] ** 2 + x0[:, 1] ** 2 + (x0[:, 2] - 14e-3) ** 2)
    res = measure(x0, np.where(rr <= 8e-3, 1.0, 0.0), centre=(0.0, 0.0))
    ok = res["cone"] is not None and not res["cone"]["flaring"]
    failures += not ok
    print(f"self-test hemisphere: {'not flaring':<22} slope {res['cone']['slope']:.3g}  {'PASS' if ok else 'FAIL'}")
    print("self-test:", "PASS" if failures == 0 else f"{failures} FAIL")
    return 1 if failures else 0


def measure_snapshot(snap, args, centre, fit_depth):
    """Measure, print and draw one snapshot; the result, or None for an empty snapshot."""
    name, time, x0, dmg = snap["name"], snap["time"], snap["x0"], snap["damage"]
    if len(dmg) == 0:
        print(f"{name}: no points")
        return None
    res = measure(x0, dmg, args.threshold, centre, args.surface, args.spacing, args.seed_radius,
                  args.envelope, args.min_points, fit_depth)
    res.update(file=str(args.file), snapshot=name, time=time)
    print(table(res, f"{Path(args.file).name} {name}", time))
    if args.png:
        out = Path(args.png)
        out.mkdir(parents=True, exist_ok=True)
        stem = f"{Path(args.file).stem}_{name}"
        title = f"{Path(args.file).name} {name}, t = {time * 1e6:.2f} us, damage > {args.threshold:g}"
        print(f"picture: {plot_section(res, x0, dmg, out / f'{stem}_cone.png', title)}")
        if args.view3d:
            print(f"picture: {plot_3d(res, x0, dmg, out / f'{stem}_3d.png', title)}")
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?")
    ap.add_argument("--step", default="last", help="last (default), first, all, or a step number")
    ap.add_argument("--threshold", type=float, default=0.5, help="damage threshold (default 0.5)")
    ap.add_argument("--centre", help="X,Y of the impact axis (default: centre of the reference x-y extent)")
    ap.add_argument("--surface", type=float, help="z of the impact surface (default: highest reference z)")
    ap.add_argument("--spacing", type=float, help="lattice spacing (default: inferred from x0)")
    ap.add_argument("--seed-radius", type=float, help="radius of the impact site at the surface "
                    "(default: half the distance from the axis to the nearest edge)")
    ap.add_argument("--envelope", type=float, default=95.0, help="percentile of r per layer for the envelope")
    ap.add_argument("--min-points", type=int, default=4, help="fewest points of a layer used in the fit")
    ap.add_argument("--fit-depth", help="D1,D2: fit only layers with D1 <= depth <= D2")
    ap.add_argument("--png", help="folder for the r-depth picture (and the 3D view with --view3d)")
    ap.add_argument("--view3d", action="store_true", help="also draw the damaged points in 3D")
    ap.add_argument("--json", help="write the measurement(s) to this file")
    ap.add_argument("--self-test", action="store_true", help="measure synthetic cones of known geometry")
    args = ap.parse_args(argv)
    if args.self_test:
        return self_test()
    if not args.file:
        ap.error("give an HDF5 file (or --self-test)")
    centre = tuple(float(v) for v in args.centre.split(",")) if args.centre else None
    fit_depth = tuple(float(v) for v in args.fit_depth.split(",")) if args.fit_depth else None
    results = []
    try:
        for snap in iter_snapshots(args.file, args.step, ("x0", "damage")):
            res = measure_snapshot(snap, args, centre, fit_depth)
            if res is not None:
                results.append(res)
    except (ValueError, OSError) as err:
        sys.exit(f"pdem_cone_crack: {err}")
    if args.json:
        Path(args.json).write_text(json.dumps(results if len(results) != 1 else results[0], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
