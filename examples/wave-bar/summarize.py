#!/usr/bin/env python3
"""Summarise the headline deck: wave speed measured from the log against two predictions.

usage: summarize.py OUTDIR   (OUTDIR holds log.lammps of in.wave_bar)
"""
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))     # the repository's tools/: the pdem package
from pdem.logs import Log  # noqa: E402

E, RHO, DX, NX = 22.35e9, 2200.0, 0.001, 40
DELTA = 3.0 * DX


def read_modal_amplitude(log):
    """(time, q) rows of the last run's thermo table."""
    table = Log.read(log).last_table()
    return table.select("v_t", "c_q") if table and table.has("v_t", "c_q") else []


def lattice_prediction(k):
    """Linearised bond-based PD dispersion on the simple cubic lattice with partial volumes."""
    c = 12.0 * E / (math.pi * DELTA**4)
    rho_w2 = 0.0
    for a in range(-4, 5):
        for b in range(-4, 5):
            for e in range(-4, 5):
                r = DX * math.sqrt(a * a + b * b + e * e)
                if r == 0.0 or r > DELTA + DX / 2:
                    continue
                beta = 1.0 if r <= DELTA - DX / 2 else (DELTA + DX / 2 - r) / DX
                xi_x = a * DX
                rho_w2 += c * beta * DX**3 * xi_x**2 / r**3 * (1.0 - math.cos(k * xi_x))
    return math.sqrt(rho_w2 / RHO) / k


def main():
    outdir = Path(sys.argv[1] if len(sys.argv) > 1 else ".")
    rows = read_modal_amplitude(outdir / "log.lammps")
    crossings = [t0 + (t1 - t0) * q0 / (q0 - q1)
                 for (t0, q0), (t1, q1) in zip(rows, rows[1:]) if (q0 > 0) != (q1 > 0)]
    if len(crossings) < 3:
        sys.exit(f"summary: only {len(crossings)} zero crossings of q(t) in {outdir}/log.lammps")
    period = crossings[2] - crossings[0]
    length = NX * DX
    measured = length / period
    predicted = lattice_prediction(2 * math.pi / length)
    continuum = math.sqrt(1.2 * E / RHO)
    print("== Summary of the headline deck (examples/wave-bar) ==")
    print(f"standing P-wave, wavelength {length*1e3:.0f} mm, {len(rows)} thermo samples")
    print(f"  measured wave speed           {measured:9.2f} m/s  (period {period*1e6:.3f} us)")
    print(f"  bond-based PD on this lattice {predicted:9.2f} m/s  difference {100*(measured/predicted-1):+.3f} %")
    print(f"  continuum sqrt(1.2 E / rho)   {continuum:9.2f} m/s  difference {100*(measured/continuum-1):+.3f} %")
    ok = abs(measured / predicted - 1) < 2e-3
    print("  PASS: the PD body carries waves at the speed its bonds predict" if ok else
          "  FAIL: measured speed differs from the prediction by more than 0.2 %")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
