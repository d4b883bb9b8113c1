#!/usr/bin/env python3
"""Size of the damaged zone in a fix pdem/damage HDF5 snapshot: depth, width, per-ply volume and mass.

The damaged zone is the set of PD points with damage > THRESHOLD (default 0.5: more than half of
a point's family volume is cut off, the cut the paper uses for its crack views, Walayat et al. 2023
Fig. 15). With --connected it is only the part connected, through lattice neighbours (the
26-neighbourhood of the simple cubic lattice), to the damaged point nearest the impact point:
that leaves out a spall or an edge crack that is not joined to the impact damage, but it also
leaves out damage in a lower ply that an intact interface layer separates from the top (the
hybrid laminate shows that), so it is not the default. The impact point is on the top face of the
body (the highest layer + dx/2) above the centre of its x-y extent (or --centre).

Everything is measured in the reference configuration (x0), so fragments that fly off count
where they came from. Each point stands for a cube dx^3 (simple cubic lattice, dx from the layer
spacing of x0); masses need the densities per type (--rho).

- depth: from the top face down to the lower face of the deepest damaged point's cell (and, when
  the zone does not reach the top face, the depth at which it starts: a back-face spall alone)
- radius: largest distance of a damaged point's centre from the impact axis; width = 2 radius
- section width and depth: the same in the section through the axis (the lattice layer y nearest
  the centre), the view of the paper's Figs. 17-19: span in x of the zone's points in that layer
- per ply (atom type): damaged points, share of the ply, volume, mass, largest radius, and the
  radius of the damaged patch in the ply's top layer
- --drop-top-ply (or --drop-types): leave out the top ply, as in the paper's view "after removing
  the top layer" (Fig. 20); the top face, impact point and connectivity are then those of the
  remaining plies, and the top view shows the new top layer

usage: pdem_damage_extent.py FILE.h5 [--step last|S] [--threshold 0.5] [--drop-top-ply | --drop-types 1,...]
                             [--connected] [--rho R1,R2,...] [--centre X,Y] [--png DIR] [--deformed] [--json FILE]
Only numpy, h5py and matplotlib.
"""
import argparse
import json
import sys
from pathlib import Path

from pdem.extent import measure, pictures, report, top_ply_type
from pdem.snapshots import read_snapshot


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--step", default="last", help="snapshot step (default: the last one)")
    ap.add_argument("--threshold", type=float, default=0.5, help="damage above which a point is damaged (0.5)")
    drop = ap.add_mutually_exclusive_group()
    drop.add_argument("--drop-top-ply", action="store_true", help="leave out the type of the highest points")
    drop.add_argument("--drop-types", default="", help="comma-separated types to leave out")
    ap.add_argument("--rho", help="densities of types 1, 2, ... (comma-separated, kg/m^3) for the masses")
    ap.add_argument("--centre", help="impact axis X,Y in m (default: centre of the body's x-y extent)")
    ap.add_argument("--connected", action="store_true",
                    help="only the damaged points connected to the one nearest the impact point")
    ap.add_argument("--png", help="folder for the section and top-view pictures")
    ap.add_argument("--deformed", action="store_true", help="draw the section in current positions")
    ap.add_argument("--json", help="write the measures (SI units) to this file")
    args = ap.parse_args(argv)
    if not 0.0 <= args.threshold < 1.0:
        ap.error("--threshold must be in [0, 1)")
    try:
        snap = read_snapshot(args.file, args.step)
        drop_types = [top_ply_type(snap)] if args.drop_top_ply else \
            [int(t) for t in args.drop_types.split(",") if t.strip()]
        rho = [float(r) for r in args.rho.split(",")] if args.rho else None
        centre = [float(c) for c in args.centre.split(",")] if args.centre else None
        m = measure(snap, args.threshold, drop_types, rho, centre, connected=args.connected)
    except (ValueError, OSError, KeyError) as err:
        sys.exit(f"pdem_damage_extent: {err}")
    print(report(m))
    if args.png:
        for png in pictures(snap, m, args.png, args.deformed):
            print(f"picture: {png}")
    if args.json:
        Path(args.json).write_text(json.dumps({k: v for k, v in m.items() if not k.startswith("_")}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
