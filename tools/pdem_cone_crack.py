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

NEIGHBOURS = [(a, b, c) for a in (-1, 0, 1) for b in (-1, 0, 1) for c in (-1, 0, 1) if (a, b, c) != (0, 0, 0)]


# ---------------------------------------------------------------------------------------------
# Reading


def snapshot_names(h5):
    return sorted(n for n in h5 if n.startswith("step_"))


def read_snapshot(path, step="last"):
    """(name, time, x0 (N,3), damage (N,)) of one snapshot of a fix pdem/damage file."""
    import h5py
    with h5py.File(path, "r") as h5:
        names = snapshot_names(h5)
        if not names:
            raise ValueError(f"{path}: no snapshots")
        if step == "last":
            name = names[-1]
        elif step == "first":
            name = names[0]
        else:
            name = f"step_{int(step):012d}"
            if name not in h5:
                raise ValueError(f"{path}: no snapshot {name}")
        g = h5[name]
        return name, float(g.attrs["time"]), g["x0"][()], g["damage"][()]


def lattice_spacing(x0):
    """Smallest spacing between distinct reference coordinates (any axis): the lattice spacing."""
    best = np.inf
    for a in range(3):
        vals = np.unique(np.round(x0[:, a], 12))
        if len(vals) > 1:
            best = min(best, float(np.min(np.diff(vals))))
    if not np.isfinite(best):
        raise ValueError("cannot infer the lattice spacing from fewer than two distinct coordinates; give --spacing")
    return best


# ---------------------------------------------------------------------------------------------
# Measuring


def connected_to_seed(ijk, mask, seed):
    """Boolean array: points of `mask` connected through 26-neighbour lattice steps to `seed`."""
    if not seed.any():
        return np.zeros(len(ijk), dtype=bool)
    lo = ijk.min(axis=0)
    idx = ijk - lo + 1                    # one cell of padding on each side
    shape = tuple(idx.max(axis=0) + 2)
    grid_mask = np.zeros(shape, dtype=bool)
    grid_mask[tuple(idx[mask].T)] = True
    grown = np.zeros(shape, dtype=bool)
    grown[tuple(idx[seed & mask].T)] = True
    while True:
        dil = grown.copy()
        inner = (slice(1, -1),) * 3
        core = grown[inner]
        for a, b, c in NEIGHBOURS:
            dil[1 + a:shape[0] - 1 + a, 1 + b:shape[1] - 1 + b, 1 + c:shape[2] - 1 + c] |= core
        dil &= grid_mask
        if dil.sum() == grown.sum():
            break
        grown = dil
    return grown[tuple(idx.T)] & mask


def measure(x0, damage, threshold=0.5, centre=None, surface=None, spacing=None, seed_radius=None,
            envelope=95.0, min_points=4, fit_depth=None):
    """The cone-crack measurement of one snapshot (a dict; lengths in the input's units)."""
    x0 = np.asarray(x0, dtype=float)
    damage = np.asarray(damage, dtype=float)
    dx = float(spacing) if spacing else lattice_spacing(x0)
    if centre is None:
        centre = (0.5 * (x0[:, 0].min() + x0[:, 0].max()), 0.5 * (x0[:, 1].min() + x0[:, 1].max()))
    z_top = float(x0[:, 2].max()) if surface is None else float(surface)
    r = np.hypot(x0[:, 0] - centre[0], x0[:, 1] - centre[1])
    depth = z_top - x0[:, 2]
    layer = np.rint(depth / dx).astype(int)
    damaged = damage > threshold
    volume = dx ** 3
    if seed_radius is None:
        # Half the distance from the axis to the nearest edge of the body's reference x-y extent.
        half_width = min(centre[0] - x0[:, 0].min(), x0[:, 0].max() - centre[0],
                         centre[1] - x0[:, 1].min(), x0[:, 1].max() - centre[1])
        seed_r = max(0.5 * half_width, 3.0 * dx)
    else:
        seed_r = float(seed_radius)
    seed = damaged & (layer <= 1) & (r <= seed_r + 1e-9 * dx)
    ijk = np.rint((x0 - x0.min(axis=0)) / dx).astype(int)
    cluster = connected_to_seed(ijk, damaged, seed)

    out = {
        "threshold": threshold, "spacing": dx, "centre": [float(centre[0]), float(centre[1])], "surface": z_top,
        "seed_radius": seed_r, "envelope_percentile": envelope,
        "points": int(len(damage)), "damaged_points": int(damaged.sum()), "cluster_points": int(cluster.sum()),
        "damaged_volume": float(damaged.sum() * volume), "cluster_volume": float(cluster.sum() * volume),
        "max_damage": float(damage.max()) if len(damage) else 0.0,
    }
    # Damage statistics of all points above the threshold: how far the damage spreads.
    if damaged.any():
        out["damaged_r_rms"] = float(np.sqrt(np.mean(r[damaged] ** 2)))
        out["damaged_depth_mean"] = float(np.mean(depth[damaged]))
        out["damaged_depth_max"] = float(depth[damaged].max())
        out["damaged_r_max"] = float(r[damaged].max())
    layers = []
    if cluster.any():
        for k in range(int(layer[cluster].min()), int(layer[cluster].max()) + 1):
            sel = cluster & (layer == k)
            n = int(sel.sum())
            if n == 0:
                continue
            layers.append({"layer": k, "depth": k * dx, "points": n,
                           "r_envelope": float(np.percentile(r[sel], envelope)), "r_max": float(r[sel].max()),
                           "r_min": float(r[sel].min())})
    out["layers"] = layers
    out["cone"] = None
    if not layers:
        return out
    out["depth"] = float(depth[cluster].max())
    top = [L for L in layers if L["layer"] == 0]
    out["ring_radius"] = top[0]["r_envelope"] if top else None
    fit_layers = [L for L in layers if L["points"] >= min_points]
    if fit_depth is not None:
        d1, d2 = fit_depth
        fit_layers = [L for L in fit_layers if d1 - 1e-9 <= L["depth"] <= d2 + 1e-9]
    if len(fit_layers) >= 3:
        d = np.array([L["depth"] for L in fit_layers])
        re = np.array([L["r_envelope"] for L in fit_layers])
        m, r0 = np.polyfit(d, re, 1)
        pred = r0 + m * d
        ss_res = float(np.sum((re - pred) ** 2))
        ss_tot = float(np.sum((re - re.mean()) ** 2))
        theta = float(np.degrees(np.arctan(m)))
        out["cone"] = {
            "slope": float(m), "r0": float(r0), "flaring": bool(m > 0.0),
            "half_apex_angle_from_axis_deg": theta,
            "angle_to_surface_deg": 90.0 - theta,
            "r_squared": 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0,
            "rms_residual": float(np.sqrt(ss_res / len(d))),
            "fit_layers": len(fit_layers), "fit_depth_range": [float(d.min()), float(d.max())],
        }
    return out


# ---------------------------------------------------------------------------------------------
# Output


def table(res, name="", time=None, unit=1e3, unit_name="mm"):
    lines = []
    head = f"cone crack, {name}" + (f", t = {time * 1e6:.2f} us" if time is not None else "")
    lines.append(f"== {head}: damage > {res['threshold']:g}, spacing {res['spacing'] * unit:g} {unit_name} ==")
    lines.append(f"{'damaged points (all / impact cluster)':<44}{res['damaged_points']:>10d} / {res['cluster_points']}")
    lines.append(f"{'damaged volume (all / cluster), ' + unit_name + '^3':<44}"
                 f"{res['damaged_volume'] * unit ** 3:>10.4g} / {res['cluster_volume'] * unit ** 3:.4g}")
    if res.get("depth") is None:
        lines.append("no damage at the impact site: no cone")
        return "\n".join(lines)
    rr = res.get("ring_radius")
    lines.append(f"{'ring radius at the surface, ' + unit_name:<44}{(rr * unit if rr is not None else float('nan')):>10.4g}")
    lines.append(f"{'depth below the surface, ' + unit_name:<44}{res['depth'] * unit:>10.4g}")
    c = res["cone"]
    if c is None:
        lines.append("cone fit: fewer than 3 layers")
    else:
        lines.append(f"{'cone fit r_e = r0 + m d: r0 (' + unit_name + '), m':<44}{c['r0'] * unit:>10.4g}, {c['slope']:.4g}"
                     f"  (R^2 {c['r_squared']:.3f}, rms {c['rms_residual'] * unit:.3g} {unit_name}, {c['fit_layers']} layers)")
        lines.append(f"{'half-apex angle from the load axis, deg':<44}{c['half_apex_angle_from_axis_deg']:>10.2f}")
        lines.append(f"{'cone angle to the surface, deg':<44}{c['angle_to_surface_deg']:>10.2f}")
        lines.append(f"{'flaring (damage widens with depth)':<44}{'yes' if c['flaring'] else 'no':>10}")
    if "damaged_r_rms" in res:
        lines.append(f"{'rms radius / mean depth of damage, ' + unit_name:<44}{res['damaged_r_rms'] * unit:>10.4g} / "
                     f"{res['damaged_depth_mean'] * unit:.4g}")
    return "\n".join(lines)


def plot_section(res, x0, damage, png, title="", unit=1e3):
    """Axisymmetric r-depth scatter of the damaged points, envelope and fitted cone line."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    c0 = res["centre"]
    r = np.hypot(x0[:, 0] - c0[0], x0[:, 1] - c0[1]) * unit
    d = (res["surface"] - x0[:, 2]) * unit
    sel = damage > res["threshold"]
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    sc = ax.scatter(r[sel], d[sel], c=damage[sel], s=4, cmap="turbo", vmin=0, vmax=1, alpha=0.5, lw=0)
    fig.colorbar(sc, ax=ax, label="damage")
    if res["layers"]:
        ax.plot([L["r_envelope"] * unit for L in res["layers"]], [L["depth"] * unit for L in res["layers"]],
                "k.", ms=5, label=f"envelope ({res['envelope_percentile']:g}th percentile of r)")
    c = res.get("cone")
    if c:
        dd = np.linspace(0, res["depth"], 50)
        ax.plot((c["r0"] + c["slope"] * dd) * unit, dd * unit, "k-", lw=1.5,
                label=f"fit: alpha = {c['angle_to_surface_deg']:.1f} deg to surface, "
                      f"theta = {c['half_apex_angle_from_axis_deg']:.1f} deg from axis")
    ax.invert_yaxis()
    ax.set_xlabel("radial distance from the impact axis r (mm)")
    ax.set_ylabel("depth below the surface (mm)")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="lower right")
    ax.set_aspect("equal", adjustable="datalim")
    fig.tight_layout()
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


def plot_3d(res, x0, damage, png, title="", unit=1e3, max_points=40000):
    """3D views of the points with damage above the threshold (the paper's Fig. 15), from above
    and from below the impact surface, on equal axes."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator
    sel = np.flatnonzero(damage > res["threshold"])
    if len(sel) > max_points:
        sel = np.random.default_rng(0).choice(sel, max_points, replace=False)
    c0 = res["centre"]
    p = np.column_stack([x0[sel, 0] - c0[0], x0[sel, 1] - c0[1], x0[sel, 2] - res["surface"]]) * unit
    fig = plt.figure(figsize=(11, 4.8))
    span = float(np.max(np.abs(p[:, :2]))) if len(p) else 1.0
    # Damage only at the surface (depth 0) would give a flat box with unreadable z ticks: keep the
    # box at least 0.3 times as deep as its half-width.
    depth = max(float(-p[:, 2].min()) if len(p) else 0.0, 0.3 * span)
    for k, (elev, label) in enumerate(((30, "from above"), (-30, "from below"))):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        sc = ax.scatter(p[:, 0], p[:, 1], p[:, 2], c=damage[sel], s=3, cmap="turbo", vmin=0, vmax=1, lw=0)
        ax.set_xlim(-span, span)
        ax.set_ylim(-span, span)
        ax.set_zlim(-depth, 0)
        try:
            ax.set_box_aspect((2 * span, 2 * span, depth))
        except (AttributeError, ValueError):
            pass
        ax.zaxis.set_major_locator(MaxNLocator(4))
        ax.view_init(elev=elev, azim=-60)
        ax.set_xlabel("x (mm)", fontsize=8)
        ax.set_ylabel("y (mm)", fontsize=8)
        ax.set_zlabel("z - surface (mm)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.set_title(label, fontsize=9)
    fig.colorbar(sc, ax=fig.axes, shrink=0.6, pad=0.1, label="damage")
    fig.suptitle(title, fontsize=9)
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png


# ---------------------------------------------------------------------------------------------
# Self-test: a synthetic point cloud with a known cone


def synthetic_cone(alpha_deg=22.0, dx=5e-4, radius_cells=30, layers=20, ring_cells=5.0, depth_cells=10,
                   shell=0.75, core_cells=3.0, spall=True, noise=0.3, seed=1):
    """A lattice cylinder (top face z = (layers-1) dx, axis x = y = 0) whose damage is a conical shell
    r = ring + d cot(alpha) of half-thickness `shell` spacings, 0 <= d <= depth, a crushed core under
    the contact, a detached spalled bottom layer, and sub-threshold noise."""
    rng = np.random.default_rng(seed)
    i = np.arange(-radius_cells, radius_cells + 1)
    I, J, K = np.meshgrid(i, i, np.arange(layers), indexing="ij")
    keep = I ** 2 + J ** 2 <= radius_cells ** 2
    x0 = np.column_stack([I[keep], J[keep], K[keep]]).astype(float) * dx
    z_top = (layers - 1) * dx
    r = np.hypot(x0[:, 0], x0[:, 1])
    d = z_top - x0[:, 2]
    a = np.radians(alpha_deg)
    ring, depth = ring_cells * dx, depth_cells * dx
    dist = np.abs(r - ring - d / np.tan(a)) * np.sin(a)     # distance to the cone line in the r-d plane
    damage = rng.uniform(0.0, noise, len(r))
    damage[(dist <= shell * dx) & (d <= depth + 1e-12)] = 0.8
    damage[(r <= core_cells * dx) & (d <= 2 * dx + 1e-12)] = 1.0
    if spall:
        damage[d >= (layers - 1) * dx - 1e-12] = 0.9
    return x0, damage, {"alpha_deg": alpha_deg, "ring": ring, "depth": depth, "shell": shell * dx,
                        "dx": dx, "surface": z_top}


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


# ---------------------------------------------------------------------------------------------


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
    import h5py
    with h5py.File(args.file, "r") as h5:
        names = snapshot_names(h5)
    steps = [n[5:] for n in names] if args.step == "all" else [args.step]
    centre = tuple(float(v) for v in args.centre.split(",")) if args.centre else None
    fit_depth = tuple(float(v) for v in args.fit_depth.split(",")) if args.fit_depth else None
    results = []
    for step in steps:
        name, time, x0, dmg = read_snapshot(args.file, step)
        if len(dmg) == 0:
            print(f"{name}: no points")
            continue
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
        results.append(res)
    if args.json:
        Path(args.json).write_text(json.dumps(results if len(results) != 1 else results[0], indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
