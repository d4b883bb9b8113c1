#!/usr/bin/env python3
"""Benchmark pair pdem/hertz/mindlin: what each effect costs, and that contact work follows the
number of contacts rather than the number of PD points. Prints figures; not part of the tests.

1. A granular gas of 3,000 steel spheres (periodic box, many collisions): time per step with
   elastic contact only, then + damping, + friction, + rolling resistance.
2. A steel sphere (R = 10 mm) touching PD plates of two sizes (pdem/pmb + pdem/hertz/mindlin in
   hybrid/overlay, PD-PD contact on): extra time per step over the same scene with PD-sphere
   and PD-PD contact switched off.

usage: tools/bench_contact.py [--steps N]
"""
import argparse
import sys

from pdem import decks, runner

GAS = """
units si
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
region box block 0 0.3 0 0.3 0 0.3 units box
create_box 1 box
create_atoms 1 random 3000 1234 NULL overlap 0.0101 units box
set group all diameter 0.01
set group all density 7833
velocity all create 1e23 4321 dist gaussian loop geom units box
pair_style pdem/hertz/mindlin
pair_coeff * * E 206e9 nu 0.28 {coeff}
fix nve all nve/sphere
timestep 2e-7
run {steps}
"""


def plate(n, pair, steps):
    """A sphere (R = 10 mm) resting on a PD plate of n x n x 4 spacings, with the pair lines `pair`."""
    return decks.pd_block_and_sphere(f"-1 {n + 1} -1 {n + 1} -1 30", f"0 {n} 0 {n} 0 4", "7.833e-6",
                                     f"{n * 0.0005} {n * 0.0005} 0.01399", "0.02") + f"""velocity all set 0 0 0
{pair}
fix nve all nve/sphere
timestep 1e-8
run {steps}
"""


PAIR_CONTACT = """pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 206e9 rho 7833 s0 1.0
pair_coeff 2 2 pdem/hertz/mindlin E 206e9 nu 0.28
pair_coeff 1 2 pdem/hertz/mindlin E 206e9 nu 0.28 friction 0.3 restitution 0.9"""
PD_PD = "\npair_coeff 1 1 pdem/hertz/mindlin E 206e9 nu 0.28"
PAIR_PD = """pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin
pair_coeff 1 1 pdem/pmb E 206e9 rho 7833 s0 1.0
pair_coeff 2 2 pdem/hertz/mindlin E 206e9 nu 0.28
pair_coeff 1 2 none"""


def run(text):
    """Seconds per step of the deck text's last run, on 1 rank."""
    try:
        return runner.run(text=text).step_cost()["step_s"]
    except runner.RunError as err:
        sys.exit(f"bench_contact: {err}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    print("1. granular gas, 3000 spheres, 1 rank: seconds per step")
    base = None
    for name, coeff in [("elastic Hertz only", ""), ("+ damping", "restitution 0.7"),
                        ("+ friction", "restitution 0.7 friction 0.3"),
                        ("+ rolling", "restitution 0.7 friction 0.3 rolling 0.05")]:
        t = run(GAS.format(coeff=coeff, steps=args.steps))
        base = base or t
        print(f"   {name:<22} {t:10.3e}   x{t / base:5.2f}")
    print("2. sphere on a PD plate (4 layers), 1 rank: seconds per step")
    for n in (30, 60):
        steps = max(50, args.steps // 20)
        base = run(plate(n, PAIR_PD, steps))
        pd_dem = run(plate(n, PAIR_CONTACT, steps))
        pd_all = run(plate(n, PAIR_CONTACT + PD_PD, steps))
        points = (n + 1) ** 2 * 5
        print(f"   {points:7d} PD points: no contact {base:9.3e} | + sphere-PD contact {pd_dem:9.3e} "
              f"(+{100 * (pd_dem / base - 1):.1f} %) | + PD-PD contact too {pd_all:9.3e} (+{100 * (pd_all / base - 1):.1f} %)")


if __name__ == "__main__":
    main()
