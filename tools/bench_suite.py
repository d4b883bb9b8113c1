#!/usr/bin/env python3
"""PDEM benchmark suite: prints figures and writes doc/performance.md. Not part of the tests.

1. pdem/pmb against stock peri/pmb on the same 59,073-point cylinder, 1 and 2 ranks, the ratio
   measured in the same run (tools/bench_pmb.py's scenes).
2. Cost growth with problem size: PD cubes from ~9k to ~97k points (10x), time per point-step.
3. Strong scaling 1 -> 2 ranks on the cylinder (from 1).
4. Pay only for what you use: one brittle-block impact scene with each effect switched on alone
   (damping, friction = tangential stick-slip + Coulomb, rolling, plasticity, PD-PD contact,
   adaptive dt, HDF5 output), and each effect named in the deck but off (zero value): the latter
   must cost what the bare scene costs, within the noise of repeated bare runs.
5. The paper's full-size brittle cylinder (688,263 points): a few steps measured at full size,
   bonds only and with the case deck, projected to its 200 us at dt = 1e-8 s.
6. What bounds the bond loop on this machine (tools/bench/bond_loop_floor.cpp, no LAMMPS): the
   loop with parts of its work removed, a vectorised lattice-row form, the arithmetic alone.

usage: tools/bench_suite.py [--quick] [--doc doc/performance.md] [--skip 1,5]
"""
import argparse
import datetime
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from pdem import decks, runner

ROOT = runner.ROOT
BENCH = ROOT / "tools" / "bench"


KEPT_MARKER = "<!-- Sections below: not written by tools/bench_suite.py, which keeps them. -->"


def run_deck(deck=None, text=None, ranks=1, variables=(), args=()):
    """step_cost() of a deck file or text run in a scratch folder: seconds per step of its last
    run with steps, atoms, bonds, memory of the largest rank (MB)."""
    try:
        return runner.run(deck, ranks, variables, args=args, text=text, scratch=True).step_cost()
    except runner.RunError as err:
        sys.exit(f"benchmark deck failed: {err}")


CUBE = """
units si
atom_style peri
atom_modify map array
boundary s s s
lattice sc 0.0005
region box block 0 {n} 0 {n} 0 {n}
create_box 1 box
create_atoms 1 box
set group all volume 1.25e-10
set group all mass 2.75e-7
pair_style pdem/pmb 0.0015001 partial_volume no
pair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4
velocity all create 1e13 482 dist gaussian
fix nve all nve
timestep 1e-8
thermo 1000
run 20
run {steps}
"""

# The impact scene of the effect table: a brittle PD block (24 x 24 x 10 mm, dx = 1 mm) hit at
# 100 m/s by a steel sphere R = 3 mm; {pmb}/{contact}/{extra} switch effects.
IMPACT = decks.pd_block_and_sphere("-1 25 -1 25 -1 30", "0 24 0 24 0 10", "2.2e-6", "0.012 0.012 0.01351",
                                   "0.006") + """group ball type 2
velocity ball set 0 0 -100 units box
pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 5e-4 {pmb}
pair_coeff 2 2 pdem/hertz/mindlin E 205e9 nu 0.3
pair_coeff 1 2 pdem/hertz/mindlin E 22.35e9 205e9 nu 0.25 0.3 {contact}
{pdpd}
fix nve all nve/sphere
{extra}
timestep 2e-8
thermo 1000
run 50
run {steps}
"""

EFFECTS = [
    # (name, on, named but off)
    ("damping", dict(contact="restitution 0.7"), dict(contact="restitution 1.0")),
    ("friction (tangential + Coulomb)", dict(contact="friction 0.3"), dict(contact="friction 0.0")),
    ("rolling resistance", dict(contact="friction 0.3 rolling 0.05"), None),
    ("plasticity", dict(pmb="yield 3e-4"), None),
    ("PD-PD contact", dict(pdpd="pair_coeff 1 1 pdem/hertz/mindlin E 22.35e9 nu 0.25"), None),
    ("adaptive dt (every step)", dict(extra="fix dt all pdem/adapt 1 pd 0.8 contact 50"), None),
    ("HDF5 output every 100 steps", dict(extra="fix out all pdem/damage 100 out.h5"), None),
    # A rigid floor just under the block (fix pdem/wall, with friction): every point checked each step.
    ("rigid wall under the block", dict(extra="fix floor all pdem/wall zplane -0.0005 NULL E 206e9 nu 0.28 "
                                              "restitution 0.9 friction 0.3"), None),
]


def impact(steps, **kw):
    fields = dict(pmb="", contact="", pdpd="", extra="", steps=steps)
    fields.update(kw)
    return IMPACT.format(**fields)


def bond_loop_floor():
    """Builds and runs the standalone bond-loop benchmark portably, and with AVX2 where the CPU has it."""
    src = ROOT / "tools" / "bench" / "bond_loop_floor.cpp"
    portable = ["-O3", "-fno-math-errno", "-fno-trapping-math", "-fopenmp-simd"]
    builds = [("portable x86-64 (SSE2)", portable)]
    if "avx2" in Path("/proc/cpuinfo").read_text():
        builds.append(("-mavx2 -mfma", portable + ["-mavx2", "-mfma"]))
    lines = ["| build | kernel | ns per bond |", "|---|---|---|"]
    header = ""
    with tempfile.TemporaryDirectory() as tmp:
        for name, flags in builds:
            exe = Path(tmp) / "floor"
            subprocess.run(["c++", "-std=c++17", *flags, str(src), "-o", str(exe)], check=True)
            out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout.splitlines()
            header = out[0]
            for line in out[1:]:
                m = re.match(r"(.+?)\s+([0-9.]+) ns/bond(.*)", line)
                if m:
                    lines.append(f"| {name} | {m.group(1).strip()}{m.group(3)} | {m.group(2)} |")
    return header + ".\n\n" + "\n".join(lines) + (
        "\n\nThe plugin's general list loop is built portably (the SSE2 rows); its lattice-row loop has "
        "a portable copy, an AVX2+FMA copy and an AVX-512 copy, of which it picks the best the CPU has "
        "at run time (the `-mavx2 -mfma` rows kernel is the AVX2 one; `PDEM_ROWS_ISA=portable` keeps "
        "the portable one). Removing sqrt and "
        "division from the list loop, or "
        "its scatter to f_j, saves a part; laying partners out along lattice rows lets the compiler "
        "vectorise, and the arithmetic alone, on data in L1, is the floor of the floating-point units. "
        "Issue #3's 20x is a twentieth of stock's step in section 1 (0.018 s/step on the AMD EPYC Zen 1 "
        "machine of December 2026, 5.5 ns per bond-step with the energy tally and everything else in the step).")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer steps (a smoke run; figures are noisier)")
    ap.add_argument("--doc", default=str(ROOT / "doc" / "performance.md"))
    ap.add_argument("--skip", default="", help="comma-separated section numbers to skip")
    args = ap.parse_args()
    skip = {int(s) for s in args.skip.split(",") if s}
    scale = 0.2 if args.quick else 1.0
    page = ["# Performance", "", f"Written by `tools/bench_suite.py` on {datetime.date.today()} on {runner.describe_machine()}. "
            "Wall-clock figures on a shared machine: compare numbers within one section (measured in one run), "
            "not across pages.", ""]

    def say(line=""):
        print(line, flush=True)
        page.append(line)

    cylinder = {}
    if 1 not in skip:
        say("## 1. pdem/pmb against stock peri/pmb (59,073-point cylinder, `tools/bench_pmb.py` scenes)")
        say("")
        say("| ranks | indenter | style | s/step | bond updates/s | bytes/bond | stock / ours |")
        say("|---|---|---|---|---|---|---|")
        for ranks, still in ((1, "no"), (2, "no"), (1, "yes")):
            flags = ["-var", "still", still]
            stock = run_deck(BENCH / "in.stock_peri_cylinder", ranks=ranks, args=flags,
                             variables={"steps": max(10, int(30 * scale))})
            ours = run_deck(BENCH / "in.pdem_pmb_cylinder", ranks=ranks, args=["-var", "pv", "no"] + flags,
                            variables={"steps": max(40, int(200 * scale))})
            mixed = run_deck(BENCH / "in.pdem_pmb_cylinder", ranks=ranks,
                             args=["-var", "pv", "no", "-var", "precision", "mixed"] + flags,
                             variables={"steps": max(40, int(200 * scale))})
            if ranks == 1 and still == "no":
                ratios = (stock["step_s"] / ours["step_s"], stock["step_s"] / mixed["step_s"])
            if still == "no":
                cylinder[ranks] = ours
            nb = ours["bonds"]
            how = "held still" if still == "yes" else "moving"
            say(f"| {ranks} | {how} | peri/pmb (stock) | {stock['step_s']:.4f} | {nb / stock['step_s']:.3e} | - | 1 |")
            say(f"| {ranks} | {how} | pdem/pmb (same material) | {ours['step_s']:.4f} | {nb / ours['step_s']:.3e} | "
                f"{ours['bytes_per_bond']:.1f} | {stock['step_s'] / ours['step_s']:.1f} |")
            say(f"| {ranks} | {how} | pdem/pmb precision mixed | {mixed['step_s']:.4f} | {nb / mixed['step_s']:.3e} | "
                f"{mixed['bytes_per_bond']:.1f} | {stock['step_s'] / mixed['step_s']:.1f} |")
        say("")
        say("Both decks use the stock material, alpha 0.25 included (pdem/pmb keyword alpha). "
            "Bond updates count each bond once per step. The issue's scene moves the indenter through an "
            "equal-style variable; fix indent then has LAMMPS ask every pair style for energy and virial "
            "on every step (it schedules the next step for the variable's computes), so both styles tally "
            "energy every step. 'Held still' is the same cylinder with the indenter fixed above the surface "
            "(no variable): energy is asked for on thermo steps only, and the step is the force-only "
            "kernel. 'precision mixed' evaluates the row bonds in single precision (doc/pair_pdem_pmb.md). "
            f"Issue #3's target, 20x on 1 rank with the moving indenter: {ratios[0]:.1f}x in double precision "
            f"({'met' if ratios[0] >= 20 else 'not met'}), {ratios[1]:.1f}x mixed "
            f"({'met' if ratios[1] >= 20 else 'not met'}).")
        say("")

    if 2 not in skip:
        say("## 2. Cost growth with size (PD cubes, 1 rank, pdem/pmb, horizon 3 dx)")
        say("")
        say("| points | bonds | s/step | ns per point-step | ns per bond-step |")
        say("|---|---|---|---|---|")
        for n in (20, 28, 36, 45):
            r = run_deck(text=CUBE.format(n=n, steps=max(20, int(100 * scale))))
            say(f"| {r['atoms']} | {r['bonds']} | {r['step_s']:.4f} | {1e9 * r['step_s'] / r['atoms']:.0f} | "
                f"{1e9 * r['step_s'] / r['bonds']:.2f} |")
        say("")
        say("The cubes start from small random velocities (1e13 K: about 0.02 m/s, strains far below s0, so "
            "nothing breaks and every bond is evaluated). "
            "Flat ns per point-step means the cost is linear in the points (surface points have smaller "
            "families, so small cubes are slightly cheaper per point).")
        say("")

    if 1 not in skip:
        say("## 3. Strong scaling, 1 -> 2 ranks (the moving-indenter cylinder of section 1)")
        say("")
        eff = cylinder[1]["step_s"] / (2 * cylinder[2]["step_s"])
        say(f"pdem/pmb: {cylinder[1]['step_s']:.4f} s/step on 1 rank, {cylinder[2]['step_s']:.4f} on 2: "
            f"speed-up {cylinder[1]['step_s'] / cylinder[2]['step_s']:.2f}, efficiency {100 * eff:.0f}%.")
        say("")

    if 4 not in skip:
        steps = max(100, int(500 * scale))
        rounds = 3 if args.quick else 5
        say(f"## 4. Pay only for what you use (brittle block impact, {steps} steps, 1 rank)")
        say("")
        # Every variant once per round, rounds one after the other: a drift of the machine's speed
        # during the section then shifts all variants alike instead of the ones measured last.
        variants = {"bare": impact(steps)}
        for name, on, off in EFFECTS:
            variants[name + " on"] = impact(steps, **on)
            if off:
                variants[name + " off"] = impact(steps, **off)
        times = {key: [] for key in variants}
        for r in range(rounds):
            for key, deck in variants.items():
                times[key].append(run_deck(text=deck)["step_s"])
            print(f"  round {r + 1}/{rounds} done", file=sys.stderr, flush=True)
        med = {key: statistics.median(t) for key, t in times.items()}
        base = med["bare"]
        noise = (max(times["bare"]) - min(times["bare"])) / base
        say(f"Bare scene (elastic frictionless Hertz contact, brittle PMB): {base:.4e} s/step, median of "
            f"{rounds} runs; spread of those runs {100 * noise:.1f}% (the noise floor). Every variant ran "
            f"once per round, {rounds} rounds, interleaved; each figure is the median of its {rounds} runs.")
        say("")
        say("| effect | on: s/step | cost on | named but off: s/step | cost off |")
        say("|---|---|---|---|---|")
        for name, on, off in EFFECTS:
            t_on = med[name + " on"]
            off_text = f"{med[name + ' off']:.4e} | {100 * (med[name + ' off'] / base - 1):+.1f}%" if off else "- | -"
            say(f"| {name} | {t_on:.4e} | {100 * (t_on / base - 1):+.1f}% | {off_text} |")
        say("")
        say("Rolling resistance needs friction: its cost includes friction's. An effect the deck does not ask "
            "for is not compiled into the step: the contact style picks one of 16 kernels by the effects "
            "given (a zero friction or restitution 1 selects the bare kernel), pdem/pmb one of 4 by "
            "plasticity and alpha; output and adaptive dt are separate fixes.")
        say("")

    if 5 not in skip:
        say("## 5. The paper's full-size brittle cylinder (d = 60 mm, h = 30 mm, dx = 0.5 mm)")
        say("")
        deck = (BENCH / "in.pdem_pmb_cylinder").read_text()
        deck = deck.replace("region cyl cylinder y 0.0 0.0 0.0150 -0.0100 0.0 units box",
                            "region cyl cylinder y 0.0 0.0 0.0300 -0.0300 0.0 units box")
        steps = max(5, int(20 * scale))
        r = run_deck(text=deck, ranks=2, variables=[("steps", steps), ("pv", "yes")])
        total = 200e-6 / 1e-8
        say(f"{r['atoms']} points, {r['bonds']} bonds, 2 ranks: {r['step_s']:.3f} s/step over {steps} steps, "
            f"{r['mem_mb']:.0f} MB on the largest rank. Projected for 200 us at dt = 1e-8 s ({total:.0f} steps, "
            f"bonds only, alpha 0.25): {r['step_s'] * total / 3600:.1f} h.")
        say("")
        # The case deck itself: the sphere, glass-glass contact, alpha 0.25, adaptive dt, HDF5.
        case = ROOT / "examples" / "brittle-cylinder" / "in.brittle_cylinder"
        with tempfile.TemporaryDirectory() as tmp:
            c = run_deck(text=case.read_text(), ranks=2,
                         variables=[("speed", 160), ("tmax", f"{steps * 1e-8 + 1e-9:.3g}"), ("outdir", tmp)])
        say(f"The case deck (`examples/brittle-cylinder/in.brittle_cylinder`, 160 m/s: the sphere, "
            f"glass-glass contact, alpha 0.25, adaptive dt, HDF5 snapshots; {c['atoms']} atoms): "
            f"{c['step_s']:.3f} s/step over its first {steps} steps (before the sphere arrives), "
            f"{c['step_s'] * total / 3600:.1f} h for 200 us at that rate. Later steps cost more as damage "
            "spreads and contacts form (examples/brittle-cylinder/README.md records the wall time of the "
            "full-size runs).")
        say("")

    if 6 not in skip:
        say("## 6. What bounds the bond loop (`tools/bench/bond_loop_floor.cpp`, 1 core, no LAMMPS)")
        say("")
        say(bond_loop_floor())
        say("")

    # Sections measured by other tools (tools/pdem_profile.py, tools/timestep_study.py) follow a
    # marker line; they are kept as they are.
    doc = Path(args.doc)
    kept = ""
    if doc.exists() and KEPT_MARKER in doc.read_text():
        kept = "\n" + doc.read_text()[doc.read_text().index(KEPT_MARKER):]
    doc.write_text("\n".join(page) + "\nReproduce: `tools/bench_suite.py` (about 10 minutes).\n" + kept)
    print(f"wrote {args.doc}")


if __name__ == "__main__":
    main()
