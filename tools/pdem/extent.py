"""The damaged-zone measurement of tools/pdem_damage_extent.py (whose help says what is
measured): depth, width, the section through the impact axis and per-ply volume and mass of the
points above a damage threshold, and the tool's section and top-view pictures. Needs numpy
(matplotlib to draw).
"""
from pathlib import Path

import numpy as np

from .lattice import connected_to_seed, lattice_indices, lattice_spacing, nearest_layer


def measure(snap, threshold=0.5, drop_types=(), rho=None, centre=None, connected=False):
    """Damaged-zone measures of one snapshot (lengths in m). Returns a dict; see the module doc."""
    keep = ~np.isin(snap["type"], list(drop_types))
    if not keep.any():
        raise ValueError("no points left after dropping types " + ",".join(map(str, drop_types)))
    x0, types, damage = snap["x0"][keep], snap["type"][keep], snap["damage"][keep]
    dx = lattice_spacing(snap["x0"])
    cx, cy = centre if centre is not None else 0.5 * (x0[:, :2].min(axis=0) + x0[:, :2].max(axis=0))
    z_top = float(x0[:, 2].max()) + 0.5 * dx
    radial = np.hypot(x0[:, 0] - cx, x0[:, 1] - cy)
    damaged = damage > threshold
    zone = np.zeros_like(damaged)
    if damaged.any():
        dist = np.hypot(radial, x0[:, 2] - z_top)
        seed = np.zeros_like(damaged)
        seed[np.flatnonzero(damaged)[np.argmin(dist[damaged])]] = True
        zone = connected_to_seed(lattice_indices(x0, dx), damaged, seed) if connected else damaged.copy()
    volume = dx ** 3
    out = {
        "file": snap.get("file"), "step": snap.get("step"), "time": snap.get("time"),
        "threshold": threshold, "connected": bool(connected), "dropped_types": sorted(int(t) for t in drop_types), "spacing": dx,
        "centre": [float(cx), float(cy)], "top": z_top, "points": int(keep.sum()),
        "damaged_all": int(damaged.sum()), "damaged": int(zone.sum()),
        "depth": float(z_top - (x0[zone, 2].min() - 0.5 * dx)) if zone.any() else 0.0,
        "zone_top_depth": float(z_top - (x0[zone, 2].max() + 0.5 * dx)) if zone.any() else 0.0,
        "radius": float(radial[zone].max()) if zone.any() else 0.0,
        "volume": float(zone.sum() * volume), "plies": [],
    }
    out["width"] = 2.0 * out["radius"]
    # The paper's view (its Figs. 17-19): the section through the axis, plane y = the lattice layer
    # nearest the centre; its width is the span in x of the zone's points in that layer.
    plane = nearest_layer(x0[:, 1], cy)
    in_section = zone & (np.abs(x0[:, 1] - plane) <= 0.5 * dx)
    out["section_y"] = float(plane)
    out["section_width"] = float(np.ptp(x0[in_section, 0])) if in_section.any() else 0.0
    out["section_depth"] = float(z_top - (x0[in_section, 2].min() - 0.5 * dx)) if in_section.any() else 0.0
    mass = 0.0
    for t in np.unique(types):
        ply = types == t
        top_layer = ply & np.isclose(x0[:, 2], x0[ply, 2].max(), atol=1e-3 * dx)
        hit, hit_top = zone & ply, zone & top_layer
        entry = {
            "type": int(t), "points": int(ply.sum()), "damaged": int(hit.sum()),
            "share": float(hit.sum() / ply.sum()), "volume": float(hit.sum() * volume),
            "radius": float(radial[hit].max()) if hit.any() else 0.0,
            "top_layer_radius": float(radial[hit_top].max()) if hit_top.any() else 0.0,
            "top_layer_damaged": int(hit_top.sum()), "top_layer_points": int(top_layer.sum()),
            "z_top": float(x0[ply, 2].max() + 0.5 * dx), "z_bottom": float(x0[ply, 2].min() - 0.5 * dx),
        }
        if rho is not None:
            if t - 1 >= len(rho):
                raise ValueError(f"--rho gives {len(rho)} densities, the file has type {t}")
            entry["mass"] = entry["volume"] * rho[t - 1]
            mass += entry["mass"]
        out["plies"].append(entry)
    if rho is not None:
        out["mass"] = mass
    out["_zone"], out["_keep"] = zone, keep      # for the pictures; not written to JSON
    return out


def report(m, label=None):
    """The measures as a printed table (mm, mm^3, g)."""
    lines = []
    head = label or (m["file"] or "")
    lines.append(f"== damaged zone: {head}, step {m['step']}, t = {m['time'] * 1e6:.2f} us ==")
    kind = "connected to the impact" if m["connected"] else "all damaged points"
    lines.append(f"threshold damage > {m['threshold']:g} ({kind}); spacing {m['spacing'] * 1e3:.4g} mm; "
                 f"impact axis at x = {m['centre'][0] * 1e3:.3g} mm, y = {m['centre'][1] * 1e3:.3g} mm; "
                 f"top face z = {m['top'] * 1e3:.4g} mm" +
                 (f"; dropped type(s) {','.join(map(str, m['dropped_types']))}" if m["dropped_types"] else ""))
    starts = f" (the zone starts {m['zone_top_depth'] * 1e3:.3f} mm below the top face)" if m["zone_top_depth"] > 0 else ""
    lines.append(f"depth {m['depth'] * 1e3:.3f} mm{starts}   radius {m['radius'] * 1e3:.3f} mm   width {m['width'] * 1e3:.3f} mm   "
                 f"damaged points {m['damaged']} ({m['damaged_all']} above the threshold) of {m['points']}   "
                 f"volume {m['volume'] * 1e9:.1f} mm^3" + (f"   mass {m['mass'] * 1e3:.4g} g" if "mass" in m else ""))
    lines.append(f"section through the axis (y = {m['section_y'] * 1e3:.4g} mm): width {m['section_width'] * 1e3:.3f} mm, "
                 f"depth {m['section_depth'] * 1e3:.3f} mm")
    has_mass = "mass" in m
    lines.append(f"{'ply':>4}{'type':>6}{'z (mm)':>16}{'points':>9}{'damaged':>9}{'share':>8}{'volume mm3':>12}" +
                 (f"{'mass g':>10}" if has_mass else "") + f"{'radius mm':>11}{'top-layer r mm':>16}")
    for k, p in enumerate(sorted(m["plies"], key=lambda p: -p["z_top"]), start=1):
        lines.append(f"{k:>4}{p['type']:>6}{p['z_bottom'] * 1e3:>8.2f}-{p['z_top'] * 1e3:<7.2f}{p['points']:>9}"
                     f"{p['damaged']:>9}{100 * p['share']:>7.1f}%{p['volume'] * 1e9:>12.1f}" +
                     (f"{p['mass'] * 1e3:>10.4g}" if has_mass else "") +
                     f"{p['radius'] * 1e3:>11.3f}{p['top_layer_radius'] * 1e3:>16.3f}")
    return "\n".join(lines)


def _marker(ax, span, dx):
    """Marker area (pt^2) of a square about one lattice cell wide on an axes showing `span` of x."""
    width_pt = ax.get_position().width * ax.figure.get_figwidth() * 72.0
    return max(0.5, (0.9 * width_pt * dx / span) ** 2)


def section_axes(snap, m, axes, deformed=False, title=None):
    """Draw the cross-section through the impact axis (plane y = centre) on two axes: damage, ply."""
    import matplotlib.colors as mcolors
    keep, zone = m["_keep"], m["_zone"]
    x0, pos = snap["x0"][keep], (snap["x"] if deformed else snap["x0"])[keep]
    types, damage = snap["type"][keep], snap["damage"][keep]
    dx = m["spacing"]
    plane = nearest_layer(x0[:, 1], m["centre"][1])
    slab = np.abs(x0[:, 1] - plane) <= 0.5 * dx
    size = _marker(axes[0], np.ptp(x0[:, 0]) + dx, dx)
    sc = axes[0].scatter(pos[slab, 0] * 1e3, pos[slab, 2] * 1e3, c=damage[slab], cmap="turbo", vmin=0, vmax=1,
                         s=size, marker="s", linewidths=0)
    tlist = sorted(np.unique(snap["type"]))
    palette = ["#4c72b0", "#dd8452", "#55a868", "#8172b3", "#937860", "#da8bc3"]
    cmap = mcolors.ListedColormap([palette[k % len(palette)] for k in range(len(tlist))])
    norm = mcolors.BoundaryNorm(np.arange(len(tlist) + 1) - 0.5, len(tlist))
    ply_index = np.searchsorted(tlist, types[slab])
    axes[1].scatter(pos[slab, 0] * 1e3, pos[slab, 2] * 1e3, c=ply_index, cmap=cmap, norm=norm, s=size, marker="s",
                    linewidths=0)
    hit = slab & zone
    axes[1].scatter(pos[hit, 0] * 1e3, pos[hit, 2] * 1e3, c="black", s=0.35 * size, marker="s", linewidths=0)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x (mm)")
        ax.set_ylabel("z (mm)")
        ax.axhline((m["top"] - m["depth"]) * 1e3, color="grey", lw=0.6, ls="--")
        for r in (-m["radius"], m["radius"]):
            ax.axvline((m["centre"][0] + r) * 1e3, color="grey", lw=0.6, ls="--")
    axes[0].set_title((title + ": " if title else "") + "damage" + (" (deformed)" if deformed else ""), fontsize=9)
    axes[1].set_title((title + ": " if title else "") + f"plies (type {', '.join(map(str, tlist))}), "
                      f"black = damage > {m['threshold']:g}", fontsize=9)
    return sc


def top_axes(snap, m, ax, title=None):
    """Draw the top layer of what is left (after --drop-*, the paper's Fig. 20 view), by damage."""
    keep = m["_keep"]
    x0, damage = snap["x0"][keep], snap["damage"][keep]
    dx = m["spacing"]
    top = np.isclose(x0[:, 2], x0[:, 2].max(), atol=1e-3 * dx)
    size = _marker(ax, np.ptp(x0[:, 0]) + dx, dx)
    sc = ax.scatter(x0[top, 0] * 1e3, x0[top, 1] * 1e3, c=damage[top], cmap="turbo", vmin=0, vmax=1, s=size,
                    marker="s", linewidths=0)
    ply = next((p for p in m["plies"] if np.isclose(p["z_top"], m["top"])), None)
    if ply and ply["top_layer_radius"] > 0:
        from matplotlib.patches import Circle
        ax.add_patch(Circle((m["centre"][0] * 1e3, m["centre"][1] * 1e3), ply["top_layer_radius"] * 1e3, fill=False,
                            color="white", lw=0.8, ls="--"))
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    dropped = f" after removing type {','.join(map(str, m['dropped_types']))}" if m["dropped_types"] else ""
    if title:
        ax.set_title(f"{title}: top face z = {m['top'] * 1e3:.2f} mm", fontsize=9)
    else:
        ax.set_title(f"top layer{dropped}, z = {m['top'] * 1e3:.2f} mm", fontsize=9)
    return sc


def pictures(snap, m, outdir, deformed=False):
    """Write <stem>_section.png (damage and plies through the axis) and <stem>_top.png; return the paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    stem = Path(m["file"] or "snapshot").stem + (f"_drop{''.join(map(str, m['dropped_types']))}"
                                                 if m["dropped_types"] else "")
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.2))
    sc = section_axes(snap, m, axes, deformed)
    fig.colorbar(sc, ax=axes[0], label="damage", shrink=0.8)
    fig.suptitle(f"{Path(m['file'] or '').name} step {m['step']}, t = {m['time'] * 1e6:.1f} us: depth "
                 f"{m['depth'] * 1e3:.2f} mm, width {m['width'] * 1e3:.2f} mm", fontsize=10)
    fig.tight_layout()
    section = out / f"{stem}_section.png"
    fig.savefig(section, dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5.2, 4.4))
    sc = top_axes(snap, m, ax)
    fig.colorbar(sc, ax=ax, label="damage")
    fig.tight_layout()
    top = out / f"{stem}_top.png"
    fig.savefig(top, dpi=120)
    plt.close(fig)
    return [section, top]


def top_ply_type(snap):
    """The type of the highest points (the top ply)."""
    return int(snap["type"][np.argmax(snap["x0"][:, 2])])
