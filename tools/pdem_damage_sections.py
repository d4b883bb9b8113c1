#!/usr/bin/env python3
"""Damage cross-sections from a fix pdem/damage HDF5 file, as PNG pictures.

For each chosen snapshot, the points in a slab of one lattice spacing around a plane through the
body (default: the plane y = centre, i.e. through the impact axis) are drawn coloured by damage,
like the paper's cross-section views (Walayat et al. 2023, Figs. 10-12).

usage: pdem_damage_sections.py FILE.h5 [--steps all|last|S1,S2,...] [--axis y] [--at VALUE]
                               [--out DIR]
"""
import argparse
import sys
from pathlib import Path

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

AXES = {"x": 0, "y": 1, "z": 2}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--steps", default="last", help="all, last, or a comma-separated list of steps")
    ap.add_argument("--axis", default="y", choices=AXES, help="normal of the section plane")
    ap.add_argument("--at", type=float, help="position of the plane (default: centre of the reference body)")
    ap.add_argument("--out", default=".", help="folder for the PNG files")
    args = ap.parse_args()

    with h5py.File(args.file, "r") as h5:
        names = sorted(n for n in h5 if n.startswith("step_"))
        if not names:
            sys.exit(f"{args.file}: no snapshots")
        if args.steps == "last":
            names = names[-1:]
        elif args.steps != "all":
            wanted = {f"step_{int(s):012d}" for s in args.steps.split(",")}
            missing = wanted - set(names)
            if missing:
                sys.exit(f"{args.file}: no snapshot {', '.join(sorted(missing))}")
            names = sorted(wanted)
        normal = AXES[args.axis]
        u_axis, v_axis = [a for a in range(3) if a != normal]
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        for name in names:
            g = h5[name]
            x0, x, damage = g["x0"][()], g["x"][()], g["damage"][()]
            if len(damage) == 0:
                print(f"{name}: no points")
                continue
            plane = args.at if args.at is not None else 0.5 * (x0[:, normal].min() + x0[:, normal].max())
            spacing = np.min(np.diff(np.unique(np.round(x0[:, normal], 12)))) if len(np.unique(x0[:, normal])) > 1 else 1.0
            slab = np.abs(x0[:, normal] - plane) <= 0.5 * spacing
            fig, ax = plt.subplots(figsize=(6, 3.5))
            sc = ax.scatter(x[slab, u_axis] * 1e3, x[slab, v_axis] * 1e3, c=damage[slab], s=6, cmap="turbo",
                            vmin=0.0, vmax=1.0)
            fig.colorbar(sc, ax=ax, label="damage")
            ax.set_aspect("equal")
            ax.set_xlabel(f"{'xyz'[u_axis]} (mm)")
            ax.set_ylabel(f"{'xyz'[v_axis]} (mm)")
            ax.set_title(f"{name}, t = {g.attrs['time'] * 1e6:.2f} us, {'xyz'[normal]} = {plane * 1e3:.2f} mm")
            png = out / f"{Path(args.file).stem}_{name}.png"
            fig.tight_layout()
            fig.savefig(png, dpi=120)
            plt.close(fig)
            print(f"{png}: {int(slab.sum())} points in the section, max damage {damage[slab].max():.3f}")


if __name__ == "__main__":
    main()
