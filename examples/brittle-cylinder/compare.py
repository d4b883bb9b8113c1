#!/usr/bin/env python3
"""Side-by-side table of the brittle-cylinder case (Walayat et al. 2023, section 4.3) against the
paper, Hertz theory and the quasi-static Hertzian cone, with PASS/FAIL, plus PNG pictures.

usage: compare.py RUN [RUN ...] [--time T | --last] [--png DIR] [--log NAME]
Each RUN is the folder of one run of in.brittle_cylinder (-var outdir RUN -log RUN/log.lammps):
it holds log.lammps, brittle_cylinder.h5 (the snapshots) and brittle_cylinder_final.h5 (the last
state); a run continued from a restart file (-var from a|b) logs to log.lammps.2, .3, ... The
cone is measured by tools/pdem_cone_crack.py before the waves reflected by the far faces come
back (published.json 'measure_at'), or on the snapshot nearest --time T (seconds), or on the
last state (--last). With runs at several speeds, the trend 'damage more localised at
higher speed' is checked too. Tolerances and their reasons are in published.json.
Exit status: 1 if any checked row fails, 0 otherwise.
"""
import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tools"))     # the repository's tools/: the pdem package
from pdem import cases, cone, logs  # noqa: E402
from pdem.snapshots import iter_snapshots, read_snapshot, snapshot_times  # noqa: E402


def thermo_rows(log):
    """(time, fz) of every thermo line of the log's runs and of its continuations from restart
    files (LOG.2, LOG.3, ...), whose rows replace the steps they repeat."""
    return logs.continued_rows(log, ("Time", "fz"))


def hertz(p, v):
    """Elastic Hertz impact of the sphere on the glass half-space (published.json 'theory.hertz')."""
    e1, n1, e2, n2 = 205e9, 0.3, p["E"], 0.25
    estar = 1.0 / ((1 - n1 ** 2) / e1 + (1 - n2 ** 2) / e2)
    r = p["R"]
    m = 7945.015 * 4.0 / 3.0 * math.pi * r ** 3
    dmax = (15 * m * v * v / (16 * estar * math.sqrt(r))) ** 0.4
    fmax = 4.0 / 3.0 * estar * math.sqrt(r) * dmax ** 1.5
    return {"D_max": dmax, "F_max": fmax, "a_max": math.sqrt(r * dmax), "t_c": 2.9433 * dmax / v}


def localisation(x0, damage, centre, radius):
    """Share of the total damage within `radius` of the first contact point (published.json 'trend')."""
    total = float(damage.sum())
    if total <= 0.0:
        return 0.0
    near = np.linalg.norm(x0 - np.asarray(centre), axis=1) <= radius
    return float(damage[near].sum()) / total


def mirror_plane_split(x0, damage, threshold, p):
    """Points damaged above `threshold` in the far half of the cylinder (the half away from the
    impact), on the mirror planes x = 0 and y = 0 through the axis, and elsewhere (the diagonal
    mirror planes x = +-y count as elsewhere). The set-up and the lattice are mirror-symmetric
    about both planes; a crack that the far-face reflections open there runs along a plane of
    points (each losing bonds to both sides), and the section y = 0 lies in it: the split says
    how much of what that section shows is such a crack."""
    far = (x0[:, 2] < 0.5 * p["ztop"]) & (damage > threshold)
    on = far & ((np.abs(x0[:, 0]) < 0.25 * p["dx"]) | (np.abs(x0[:, 1]) < 0.25 * p["dx"]))
    return int(on.sum()), int((far & ~on).sum())


def sections_over_time(run, p, png, panels=6, angle_deg=0.0):
    """The paper's Figs. 10-11: damage in a section through the axis at `panels` times: the plane
    y = 0 (angle 0), or the plane turned by `angle_deg` about the axis (the points within dx/2
    of it, placed at their distance along it), off the mirror planes x = 0, y = 0 and x = +-y."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    series = run / "brittle_cylinder.h5"
    names = [n for n, _ in snapshot_times(series)]
    pick = [names[int(round(k))] for k in np.linspace(0, len(names) - 1, min(panels, len(names)))]
    cols = 3
    rows = int(math.ceil(len(pick) / cols))
    aspect = p["thick"] / p["diam"]
    fig, axes = plt.subplots(rows, cols, figsize=(4.0 * cols + 1.0, (4.0 * aspect + 0.8) * rows + 0.5),
                             squeeze=False, layout="constrained")
    dx = p["dx"]
    for ax, snap, letter in zip(axes.flat, iter_snapshots(series, pick, ("x0", "x", "damage")), "abcdefghi"):
        x0, x, dmg = snap["x0"], snap["x"], snap["damage"]
        co, si = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
        slab = np.abs(-si * x0[:, 0] + co * x0[:, 1]) <= 0.5 * dx
        along = co * x[slab, 0] + si * x[slab, 1]
        sc = ax.scatter(along * 1e3, x[slab, 2] * 1e3, c=dmg[slab], s=2.5, cmap="turbo", vmin=0, vmax=1, lw=0)
        ax.set_aspect("equal")
        if not slab.any():
            # A run with -var dmin writes damaged points only: none yet. Show the empty section.
            ax.set_xlim(-0.5e3 * p["diam"], 0.5e3 * p["diam"])
            ax.set_ylim(0.0, 1e3 * p["thick"])
            ax.text(0.5, 0.5, "no damaged point in this section", transform=ax.transAxes, ha="center",
                    va="center", fontsize=8)
        ax.set_title(f"({letter}) t = {snap['time'] * 1e6:.1f} us", fontsize=9)
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(pick):]:
        ax.axis("off")
    fig.colorbar(sc, ax=axes, shrink=0.9, label="damage")
    plane = "y = 0 (x, z in mm)" if angle_deg == 0.0 else \
        f"at {angle_deg:g} deg to y = 0, points within dx/2 (distance along it, z in mm)"
    fig.suptitle(f"brittle cylinder, {p['speed']:g} m/s: damage in the section {plane}; cf. paper Figs. 10-11",
                 fontsize=10)
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def trend_plot(rows, png):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = [r["speed"] for r in rows]
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4))
    axes[0].plot(v, [r["L"] for r in rows], "o-")
    axes[0].set_ylabel("share of damage within R of impact")
    axes[1].plot(v, [r["alpha"] if r["alpha"] is not None else np.nan for r in rows], "o-", label="ours")
    axes[1].axhline(22.0, color="k", ls="--", label="quasi-static Hertzian cone (22 deg)")
    axes[1].set_ylabel("cone angle to the surface (deg)")
    axes[1].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("impact speed (m/s)")
        ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    plt.close(fig)
    return png


def fmt(x, spec=".3g"):
    return "-" if x is None else format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", type=Path)
    ap.add_argument("--time", type=float, help="measure the snapshot nearest this time (s)")
    ap.add_argument("--last", action="store_true", help="measure the last state of the run")
    ap.add_argument("--png", type=Path, help="folder for the pictures")
    ap.add_argument("--log", default="log.lammps", help="name of the log file in each run folder")
    args = ap.parse_args()
    published = json.loads((HERE / "published.json").read_text())
    checks = published["checks"]
    thr = checks["cone_threshold"]
    cone_rule = checks["per_speed"][0]
    if args.png:
        args.png.mkdir(parents=True, exist_ok=True)

    failed = 0
    summary = []
    for run in args.runs:
        try:
            p = cases.brittle_parameters(run / args.log)
            h5, step, rule = cases.brittle_pick_snapshot(run, p, args.time, args.last, checks["measure_factor"])
            snap = read_snapshot(h5, step, ("x0", "damage"))
        except (OSError, ValueError) as err:
            sys.exit(f"compare: {err}")
        v = p["speed"]
        h = hertz(p, v)
        name, time, x0, dmg = snap["name"], snap["time"], snap["x0"], snap["damage"]
        res = cone.measure(x0, dmg, threshold=thr, centre=(0.0, 0.0), surface=p["ztop"], spacing=p["dx"],
                           seed_radius=p["R"])
        c = res["cone"]
        L = localisation(x0, dmg, (0.0, 0.0, p["ztop"]), p["R"])
        fz = [f for tt, f in thermo_rows(run / args.log) if tt <= time * (1 + 1e-9)]
        fpeak = max(fz) if fz else None
        dx = p["dx"]
        print(f"== brittle cylinder, {v:g} m/s: {h5.name} {name}, t = {time * 1e6:.2f} us; dx {dx * 1e3:g} mm, "
              f"cylinder {p['diam'] * 1e3:g} x {p['thick'] * 1e3:g} mm, {int(p['points'])} points, alpha {p['alpha']} ==")
        print(f"measured: {rule} (t_refl = min(2 h, d) / c_P = {cases.brittle_reflection_time(p) * 1e6:.2f} us)")
        print(f"{'quantity':<44}{'published / theory':>26}{'ours':>12}{'difference':>12}  verdict")
        # Cone forms.
        ok = (c is not None and c["flaring"] and c["r_squared"] >= cone_rule["min_r_squared"]
              and c["fit_layers"] >= cone_rule["min_fit_layers"]
              and res["depth"] >= cone_rule["min_depth_spacings"] * dx - 1e-12)
        failed += not ok
        detail = (f"damage in {len(res['layers'])} layer(s), too few to fit" if c is None else
                  f"{'flares' if c['flaring'] else 'narrows'}, R^2 {c['r_squared']:.2f}, {c['fit_layers']} layers, "
                  f"{res['depth'] / dx:.0f} dx deep")
        print(f"{'cone crack forms (Figs. 13-15)':<44}{'yes':>26}{'yes' if ok else 'no':>12}{'':>12}  {'PASS' if ok else 'FAIL'}")
        print(f"{'':<4}cone: {detail}; needs: flares, R^2 >= {cone_rule['min_r_squared']}, "
              f">= {cone_rule['min_fit_layers']} layers, >= {cone_rule['min_depth_spacings']} dx deep")
        alpha = c["angle_to_surface_deg"] if c else None
        theta = c["half_apex_angle_from_axis_deg"] if c else None
        qs = published["theory"]["quasi_static_cone"]
        print(f"{'cone angle to the surface (deg)':<44}{'quasi-static ' + format(qs['angle_to_surface_deg'], 'g'):>26}"
              f"{fmt(alpha, '.1f'):>12}{(fmt(alpha - qs['angle_to_surface_deg'], '+.1f') if alpha is not None else '-'):>12}"
              f"  (not checked)")
        print(f"{'half-apex angle from the load axis (deg)':<44}"
              f"{'quasi-static ' + format(qs['half_apex_angle_from_axis_deg'], 'g'):>26}{fmt(theta, '.1f'):>12}"
              f"{(fmt(theta - qs['half_apex_angle_from_axis_deg'], '+.1f') if theta is not None else '-'):>12}  (not checked)")
        rr = res.get("ring_radius")
        print(f"{'ring radius at the surface (mm)':<44}{'Hertz a_max ' + format(h['a_max'] * 1e3, '.3g'):>26}"
              f"{fmt(rr * 1e3 if rr else None):>12}{(('x' + format(rr / h['a_max'], '.2f')) if rr else '-'):>12}  (not checked)")
        print(f"{'cone depth below the surface (mm)':<44}{'-':>26}{fmt(res.get('depth', 0) * 1e3):>12}{'':>12}  (info)")
        print(f"{'damaged volume, damage > ' + format(thr, 'g') + ' (mm^3)':<44}{'-':>26}"
              f"{res['damaged_volume'] * 1e9:>12.4g}{'':>12}  (info)")
        on, off = mirror_plane_split(x0, dmg, thr, p)
        print(f"{'far half > ' + format(thr, 'g') + ', on planes x=0, y=0 / off':<44}{'-':>26}"
              f"{' ' + str(on) + ' / ' + str(off):>12}{'':>12}  (info: points)")
        print(f"{'share of damage within R of impact':<44}{'-':>26}{L:>12.3f}{'':>12}  (trend below)")
        print(f"{'peak contact force until then (kN)':<44}{'Hertz F_max ' + format(h['F_max'] / 1e3, '.4g'):>26}"
              f"{fmt(fpeak / 1e3 if fpeak is not None else None, '.4g'):>12}"
              f"{(format(100 * (fpeak / h['F_max'] - 1), '+.0f') + '%') if fpeak else '-':>12}  (info: t/t_c = {time / h['t_c']:.2f})")
        if args.png:
            tag = f"{int(v)}ms"
            print(f"picture: {cone.plot_section(res, x0, dmg, args.png / f'cone_{tag}.png', f'{v:g} m/s, t = {time * 1e6:.2f} us, damage > {thr:g}')}")
            print(f"picture: {cone.plot_3d(res, x0, dmg, args.png / f'damage3d_{tag}.png', f'{v:g} m/s, t = {time * 1e6:.2f} us, points with damage > {thr:g}')}")
            if (run / "brittle_cylinder.h5").exists():
                print(f"picture: {sections_over_time(run, p, args.png / f'sections_{tag}.png')}")
                print(f"picture: {sections_over_time(run, p, args.png / f'sections_{tag}_22deg.png', angle_deg=22.5)}")
        summary.append({"speed": v, "time": time, "L": L, "alpha": alpha})
        print()

    speeds = sorted({r["speed"] for r in summary})
    if len(speeds) >= 2:
        rows = sorted(summary, key=lambda r: r["speed"])
        times = [r["time"] for r in rows]
        tr = checks["trend"]
        ok = all(b["L"] > a["L"] for a, b in zip(rows, rows[1:]))
        failed += not ok
        seq = ", ".join(f"{r['speed']:g} m/s: {r['L']:.3f}" for r in rows)
        print(f"== trend: {tr['label']} (L) ==")
        print(f"{'damage more localised at higher speed':<44}{'L increases with speed':>26}{'yes' if ok else 'no':>12}"
              f"{'':>12}  {'PASS' if ok else 'FAIL'}")
        print(f"    L: {seq}")
        if max(times) - min(times) > 0.05 * max(times):
            print(f"warning: the runs were measured at different times ({', '.join(f'{t * 1e6:.1f}' for t in times)} us)")
        if args.png:
            print(f"picture: {trend_plot(rows, args.png / 'trend.png')}")
    print(f"source: {published['source']}")
    print(f"quasi-static cone: {published['theory']['quasi_static_cone']['source']}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
