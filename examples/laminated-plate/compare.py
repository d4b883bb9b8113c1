#!/usr/bin/env python3
"""Simple against hybrid laminate (Walayat et al. 2023, section 4.4, Figs. 19-20): a side-by-side table.

usage: compare.py SIMPLE.h5 HYBRID.h5 [--png DIR] [--step last|S] [--threshold 0.5]
SIMPLE.h5 and HYBRID.h5 are the fix pdem/damage files of in.laminated_plate run with -var laminate
simple and hybrid. The last snapshot of each (the final state) is measured with
tools/pdem_damage_extent.py: the damaged zone (every point with damage > threshold; --connected:
only those connected to the impact), its
depth and width, per-ply damaged volume and mass, and the same after removing the top ply
(Fig. 20). Prints published | simple | hybrid | difference (hybrid - simple) | verdict for the
geometry and for every statement of the paper in published.json, with the rule and tolerance
stated there. Verdicts: PASS, FAIL, BOUND (both runs at the geometric bound of the measure, e.g.
both zones through the whole thickness: the paper's statement can be neither confirmed nor
refuted by that measure), or '-' for information. Exits 1 if any check FAILs.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tools"))     # the repository's tools/: the pdem package
from pdem import extent  # noqa: E402
from pdem.snapshots import read_snapshot  # noqa: E402


def ply_thicknesses(snap, dx):
    """Thickness of each ply (type), top ply first, from the layers it occupies."""
    out = []
    for t in sorted(np.unique(snap["type"]), key=lambda t: -snap["x0"][snap["type"] == t, 2].max()):
        z = snap["x0"][snap["type"] == t, 2]
        out.append((int(t), float(z.max() - z.min() + dx)))
    return out


def rim(snap, m):
    """Largest radial coordinate of the body (for the 'reaches the rim' bound)."""
    x0 = snap["x0"]
    return float(np.hypot(x0[:, 0] - m["centre"][0], x0[:, 1] - m["centre"][1]).max())


def verdict_difference(diff, quantum, both_bound):
    if both_bound:
        return "BOUND"
    return "PASS" if diff >= quantum * (1 - 1e-6) else "FAIL"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("simple")
    ap.add_argument("hybrid")
    ap.add_argument("--png", help="folder for the pictures")
    ap.add_argument("--step", default="last")
    ap.add_argument("--threshold", type=float, help="damage threshold (default: published.json's, 0.5)")
    ap.add_argument("--connected", action="store_true", help="measure only the damage connected to the impact "
                    "(pdem_damage_extent.py --connected)")
    args = ap.parse_args()
    pub = json.loads((HERE / "published.json").read_text())
    checks = pub["checks"]
    thr = args.threshold if args.threshold is not None else checks["threshold"]

    runs = {}
    for name, path, table in (("simple", args.simple, "table4"), ("hybrid", args.hybrid, "table5")):
        try:
            snap = read_snapshot(path, args.step)
        except (OSError, ValueError) as err:
            sys.exit(f"compare: {err}")
        rho = pub[table]["plies"]["rho_kg_m3"]
        m = extent.measure(snap, thr, rho=rho, connected=args.connected)
        top = extent.top_ply_type(snap)
        md = extent.measure(snap, thr, drop_types=[top], rho=rho, connected=args.connected)
        runs[name] = dict(snap=snap, m=m, drop=md, plies=ply_thicknesses(snap, m["spacing"]), rim=rim(snap, m))
    s, h = runs["simple"], runs["hybrid"]
    dx = s["m"]["spacing"]
    if abs(h["m"]["spacing"] - dx) > 1e-9 * dx:
        sys.exit(f"compare: the two runs have different spacings ({dx} and {h['m']['spacing']})")

    rows, failed = [], 0

    def row(label, published, a, b, fmt="{:.3f}", verdict="-", diff=True):
        nonlocal failed
        failed += verdict == "FAIL"
        d = (fmt.format(b - a) if isinstance(a, (int, float)) and isinstance(b, (int, float)) and diff else "")
        if d and not d.startswith("-"):
            d = "+" + d
        rows.append((label, published, fmt.format(a) if isinstance(a, (int, float)) else a,
                     fmt.format(b) if isinstance(b, (int, float)) else b, d, verdict))

    geo = pub["geometry"]
    gtol = checks["geometry_tolerance_relative"]

    def geo_verdict(value, ref):
        return "PASS" if abs(value / ref - 1) <= gtol else "FAIL"

    hs = s["m"]["top"] - (s["snap"]["x0"][:, 2].min() - 0.5 * dx)
    hh = h["m"]["top"] - (h["snap"]["x0"][:, 2].min() - 0.5 * dx)
    both_ok = lambda a, b, ref: "PASS" if geo_verdict(a, ref) == geo_verdict(b, ref) == "PASS" else "FAIL"  # noqa: E731
    row("thickness (mm)", f"{geo['thickness_mm']:g}", hs * 1e3, hh * 1e3,
        verdict=both_ok(hs * 1e3, hh * 1e3, geo["thickness_mm"]), diff=False)
    for k, ref in enumerate(geo["ply_thickness_mm"]):
        a, b = s["plies"][k][1] * 1e3, h["plies"][k][1] * 1e3
        row(f"ply {k + 1} thickness (mm)", f"{ref:g}", a, b, verdict=both_ok(a, b, ref), diff=False)
    row("diameter (mm) [info]", f"{geo['diameter_mm']:g}", 2 * (s["rim"] + 0.5 * dx) * 1e3,
        2 * (h["rim"] + 0.5 * dx) * 1e3, fmt="{:.2f}", diff=False)
    row("spacing dx (mm) [info]", f"{geo['spacing_mm']:g}", dx * 1e3, dx * 1e3, fmt="{:.4g}", diff=False)
    row("PD points [info]", f"{geo['points']}", s["m"]["points"], h["m"]["points"], fmt="{:d}", diff=False)
    row("time measured (us) [info]", "200 (end)", s["m"]["time"] * 1e6, h["m"]["time"] * 1e6, fmt="{:.1f}",
        diff=False)

    # Information: the measures themselves.
    ms, mh = s["m"], h["m"]
    row("depth (mm)", "-", ms["depth"] * 1e3, mh["depth"] * 1e3)
    row("section width (mm)", "-", ms["section_width"] * 1e3, mh["section_width"] * 1e3)
    row("radius (mm)", "-", ms["radius"] * 1e3, mh["radius"] * 1e3)
    row("damaged volume (mm^3)", "-", ms["volume"] * 1e9, mh["volume"] * 1e9, fmt="{:.1f}")
    row("damaged mass (g)", "-", ms["mass"] * 1e3, mh["mass"] * 1e3, fmt="{:.3f}")
    for k in range(4):
        ps, ph = (sorted(r["m"]["plies"], key=lambda p: -p["z_top"])[k] for r in (s, h))
        row(f"ply {k + 1}: volume mm^3 (share)", "-", f"{ps['volume'] * 1e9:.1f} ({100 * ps['share']:.1f}%)",
            f"{ph['volume'] * 1e9:.1f} ({100 * ph['share']:.1f}%)", diff=False)
        row(f"ply {k + 1}: radius (mm)", "-", ps["radius"] * 1e3, ph["radius"] * 1e3)
    ds, dh = s["drop"], h["drop"]
    row("no ply 1: volume of plies 2-4 (mm^3)", "-", ds["volume"] * 1e9, dh["volume"] * 1e9, fmt="{:.1f}")
    p2s, p2h = (next(p for p in r["drop"]["plies"] if np.isclose(p["z_top"], r["drop"]["top"])) for r in (s, h))
    row("no ply 1: ply-2 patch radius (mm)", "-", p2s["top_layer_radius"] * 1e3, p2h["top_layer_radius"] * 1e3)

    # The paper's statements (published.json, checks).
    by_id = {c["id"]: c for c in checks["list"]}
    top_s = next(p for p in ms["plies"] if np.isclose(p["z_top"], ms["top"]))
    top_h = next(p for p in mh["plies"] if np.isclose(p["z_top"], mh["top"]))
    row(by_id["damage_in_top_ply"]["short"], "yes", f"{top_s['damaged']} points", f"{top_h['damaged']} points",
        diff=False, verdict="PASS" if top_s["damaged"] > 0 and top_h["damaged"] > 0 else "FAIL")
    thick = min(hs, hh)
    both = ms["depth"] >= thick - 1e-6 * dx and mh["depth"] >= thick - 1e-6 * dx
    row(by_id["deeper"]["short"], "deeper", ms["depth"] * 1e3, mh["depth"] * 1e3,
        verdict=verdict_difference(mh["depth"] - ms["depth"], dx, both))
    span = 2 * min(s["rim"], h["rim"])
    both = ms["section_width"] >= span - 2 * dx and mh["section_width"] >= span - 2 * dx
    row(by_id["broader_section"]["short"], "broader", ms["section_width"] * 1e3, mh["section_width"] * 1e3,
        verdict=verdict_difference(mh["section_width"] - ms["section_width"], dx, both))
    both = min(ms["radius"], mh["radius"]) >= min(s["rim"], h["rim"]) - dx
    row(by_id["broader_3d"]["short"], "broader", ms["width"] * 1e3, mh["width"] * 1e3,
        verdict=verdict_difference(mh["width"] - ms["width"], dx, both))
    share_s = p2s["top_layer_damaged"] / p2s["top_layer_points"]
    share_h = p2h["top_layer_damaged"] / p2h["top_layer_points"]
    # Neither damaged: "more" is not shown (a ratio 0/0 must not pass as infinite).
    ratio = share_h / share_s if share_s > 0 else (float("inf") if share_h > 0 else float("nan"))
    rows.append((by_id["more_on_ply2"]["short"], "more (x >= 1.25)", f"{100 * share_s:.2f}%", f"{100 * share_h:.2f}%",
                 f"x{ratio:.3f}", "PASS" if ratio >= 1.25 else "FAIL"))
    failed += rows[-1][-1] == "FAIL"
    row(by_id["ply2_top_damaged"]["short"], "yes", f"{p2s['top_layer_damaged']} points",
        f"{p2h['top_layer_damaged']} points", diff=False,
        verdict="PASS" if p2s["top_layer_damaged"] > 0 and p2h["top_layer_damaged"] > 0 else "FAIL")

    wl = max(len(r[0]) for r in rows)
    print("== Laminated plates (Walayat et al. 2023, sec. 4.4, Figs. 19-20): simple vs hybrid ==")
    print(f"files: {Path(args.simple).name} (step {ms['step']}), {Path(args.hybrid).name} (step {mh['step']}); "
          f"damage > {thr:g}, {'points connected to the impact' if args.connected else 'every damaged point'}; dx = {dx * 1e3:.4g} mm")
    print(f"{'quantity':<{wl}}  {'published':>16}  {'simple':>18}  {'hybrid':>18}  {'difference':>11}  verdict")
    for label, published, a, b, d, v in rows:
        print(f"{label:<{wl}}  {published:>16}  {a:>18}  {b:>18}  {d:>11}  {v}")
    print("difference = hybrid - simple (or hybrid / simple, 'x'); the rules and the reasons for each tolerance are "
          "in published.json (checks); BOUND: both runs at the bound of the measure, so it cannot decide")
    print(f"source: {pub['source']}")
    if args.png:
        for png in pictures(runs, args.png):
            print(f"picture: {png}")
    return 1 if failed else 0


def pictures(runs, outdir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    # Fig. 19: the sections through the axis, by damage and by ply.
    fig, axes = plt.subplots(4, 1, figsize=(8, 11), constrained_layout=True)
    for k, name in enumerate(("simple", "hybrid")):
        r = runs[name]
        sc = extent.section_axes(r["snap"], r["m"], axes[2 * k:2 * k + 2], title=name)
    fig.colorbar(sc, ax=list(axes), label="damage", shrink=0.4)
    when = ", ".join(f"{name} t = {runs[name]['m']['time'] * 1e6:.1f} us" for name in ("simple", "hybrid"))
    fig.suptitle(f"Section through the impact axis, {when} (cf. Walayat et al. 2023, Fig. 19); dashed: "
                 "measured depth and radius", fontsize=9)
    paths.append(out / "laminated_sections.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    # Fig. 20: ply 2 seen from above after removing ply 1.
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4))
    for ax, name in zip(axes, ("simple", "hybrid")):
        r = runs[name]
        sc = extent.top_axes(r["snap"], r["drop"], ax, title=name)
    fig.colorbar(sc, ax=list(axes), label="damage", shrink=0.8)
    fig.suptitle("Top layer of ply 2 after removing ply 1 (cf. Fig. 20); dashed: damaged patch radius", fontsize=9)
    paths.append(out / "laminated_ply2_top.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    # Damage along the thickness: damaged share and radius of each layer of the zone.
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for name, style in (("simple", "-o"), ("hybrid", "-s")):
        r = runs[name]
        x0, zone, dx = r["snap"]["x0"], r["m"]["_zone"], r["m"]["spacing"]
        radial = np.hypot(x0[:, 0] - r["m"]["centre"][0], x0[:, 1] - r["m"]["centre"][1])
        layers = np.unique(np.round(x0[:, 2], 12))
        depth = (r["m"]["top"] - layers) * 1e3
        share = [zone[np.isclose(x0[:, 2], z, atol=1e-3 * dx)].mean() for z in layers]
        rad = [radial[zone & np.isclose(x0[:, 2], z, atol=1e-3 * dx)].max(initial=0.0) * 1e3 for z in layers]
        axes[0].plot(np.array(share) * 100, depth, style, ms=3, label=name)
        axes[1].plot(rad, depth, style, ms=3, label=name)
    for z in np.cumsum([2.5, 2.5, 5.0])[:3]:
        for ax in axes:
            ax.axhline(z, color="grey", lw=0.6, ls=":")
    axes[0].set_xlabel("damaged share of the layer (%)")
    axes[1].set_xlabel("largest radius of the zone in the layer (mm)")
    axes[0].set_ylabel("depth below the impact face (mm)")
    axes[0].invert_yaxis()
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("Damage along the thickness (dotted: ply interfaces)", fontsize=9)
    fig.tight_layout()
    paths.append(out / "laminated_profiles.png")
    fig.savefig(paths[-1], dpi=110)
    plt.close(fig)
    return paths


if __name__ == "__main__":
    sys.exit(main())
