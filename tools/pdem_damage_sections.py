#!/usr/bin/env python3
"""Cross-sections of a fix pdem/damage HDF5 file, as PNG pictures.

For each chosen snapshot, the points in a slab of one lattice spacing around a plane through the
body (default: the plane y = centre, i.e. through the impact axis) are drawn coloured by damage,
like the paper's cross-section views (Walayat et al. 2023, Figs. 10-12), or by any other dataset
of the file (--field): a deck's fields such as compute pdem/fields/atom's von Mises stress
(`--field "c_fld[1]"`), or a component of a vector dataset (`--field u:2`, the z displacement), for
the paper's field views (Figs. 4, 5, 7, 8).

usage: pdem_damage_sections.py FILE.h5 [--steps all|last|S1,S2,...] [--axis y] [--at VALUE]
                               [--field damage|NAME|NAME:k] [--out DIR]
"""
import argparse
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pdem.lattice import lattice_spacing, nearest_layer  # noqa: E402
from pdem.snapshots import iter_snapshots  # noqa: E402

AXES = {"x": 0, "y": 1, "z": 2}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--steps", default="last", help="all, last, or a comma-separated list of steps")
    ap.add_argument("--axis", default="y", choices=AXES, help="normal of the section plane")
    ap.add_argument("--at", type=float, help="position of the plane (default: centre of the reference body)")
    ap.add_argument("--field", default="damage", help="dataset to colour by: damage (default), a field name, "
                    "or NAME:k for component k (0-2) of a vector dataset such as u or v")
    ap.add_argument("--out", default=".", help="folder for the PNG files")
    args = ap.parse_args()
    field, _, component = args.field.partition(":")

    normal = AXES[args.axis]
    u_axis, v_axis = [a for a in range(3) if a != normal]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        for snap in iter_snapshots(args.file, args.steps, ("x0", "x", field)):
            draw(snap, args, field, component, normal, u_axis, v_axis, out)
    except ValueError as err:
        sys.exit(str(err))


def draw(snap, args, field, component, normal, u_axis, v_axis, out):
    """The section picture of one snapshot, and its line of output."""
    name, x0, x, values = snap["name"], snap["x0"], snap["x"], snap[field]
    if values.ndim == 2:
        if not component:
            sys.exit(f"{args.file}: '{field}' has {values.shape[1]} components: name one, e.g. {field}:2")
        values = values[:, int(component)]
    if len(values) == 0:
        print(f"{name}: no points")
        return
    try:
        spacing = lattice_spacing(x0)
    except ValueError:
        spacing = 1.0       # a single point: any slab holds it
    centre = 0.5 * (x0[:, normal].min() + x0[:, normal].max())
    plane = args.at if args.at is not None else nearest_layer(x0[:, normal], centre)
    slab = np.abs(x0[:, normal] - plane) <= 0.5 * spacing
    fig, ax = plt.subplots(figsize=(6, 3.5))
    shown = values[slab]
    if field == "damage":
        colours = dict(cmap="turbo", vmin=0.0, vmax=1.0)
    elif shown.min() < 0.0 < shown.max():
        # Signed fields (stress, displacement components): zero in the middle of the scale.
        top = float(np.abs(shown).max())
        colours = dict(cmap="coolwarm", vmin=-top, vmax=top)
    else:
        colours = dict(cmap="turbo")
    sc = ax.scatter(x[slab, u_axis] * 1e3, x[slab, v_axis] * 1e3, c=shown, s=6, **colours)
    fig.colorbar(sc, ax=ax, label=args.field)
    ax.set_aspect("equal")
    ax.set_xlabel(f"{'xyz'[u_axis]} (mm)")
    ax.set_ylabel(f"{'xyz'[v_axis]} (mm)")
    ax.set_title(f"{name}, t = {snap['time'] * 1e6:.2f} us, {'xyz'[normal]} = {plane * 1e3:.2f} mm")
    tag = "" if field == "damage" else "_" + "".join(ch if ch.isalnum() else "_" for ch in args.field).strip("_")
    png = out / f"{Path(args.file).stem}{tag}_{name}.png"
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    print(f"{png}: {int(slab.sum())} points in the section, {args.field} from {shown.min():.4g} "
          f"to {shown.max():.4g}")

if __name__ == "__main__":
    main()
