#!/usr/bin/env python3
"""Side-by-side table of the normal-impact case against the paper's Table 1, plus PNG plots.

usage: compare.py LOG [--png DIR] [--strict]
LOG is the log.lammps of in.normal_impact. Prints published | ours | difference with PASS/FAIL
against the tolerance stated in published.json; --strict exits 1 if any quantity fails.
"""
import argparse
import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tools"))     # the repository's tools/: the pdem package
from pdem.cases import normal_impact_rows, normal_impact_table1  # noqa: E402


def plot(rows, outdir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = [r[0] * 1e6 for r in rows]
    z0 = rows[0][1]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    axes[0].plot(t, [r[2] for r in rows])
    axes[0].set_ylabel("impactor v_z (m/s)")
    axes[1].plot(t, [(r[1] - z0) * 1e3 for r in rows])
    axes[1].set_ylabel("impactor displacement (mm)")
    axes[2].plot(t, [r[3] / 1e3 for r in rows])
    axes[2].set_ylabel("contact force (kN)")
    for ax in axes:
        ax.set_xlabel("time (us)")
        ax.grid(alpha=0.3)
    fig.suptitle("Normal impact on a simply supported steel plate (cf. Walayat et al. 2023, Fig. 3)")
    fig.tight_layout()
    png = Path(outdir) / "normal_impact_histories.png"
    fig.savefig(png, dpi=110)
    return png


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--png", help="folder for the plot of the histories")
    ap.add_argument("--strict", action="store_true")
    args = ap.parse_args()
    published = json.loads((HERE / "published.json").read_text())
    rows = normal_impact_rows(args.log)
    if not rows:
        sys.exit(f"compare: no thermo table in {args.log}")
    try:
        ours = normal_impact_table1(rows)
    except ValueError as err:
        sys.exit(f"compare: {err}")
    tol = published["tolerance_relative"]
    cols = published["columns"]
    print("== Normal impact on a simply supported steel plate: published (Table 1) | ours ==")
    print(f"{'quantity':<34}" + "".join(f"{c:>16}" for c in cols) + f"{'ours':>12}{'vs PD-DEM':>11}  verdict")
    failed = 0
    for key, q in published["quantities"].items():
        paper = q["values"][1]
        value = ours[key]
        diff = value / paper - 1.0
        verdict = "PASS" if abs(diff) <= tol else "FAIL"
        failed += verdict == "FAIL"
        print(f"{q['label']:<34}" + "".join(f"{v:>16g}" for v in q["values"]) +
              f"{value:>12.4g}{100 * diff:>+10.1f}%  {verdict}")
    print(f"contact time {ours['contact_time_us']:.1f} us" +
          ("" if ours["ended"] else " (still in contact at the end of the log)"))
    print(f"tolerance: {100 * tol:.0f}% of the paper's PD-DEM value ({published['tolerance_reason']})")
    print(f"source: {published['source']}")
    if args.png:
        print(f"plot: {plot(rows, args.png)}")
    return 1 if (args.strict and failed) else 0


if __name__ == "__main__":
    sys.exit(main())
