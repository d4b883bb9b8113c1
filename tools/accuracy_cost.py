#!/usr/bin/env python3
"""What accuracy costs in time: sweep the knobs a user turns, run each variant, and write
doc/accuracy-cost.md with a table and PNG plots (error against wall time and memory, Pareto front
marked).

Case normal-impact (the paper's case 1, examples/normal-impact):
  spacing   PD spacing dx = 4, 2.667, 2 mm (2, 3, 4 points through the 8 mm plate; 2 mm is the paper's)
  horizon   m = delta/dx = 2, 3, 4 at dx = 2 mm
  step      fixed dt = 3e-7 ... 2.5e-8 s, and fix pdem/adapt with several safety settings
Each variant's error is the largest relative error of the four Table 1 quantities (impactor
penetration, rebound speed, peak force, plate deflection) against the reference run (the finest:
dx = 2 mm, m = 3, dt = 2.5e-8 s) and, separately, against the paper's PD-DEM column.

Case brittle-cylinder (the paper's case 3 reduced as in the test suite: a 24 x 12 mm glass cylinder
hit at 160 m/s, measured at t = 5 us, before the reflected waves return, examples/brittle-cylinder):
  spacing   dx = 1, 0.75, 0.5 mm (0.5 mm is the paper's)
  horizon   m = 2, 3, 4 at dx = 0.5 mm
  step      the largest step of its adaptive time step, dtmax = 1e-8 (the paper's), 2e-8, 4e-8 s
Error: the larger of the damaged volume's relative error and the cone angle's error relative to
the reference (dx = 0.5 mm, m = 3, dtmax = 1e-8 s); a run that forms no cone counts 100%.

Results are kept in a JSON cache next to the page (one entry per variant), so an interrupted sweep
resumes where it stopped; --fresh discards the cache. Progress: one line per run with an ETA.

usage: tools/accuracy_cost.py [--ranks 2] [--case normal-impact,brittle-cylinder] [--only KNOB,...]
                              [--fresh] [--cache FILE] [--doc FILE]
"""
import argparse
import datetime
import json
import os
import tempfile
import time
from pathlib import Path

from pdem import cases, cone, runner
from pdem.snapshots import read_snapshot

ROOT = runner.ROOT


class NormalImpact:
    """Case 1: steel sphere on a steel plate, Table 1's four quantities."""
    name = "normal-impact"
    folder = ROOT / "examples" / "normal-impact"
    deck = "in.normal_impact"
    quantities = ["impactor_max_displacement_mm", "impactor_rebound_velocity_m_s", "max_contact_force_kN",
                  "plate_max_displacement_mm"]
    short = {"impactor_max_displacement_mm": "penetration", "impactor_rebound_velocity_m_s": "rebound",
             "max_contact_force_kN": "force", "plate_max_displacement_mm": "plate"}
    reference = {"dx": 0.002, "m": 3, "dt": 2.5e-8}
    sim_time = 1.5e-4    # every variant simulates 150 us (the contact lasts ~75 us)
    variants = [("reference", "dx 2 mm, m 3, dt 2.5e-8 s", reference)]
    variants += [("spacing", f"dx {dx * 1e3:.3g} mm", {"dx": dx, "m": 3, "dt": 1e-7}) for dx in (0.004, 0.0026667, 0.002)]
    variants += [("horizon", f"m {m}", {"dx": 0.002, "m": m, "dt": 1e-7}) for m in (2, 4)]
    variants += [("step", f"fixed dt {dt:g} s", {"dx": 0.002, "m": 3, "dt": dt}) for dt in (3e-7, 2e-7, 5e-8)]
    variants += [("step", f"adapt pd {s} contact {k}", {"dx": 0.002, "m": 3, "dt": 1e-6, "adapt": "yes", "safety": s,
                                                         "csteps": k})
                 for s, k in ((0.8, 20), (0.8, 50), (0.5, 50), (0.8, 100))]

    def __init__(self):
        published = json.loads((self.folder / "published.json").read_text())
        self.paper = {q: published["quantities"][q]["values"][1] for q in self.quantities}

    def key(self, params, ranks):
        return json.dumps({**params, "ranks": ranks}, sort_keys=True)    # the first pages' keys

    def deck_variables(self, params, run_dir):
        merged = {"pv": "yes", "sc": "yes", **params}
        if merged.get("adapt") == "yes":
            merged["tend"] = self.sim_time
        else:
            merged["steps"] = int(round(self.sim_time / merged["dt"]))
        return merged

    def measure(self, run_dir, log):
        result = cases.normal_impact_table1(cases.normal_impact_rows(log))
        return {q: result[q] for q in self.quantities}

    def errors(self, quantities, reference):
        return {q: abs(quantities[q] - reference[q]) / abs(reference[q]) for q in self.quantities}

    def intro(self):
        return ("The paper's normal impact (examples/normal-impact, full deck: partial volumes and surface "
                f"correction on, {self.sim_time * 1e6:.0f} us simulated). Error = the largest relative error of "
                "the four Table 1 quantities against the reference run (dx 2 mm, m 3, dt 2.5e-8 s); the last "
                "columns give each quantity's error against the paper's PD-DEM column instead.")

    def extra_columns(self, r):
        vs_paper = self.errors(r["quantities"], self.paper)
        return {f"{self.short[q]} vs paper": f"{100 * vs_paper[q]:.1f}%" for q in self.quantities}


class BrittleCylinder:
    """Case 3 reduced: damaged volume and cone angle of a glass cylinder hit at 160 m/s."""
    name = "brittle-cylinder"
    folder = ROOT / "examples" / "brittle-cylinder"
    deck = "in.brittle_cylinder"
    quantities = ["cone_angle_deg", "damaged_volume_mm3", "ring_radius_mm", "depth_mm"]
    short = {"cone_angle_deg": "cone angle (deg)", "damaged_volume_mm3": "damaged vol. (mm^3)",
             "ring_radius_mm": "ring radius (mm)", "depth_mm": "depth (mm)"}
    # Measured on the last state at tmax = 5 us, just before 0.8 of the wave-reflection time (5.5 us):
    # the same time in every variant (the deck stops within one step of tmax), whatever its step.
    scene = {"speed": 160, "diam": 0.024, "thick": 0.012, "tmax": 5.0e-6, "tsnap": 1e-6, "pv": "no"}
    reference = {"dx": 0.0005, "m": 3, "dtmax": 1e-8}
    variants = [("reference", "dx 0.5 mm, m 3, dtmax 1e-8 s", reference)]
    variants += [("spacing", f"dx {dx * 1e3:g} mm", {"dx": dx, "m": 3, "dtmax": 2e-8}) for dx in (0.001, 0.00075, 0.0005)]
    variants += [("horizon", f"m {m}", {"dx": 0.0005, "m": m, "dtmax": 2e-8}) for m in (2, 4)]
    variants += [("step", f"dtmax {dt:g} s", {"dx": 0.0005, "m": 3, "dtmax": dt}) for dt in (4e-8,)]

    def __init__(self):
        self.checks = json.loads((self.folder / "published.json").read_text())["checks"]

    def key(self, params, ranks):
        return json.dumps({"case": self.name, **self.scene, **params, "ranks": ranks}, sort_keys=True)

    def deck_variables(self, params, run_dir):
        return {**self.scene, **params, "outdir": run_dir}

    def measure(self, run_dir, log):
        p = cases.brittle_parameters(log)
        h5, step, _ = cases.brittle_pick_snapshot(run_dir, p, None, True, self.checks["measure_factor"])
        snap = read_snapshot(h5, step, ("x0", "damage"))
        time_s, x0, dmg = snap["time"], snap["x0"], snap["damage"]
        res = cone.measure(x0, dmg, threshold=self.checks["cone_threshold"], centre=(0.0, 0.0),
                           surface=p["ztop"], spacing=p["dx"], seed_radius=p["R"])
        fit = res["cone"]
        return {"cone_angle_deg": fit["angle_to_surface_deg"] if fit and fit["flaring"] else None,
                "damaged_volume_mm3": res["damaged_volume"] * 1e9,
                "ring_radius_mm": res["ring_radius"] * 1e3 if res.get("ring_radius") else None,
                "depth_mm": res.get("depth", 0.0) * 1e3, "time_us": time_s * 1e6}

    def errors(self, quantities, reference):
        out = {}
        for q in ("cone_angle_deg", "damaged_volume_mm3"):
            a, b = quantities.get(q), reference.get(q)
            out[q] = 1.0 if a is None or not b else abs(a - b) / abs(b)
        return out

    def intro(self):
        return ("The paper's brittle cylinder, reduced as in the test suite (examples/brittle-cylinder: 24 x 12 mm, "
                "160 m/s, partial volumes off, alpha 0.25), measured by tools/pdem_cone_crack.py on the state at "
                "t = 5 us (every variant stops within one step of it), just before 0.8 of the wave-reflection "
                "time. Error = the larger of the damaged volume's "
                "(damage > 0.5) relative error and the cone angle's relative error against the reference run "
                "(dx 0.5 mm, m 3, dtmax 1e-8 s); no cone counts 100%. The deck's time step is adaptive "
                "(fix pdem/adapt) up to dtmax; the step knob varies dtmax.")

    def extra_columns(self, r):
        q = r["quantities"]
        fmt = lambda v, f: "no cone" if v is None else format(v, f)    # noqa: E731
        return {"t (us)": f"{q['time_us']:.2f}", "cone angle (deg)": fmt(q["cone_angle_deg"], ".1f"),
                "damaged vol. (mm^3)": f"{q['damaged_volume_mm3']:.1f}", "ring radius (mm)": fmt(q["ring_radius_mm"], ".2f"),
                "depth (mm)": f"{q['depth_mm']:.1f}"}


CASES = {c.name: c for c in (NormalImpact, BrittleCylinder)}


def display_command(cmd):
    """The command as a user types it from the repository root (no temporary paths)."""
    shown, skip = [], False
    for c in cmd:
        if skip:
            skip = False
            continue
        if c in ("-log", "-screen"):
            skip = True
            continue
        if c.startswith(tempfile.gettempdir()):
            c = "OUT"
        shown.append(os.path.relpath(c, ROOT) if c.startswith(str(ROOT)) else c)
    return " ".join(shown)


def run_variant(case, params, ranks):
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "log.lammps"
        res = runner.run(case.folder / case.deck, ranks, case.deck_variables(params, tmp), log=log, screen="none")
        quantities = case.measure(tmp, log)
    loops = res.log.loops()
    memory = res.log.memory_mb()
    return {
        "params": params, "ranks": ranks, "wall_s": res.wall_s,
        "loop_s": sum(loop.seconds for loop in loops), "steps": sum(loop.steps for loop in loops),
        "particles": loops[-1].atoms if loops else None, "bonds": res.log.bonds()[0],
        # LAMMPS's own estimate of the largest rank's memory, times the ranks: an upper bound.
        "memory_mb": max(memory) * ranks if memory else None,
        "quantities": quantities,
        "command": display_command(res.command),
    }


def pareto(points):
    """Indices of points no other point beats in both cost and error."""
    front = []
    for i, (c, e) in enumerate(points):
        if not any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for c2, e2 in points):
            front.append(i)
    return front


def plot(case, rows, out_png_prefix):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pngs = []
    for cost_key, label, name in (("wall_s", "wall time (s)", "time"), ("memory_mb", "memory (MB, all ranks)", "memory")):
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        pts = [(r[cost_key], max(r["error_vs_reference"], 1e-6)) for r in rows]
        front = set(pareto(pts))
        for k, r in enumerate(rows):
            marker = {"reference": "*", "spacing": "o", "horizon": "s", "step": "^"}[r["knob"]]
            ax.scatter(*pts[k], marker=marker, s=60, color="C3" if k in front else "C0", zorder=3)
            ax.annotate(r["label"], pts[k], fontsize=6, xytext=(4, 2), textcoords="offset points")
        fx = sorted((pts[k] for k in front))
        ax.plot([p[0] for p in fx], [p[1] for p in fx], "C3--", lw=1, label="Pareto front")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(label)
        ax.set_ylabel("relative error vs reference run")
        ax.set_title(f"{case.name}: accuracy against cost (o spacing, s horizon, ^ step)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        png = Path(f"{out_png_prefix}-{name}.png")
        fig.savefig(png, dpi=130)
        plt.close(fig)
        pngs.append(png)
    return pngs


def section(case, rows, pngs):
    extra = list(case.extra_columns(rows[0]).keys())
    lines = [f"## {case.name}", "", case.intro(), "",
             "| knob | setting | particles | bonds | steps | ranks | wall (s) | memory (MB) | error vs ref | " + " | ".join(extra) + " |",
             "|---|---|---|---|---|---|---|---|---|" + "---|" * len(extra)]
    for r in rows:
        cols = case.extra_columns(r)
        lines.append(f"| {r['knob']} | {r['label']} | {r['particles']} | {r['bonds']} | {r['steps']} | {r['ranks']} | "
                     f"{r['wall_s']:.1f} | {r['memory_mb']:.0f} | {100 * r['error_vs_reference']:.2f}% | "
                     + " | ".join(cols[c] for c in extra) + " |")
    lines += ["", "Cheapest setting (by wall time) within a tolerance of the reference run:", ""]
    for tol in (1e-3, 1e-2, 5e-2, 1e-1):
        within = [r for r in rows if r["error_vs_reference"] <= tol]
        best = min(within, key=lambda r: r["wall_s"]) if within else None
        lines.append(f"- {100 * tol:g}%: " + (f"{best['knob']} {best['label']} ({best['wall_s']:.1f} s, error "
                                              f"{100 * best['error_vs_reference']:.2f}%)" if best else "none"))
    lines += ["", "Plots: " + ", ".join(f"[{p.name}]({p.name})" for p in pngs), "",
              f"![{case.name}: error against wall time](" + pngs[0].name + ")", "", "Commands (each row):", ""]
    lines += [f"    {r['command']}" for r in rows]
    return lines + [""]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--case", default=",".join(CASES), help="comma-separated cases to run (the page shows every "
                    "case in the cache)")
    ap.add_argument("--only", help="comma-separated knobs to run (spacing, horizon, step); the reference always runs")
    ap.add_argument("--fresh", action="store_true", help="discard cached results")
    ap.add_argument("--doc", default=str(ROOT / "doc" / "accuracy-cost.md"))
    ap.add_argument("--cache", help="JSON cache (default: next to --doc)")
    args = ap.parse_args()
    doc = Path(args.doc)
    cache_file = Path(args.cache) if args.cache else doc.with_suffix(".json")
    cache = {} if args.fresh or not cache_file.exists() else json.loads(cache_file.read_text())
    wanted = set(args.only.split(",")) | {"reference"} if args.only else None
    instances = {name: cls() for name, cls in CASES.items()}    # all: the page shows every cached case
    cases = [instances[name] for name in args.case.split(",")]
    todo = [(case, v) for case in cases for v in case.variants if wanted is None or v[0] in wanted]

    done_times, started = [], time.monotonic()
    for n, (case, (knob, label, params)) in enumerate(todo, 1):
        key = case.key(params, args.ranks)
        tag = f"[{n}/{len(todo)}] {case.name:16} {knob:9} {label:28}"
        if key in cache:
            print(f"{tag} cached ({cache[key]['wall_s']:.1f} s)", flush=True)
            continue
        remaining = len(todo) - n + 1
        eta = f", ETA {remaining * sum(done_times) / len(done_times):.0f} s" if done_times else ""
        print(f"{tag} running{eta}", flush=True)
        result = run_variant(case, params, args.ranks)
        done_times.append(result["wall_s"])
        cache[key] = result
        cache_file.write_text(json.dumps(cache, indent=1))
        print(f"        done in {result['wall_s']:.1f} s: " + ", ".join(
            f"{case.short.get(q, q)} {v:.5g}" if isinstance(v, float) else f"{q} {v}"
            for q, v in result["quantities"].items()), flush=True)

    lines = ["# What accuracy costs in time", "",
             f"Written by `tools/accuracy_cost.py` on {datetime.date.today()} ({runner.describe_machine()}; {args.ranks} "
             "MPI ranks; shared machine, so wall times carry noise of tens of per cent). Choose the cheapest row "
             "whose error meets your tolerance; the Pareto front (plots) lists the rows nothing beats.", ""]
    pngs_all = []
    for case in instances.values():
        if case.key(case.reference, args.ranks) not in cache:
            continue    # a case never run: no section
        reference = cache[case.key(case.reference, args.ranks)]["quantities"]
        rows = []
        for knob, label, params in case.variants:
            key = case.key(params, args.ranks)
            if key not in cache:
                continue
            r = dict(cache[key], knob=knob, label=label)
            r["error_vs_reference"] = max(case.errors(r["quantities"], reference).values())
            rows.append(r)
        prefix = doc.with_suffix("") if case.name == "normal-impact" else Path(f"{doc.with_suffix('')}-{case.name}")
        pngs = plot(case, rows, prefix)
        pngs_all += pngs
        lines += section(case, rows, pngs)
    lines += ["Reproduce the page: `tools/accuracy_cost.py` (resumes from accuracy-cost.json; `--fresh` reruns).", ""]
    doc.write_text("\n".join(lines))
    print(f"wrote {doc} and {', '.join(str(p) for p in pngs_all)} ({time.monotonic() - started:.0f} s)")


if __name__ == "__main__":
    main()
