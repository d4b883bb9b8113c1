"""The cone-crack measurement of a normal impact (tools/pdem_cone_crack.py, whose help says what
is measured and how): the damaged points connected to the impact site, their envelope per
lattice layer and the cone fitted to it; the table and the pictures of the tool; and a synthetic
lattice cylinder with a cone of known geometry for tests. Needs numpy (matplotlib to draw).
"""
import numpy as np

from .lattice import connected_to_seed, lattice_indices, lattice_spacing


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
    cluster = connected_to_seed(lattice_indices(x0, dx), damaged, seed)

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
