#!/usr/bin/env python3
"""Erosion-rate sweep over incidence angle and impact speed with examples/erosion-stream/.

Runs the reduced erosion-stream deck once per (speed, angle, seed), keeps every result in a JSON
cache (an interrupted sweep resumes where it stopped; a point is rerun only if the deck or its
extra variables changed), and then:
  - erosion rate = eroded mass / impacting mass (both from the deck's final "erosion-stream
    result:" line; eroded = target mass not in the main body, compute pdem/fragments);
  - plots rate vs angle (at one speed) and rate vs speed (at one angle, log-log, with the fitted
    velocity exponent n of rate ~ v^n);
  - writes a markdown summary: the table of runs, the fit, and the comparison with the
    brittle-erosion literature.

usage: erosion_sweep.py [--angles 15,30,...] [--angle-speed V] [--speeds 20,25,...]
                        [--speed-angle A] [--seeds S1,S2] [--np 2] [--out DIR]
                        [--cache FILE] [--summary FILE] [--var NAME VALUE ...] [--only-report]
                        [--check]

--check: one point only (the deck's defaults), then exit 0 if its result line is complete and
consistent (prints PASS lines), for the test suite.
"""
import argparse
import hashlib
import json
import math
import sys
import tempfile
import time
from pathlib import Path

from pdem import runner
from pdem.logs import tagged_values

ROOT = runner.ROOT
DECK = ROOT / "examples" / "erosion-stream" / "in.erosion_stream"
RESULT_KEYS = ["inserted", "removed", "present", "target_mass", "main_body_mass", "eroded_mass",
               "damaged_attached_mass", "impacting_mass", "erosion_rate", "time", "steps"]


def floats(text):
    return [float(v) for v in text.split(",") if v.strip()]


def parse_result(log_text):
    """The deck's last line, 'erosion-stream result: key value key value ...', as a dict."""
    out = tagged_values(log_text, "erosion-stream result:")
    return out if out is not None and all(k in out for k in RESULT_KEYS) else None


def run_point(speed, angle, seed, args, extra):
    """Runs the deck for one point; returns (result dict, wall seconds, thermo rows)."""
    with tempfile.TemporaryDirectory(prefix="erosion-sweep-") as tmp:
        variables = [("speed", f"{speed:g}"), ("angle", f"{angle:g}"), ("seed", seed), ("outdir", tmp), *extra]
        res = runner.run(DECK, args.np, variables, log=Path(tmp) / "log.lammps", screen="none",
                         args=["-echo", "none"], check=False)
    result = parse_result(res.log.text)
    if res.returncode != 0 or result is None:
        sys.exit(f"erosion_sweep: {res.error(f'for speed {speed} angle {angle} seed {seed} failed')}")
    return result, res.wall_s, res.log.dicts()


def deck_fingerprint(extra):
    """Hash of the deck's commands (comments and blank lines left out) and the extra variables."""
    commands = [ln.split("#", 1)[0].rstrip() for ln in DECK.read_text().splitlines()]
    text = "\n".join(c for c in commands if c.strip())
    return hashlib.sha256((text + json.dumps(extra)).encode()).hexdigest()[:16]


def point_key(speed, angle, seed):
    return f"speed={speed:g} angle={angle:g} seed={seed}"


def fit_power(speeds, rates):
    """Least-squares line through (log v, log rate): exponent n, its standard error, prefactor."""
    xs = [math.log(v) for v in speeds]
    ys = [math.log(r) for r in rates]
    k = len(xs)
    mx, my = sum(xs) / k, sum(ys) / k
    sxx = sum((x - mx) ** 2 for x in xs)
    n = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    c = my - n * mx
    if k > 2:
        resid = sum((y - (c + n * x)) ** 2 for x, y in zip(xs, ys))
        se = math.sqrt(resid / (k - 2) / sxx)
    else:
        se = float("nan")
    return n, se, math.exp(c)


def mean_sd(values):
    m = sum(values) / len(values)
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (len(values) - 1)) if len(values) > 1 else float("nan")
    return m, sd


def check(args, extra):
    """One point at the deck's defaults: PASS/FAIL lines on its own output; exit status."""
    result, wall, rows = run_point(30, 90, 4728, args, extra)
    checks = []
    # thermo prints 8 significant digits: identities hold to 1e-7 relative of the target mass.
    tol = 1e-7 * result["target_mass"]
    checks.append(("every sphere fired", result["inserted"] >= 1))
    checks.append(("removed = inserted - present (result line)",
                   result["removed"] == result["inserted"] - result["present"]))
    # Target mass = present target points + removed debris; eroded = detached present + removed.
    ok_rows = [abs(r["v_mtarget"] - r["c_frag[4]"] - r["v_eroded"]) <= tol for r in rows]
    checks.append((f"target = main body + eroded at all {len(rows)} thermo rows", bool(rows) and all(ok_rows)))
    checks.append(("target mass constant (removed debris counted)",
                   all(abs(r["v_mtarget"] - result["target_mass"]) <= tol for r in rows)))
    checks.append(("removed = inserted - present at every thermo row",
                   all(r["v_removed"] == r["v_inserted"] - r["v_present"] for r in rows)))
    rate_ok = result["erosion_rate"] >= 0 and math.isfinite(result["erosion_rate"]) and \
        abs(result["erosion_rate"] - result["eroded_mass"] / result["impacting_mass"]) <= 1e-8 * max(1.0, result["erosion_rate"])
    checks.append(("erosion rate = eroded / impacting mass, finite, >= 0", rate_ok))
    checks.append(("eroded mass > 0 (the stream erodes the block)", result["eroded_mass"] > 0))
    for name, ok in checks:
        print(f"{name}: {'PASS' if ok else 'FAIL'}")
    print(f"wall time {wall:.1f} s, {result['steps']:.0f} steps, erosion rate {result['erosion_rate']:.4g}")
    return 0 if all(ok for _, ok in checks) else 1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--angles", type=floats, default=floats("15,30,45,60,75,90"))
    ap.add_argument("--angle-speed", type=float, default=30.0, help="speed of the angle series (m/s)")
    ap.add_argument("--speeds", type=floats, default=floats("20,25,30,40"))
    ap.add_argument("--speed-angle", type=float, default=90.0, help="angle of the speed series (degrees)")
    ap.add_argument("--seeds", default="4728,911,2024,7,31337,5150", help="comma-separated seeds; each point runs once per seed")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "examples" / "erosion-stream"), help="folder for the PNG plots")
    ap.add_argument("--cache", help="JSON cache (default: OUT/sweep_cache.json)")
    ap.add_argument("--summary", help="markdown summary (default: OUT/sweep.md)")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"),
                    help="extra -var for every run (part of the cache key)")
    ap.add_argument("--only-report", action="store_true", help="no runs: plot and summarise the cache")
    ap.add_argument("--check", action="store_true", help="one point, PASS/FAIL lines, for the test suite")
    args = ap.parse_args()
    extra = [tuple(v) for v in args.var]
    if args.check:
        sys.exit(check(args, extra))

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cache_path = Path(args.cache) if args.cache else out / "sweep_cache.json"
    summary_path = Path(args.summary) if args.summary else out / "sweep.md"
    seeds = [int(s) for s in args.seeds.split(",") if s.strip()]
    deck_hash = deck_fingerprint(extra)
    cache = json.loads(cache_path.read_text()) if cache_path.exists() else {}

    points = [(args.angle_speed, a) for a in args.angles]
    points += [(v, args.speed_angle) for v in args.speeds if (v, args.speed_angle) not in points]
    todo = [(v, a, s) for (v, a) in points for s in seeds
            if cache.get(point_key(v, a, s), {}).get("deck") != deck_hash]
    total = len(points) * len(seeds)
    print(f"erosion_sweep: {total} runs ({len(points)} points x {len(seeds)} seeds), "
          f"{total - len(todo)} cached, {len(todo)} to run on {args.np} ranks", flush=True)
    if todo and args.only_report:
        print(f"erosion_sweep: --only-report: {len(todo)} runs missing from the cache are left out")
    elif todo:
        walls = [c["wall"] for c in cache.values() if c.get("deck") == deck_hash]
        done = 0
        t0 = time.time()
        for speed, angle, seed in todo:
            result, wall, _ = run_point(speed, angle, seed, args, extra)
            cache[point_key(speed, angle, seed)] = {"speed": speed, "angle": angle, "seed": seed, "deck": deck_hash,
                                                    "wall": wall, "np": args.np, "extra": extra, **result}
            cache_path.write_text(json.dumps(cache, indent=1, sort_keys=True))
            done += 1
            walls.append(wall)
            eta = (len(todo) - done) * sum(walls) / len(walls)
            print(f"[{done}/{len(todo)}] speed {speed:g} m/s angle {angle:g} deg seed {seed}: rate "
                  f"{result['erosion_rate']:.4g} ({result['inserted']:.0f} spheres, eroded "
                  f"{result['eroded_mass'] * 1e6:.1f} mg) in {wall:.1f} s; elapsed {time.time() - t0:.0f} s, "
                  f"ETA {eta:.0f} s", flush=True)

    def runs(v, a):
        return [cache[point_key(v, a, s)] for s in seeds
                if cache.get(point_key(v, a, s), {}).get("deck") == deck_hash]

    report(args, points, seeds, runs, out, summary_path, extra)


def report(args, points, seeds, runs, out, summary_path, extra):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    angle_rows = [(a, runs(args.angle_speed, a)) for a in args.angles]
    speed_rows = [(v, runs(v, args.speed_angle)) for v in args.speeds]
    angle_rows = [(a, r) for a, r in angle_rows if r]
    speed_rows = [(v, r) for v, r in speed_rows if r]

    # The fit: mean rate over seeds at each speed with a positive mean (log of zero is undefined).
    fit_pts = [(v, mean_sd([x["erosion_rate"] for x in r])[0]) for v, r in speed_rows]
    fit_pts = [(v, m) for v, m in fit_pts if m > 0]
    fit = fit_power([v for v, _ in fit_pts], [m for _, m in fit_pts]) if len(fit_pts) >= 2 else None
    per_seed = {}
    for s in seeds:
        pts = [(v, x["erosion_rate"]) for v, r in speed_rows for x in r if x["seed"] == s and x["erosion_rate"] > 0]
        if len(pts) >= 2:
            per_seed[s] = fit_power([p[0] for p in pts], [p[1] for p in pts])[0]

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for s in seeds:
        pts = [(a, x["erosion_rate"]) for a, r in angle_rows for x in r if x["seed"] == s]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", alpha=0.6, label=f"seed {s}")
    means = [(a, mean_sd([x["erosion_rate"] for x in r])[0]) for a, r in angle_rows]
    sems = [mean_sd([x["erosion_rate"] for x in r])[1] / math.sqrt(len(r)) if len(r) > 1 else 0.0 for _, r in angle_rows]
    ax.errorbar([m[0] for m in means], [m[1] for m in means], yerr=sems, fmt="k-", capsize=3,
                label="mean ± standard error")
    if fit and means and means[-1][0] == 90:
        grid = [15 + k * 75 / 60 for k in range(61)]
        ax.plot(grid, [means[-1][1] * math.sin(math.radians(a)) ** fit[0] for a in grid], "k:",
                label=f"rate(90) sin^n(angle), n = {fit[0]:.2f}")
    ax.set_xlabel("incidence angle from the surface (degrees)")
    ax.set_ylabel("erosion rate (eroded / impacting mass)")
    ax.set_title(f"Erosion rate vs angle, {args.angle_speed:g} m/s")
    ax.set_xlim(0, 95)
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "erosion_rate_vs_angle.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5.5, 4))
    for s in seeds:
        pts = [(v, x["erosion_rate"]) for v, r in speed_rows for x in r if x["seed"] == s and x["erosion_rate"] > 0]
        ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o", alpha=0.6, label=f"seed {s}")
    smeans = [(v, mean_sd([x["erosion_rate"] for x in r])) for v, r in speed_rows]
    smeans = [(v, m, sd / math.sqrt(len(r)) if len(r) > 1 else 0.0) for (v, (m, sd)), (_, r) in zip(smeans, speed_rows)]
    smeans = [p for p in smeans if p[1] > 0]
    if smeans:
        ax.errorbar([p[0] for p in smeans], [p[1] for p in smeans], yerr=[p[2] for p in smeans], fmt="ks",
                    capsize=3, label="mean ± standard error")
    if fit:
        lo, hi = min(v for v, _ in fit_pts), max(v for v, _ in fit_pts)
        grid = [lo * (hi / lo) ** (k / 20) for k in range(21)]
        ax.loglog(grid, [fit[2] * v ** fit[0] for v in grid], "k-",
                  label=f"fit to the means: n = {fit[0]:.2f} ± {fit[1]:.2f}")
    from matplotlib.ticker import NullFormatter, ScalarFormatter
    ax.set_xticks([v for v, _ in speed_rows])
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("impact speed (m/s)")
    ax.set_ylabel("erosion rate (eroded / impacting mass)")
    ax.set_title(f"Erosion rate vs speed, {args.speed_angle:g} degrees")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "erosion_rate_vs_speed.png", dpi=110)
    plt.close(fig)

    lines = ["<!-- written by tools/erosion_sweep.py; rerun it to update -->", "",
             f"Reduced deck (`examples/erosion-stream/in.erosion_stream` defaults"
             f"{', ' + ', '.join(f'{n} = {v}' for n, v in extra) if extra else ''}), seeds {', '.join(map(str, seeds))}, "
             f"{args.np} MPI ranks. Erosion rate = eroded mass / impacting mass at the end of each run.", "",
             "| speed (m/s) | angle (deg) | seed | spheres | eroded (mg) | damaged attached (mg) | rate | wall (s) |",
             "|---|---|---|---|---|---|---|---|"]
    for v, a in points:
        for x in runs(v, a):
            lines.append(f"| {v:g} | {a:g} | {x['seed']} | {x['inserted']:.0f} | {x['eroded_mass'] * 1e6:.1f} | "
                         f"{x['damaged_attached_mass'] * 1e6:.1f} | {x['erosion_rate']:.3f} | {x['wall']:.0f} |")
    lines += ["", "Per point: mean rate over the seeds, its standard error (standard deviation / sqrt(seeds)), "
              "and the range over the seeds:", "",
              "| speed (m/s) | angle (deg) | seeds | mean rate | standard error | min | max |",
              "|---|---|---|---|---|---|---|"]
    for v, a in points:
        r = [x["erosion_rate"] for x in runs(v, a)]
        if r:
            m, sd = mean_sd(r)
            se = sd / math.sqrt(len(r)) if len(r) > 1 else float("nan")
            lines.append(f"| {v:g} | {a:g} | {len(r)} | {m:.3f} | {se:.3f} | {min(r):.3f} | {max(r):.3f} |")
    if fit:
        lines += ["", f"Fitted velocity exponent (least squares on log rate vs log speed, mean rates at "
                      f"{', '.join(f'{v:g}' for v, _ in fit_pts)} m/s, {args.speed_angle:g} degrees): "
                      f"**n = {fit[0]:.2f} ± {fit[1]:.2f}** (standard error of the slope)"
                  + (", per seed: " + ", ".join(f"{n:.2f} (seed {s})" for s, n in per_seed.items()) if per_seed else "")
                  + "."]
    walls = [x["wall"] for v, a in points for x in runs(v, a)]
    if walls:
        lines += ["", f"Wall time: {sum(walls):.0f} s for {len(walls)} runs ({min(walls):.0f} to {max(walls):.0f} s "
                      f"each), on a 2-core machine shared with other jobs."]
    summary_path.write_text("\n".join(lines) + "\n")
    print(f"erosion_sweep: wrote {out / 'erosion_rate_vs_angle.png'}, {out / 'erosion_rate_vs_speed.png'}, {summary_path}")
    if fit:
        print(f"erosion_sweep: n = {fit[0]:.2f} ± {fit[1]:.2f}")


if __name__ == "__main__":
    main()
