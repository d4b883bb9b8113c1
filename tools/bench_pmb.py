#!/usr/bin/env python3
"""Benchmark pair pdem/pmb against stock peri/pmb on the same scene, in one run of this script
(--law lps: pair pdem/lps against stock peri/lps).

The scene is tools/bench/in.stock_peri_cylinder (59,073 points, dx = 0.5 mm, horizon 1.5001 mm)
and its pdem/pmb twin tools/bench/in.pdem_pmb_cylinder, with the same material (alpha 0.25
included). Prints per-step time, bond updates per second, memory per bond and the ratio
stock/ours, for 1 and 2 MPI ranks: ours as the stock material, without alpha, with the portable
row loop (PDEM_ROWS_ISA=portable), with the AVX2 row loop on a CPU with AVX-512
(PDEM_ROWS_ISA=avx2), with partial volumes, and with the row bonds in
single precision (precision mixed, with and without alpha). With --law lps: the same cylinder
under stock peri/lps (tools/bench/in.stock_lps_cylinder, nu = 1/4, alpha 0) and pair pdem/lps
(in.pdem_lps_cylinder, the same bonds |xi| <= delta). Not part of the tests.

--repeat N runs every configuration N times, round by round (stock, ours, ... then again), and
reports each one's fastest run, with the spread of its runs: on a shared or virtual machine whose
speed drifts over minutes, the best of interleaved runs compares like with like.

usage: tools/bench_pmb.py [--law pmb|lps] [--steps N] [--stock-steps N] [--ranks 1,2] [--repeat N]
"""
import argparse
import sys

from pdem import runner

BENCH = runner.ROOT / "tools" / "bench"


def run(deck, steps, ranks, extra=(), env=None):
    """step_cost() of a tools/bench deck run for `steps` steps (in a scratch folder)."""
    try:
        return runner.run(BENCH / deck, ranks, {"steps": steps}, args=extra, scratch=True, env=env).step_cost()
    except runner.RunError as err:
        sys.exit(f"benchmark run failed: {err}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--steps", type=int, default=200, help="steps of each pdem/pmb run")
    ap.add_argument("--stock-steps", type=int, default=30, help="steps of each stock run (~0.4 s each)")
    ap.add_argument("--ranks", default="1,2")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each configuration, interleaved; the best is shown")
    ap.add_argument("--law", choices=("pmb", "lps"), default="pmb", help="the bond-based or the state-based law")
    args = ap.parse_args()
    if args.repeat < 1:
        ap.error("--repeat must be at least 1")
    # The first configuration is stock's; its bond count (|xi| <= delta, as pdem/pmb with
    # partial_volume no) is taken from the second, ours on the same bonds.
    if args.law == "lps":
        configs = [
            ("peri/lps (stock)", "in.stock_lps_cylinder", [], None),
            ("pdem/lps", "in.pdem_lps_cylinder", [], None),
        ]
    else:
        configs = [
            ("peri/pmb (stock)", "in.stock_peri_cylinder", [], None),
            ("pdem/pmb (stock material)", "in.pdem_pmb_cylinder", ["-var", "pv", "no"], None),
            ("pdem/pmb alpha 0", "in.pdem_pmb_cylinder", ["-var", "pv", "no", "-var", "alpha", "0"], None),
            ("pdem/pmb portable loop", "in.pdem_pmb_cylinder", ["-var", "pv", "no"], {"PDEM_ROWS_ISA": "portable"}),
            ("pdem/pmb AVX2 loop", "in.pdem_pmb_cylinder", ["-var", "pv", "no"], {"PDEM_ROWS_ISA": "avx2"}),
            ("pdem/pmb partial_volume yes", "in.pdem_pmb_cylinder", ["-var", "pv", "yes"], None),
            ("pdem/pmb precision mixed", "in.pdem_pmb_cylinder", ["-var", "pv", "no", "-var", "precision", "mixed"], None),
            ("pdem/pmb mixed, alpha 0", "in.pdem_pmb_cylinder",
             ["-var", "pv", "no", "-var", "alpha", "0", "-var", "precision", "mixed"], None),
        ]
    stock_name, ours_name = configs[0][0], configs[1][0]
    spread = args.repeat > 1
    print(f"{'ranks':>5} {'style':<28} {'s/step':>9} {'pair s/step':>11} {'bond upd/s':>11} "
          f"{'B/bond':>7} {'stock/ours':>10}" + ("  runs s/step (min-max)" if spread else ""))
    for ranks in [int(r) for r in args.ranks.split(",")]:
        runs = {name: [] for name, *_ in configs}
        for _ in range(args.repeat):
            for name, deck, extra, env in configs:
                steps = args.stock_steps if name == stock_name else args.steps
                runs[name].append(run(deck, steps, ranks, extra, env))
        best = {name: min(r, key=lambda x: x["step_s"]) for name, r in runs.items()}
        stock = best[stock_name]
        nb = best[ours_name]["bonds"]
        for name, *_ in configs:
            r = best[name]
            bonds = r["bonds"] if name == "pdem/pmb partial_volume yes" else nb
            rate = bonds / r["step_s"] if bonds else float("nan")
            bpb = f"{r['bytes_per_bond']:.1f}" if r["bytes_per_bond"] else "-"
            ratio = stock["step_s"] / r["step_s"]
            times = [x["step_s"] for x in runs[name]]
            extra_col = f"  {min(times):.4f}-{max(times):.4f}" if spread else ""
            print(f"{ranks:>5} {name:<28} {r['step_s']:9.4f} {r['pair_s']:11.4f} {rate:11.3e} {bpb:>7} {ratio:10.1f}"
                  + extra_col)
    print("bond upd/s counts each bond once per step (a bond has two ends); timings are wall clock on this machine.")


if __name__ == "__main__":
    main()
