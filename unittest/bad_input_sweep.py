#!/usr/bin/env python3
"""Bad-input sweep: every PDEM style fed malformed input, run as a user runs a deck.

Each case is a complete deck run through tools/pdem-lmp (serial, 60 s limit). A case passes when
LAMMPS stops with a non-zero exit, an "ERROR" line that contains the expected words, and no crash
(signal), hang (time-out) or NaN in the output. Prints one line per case and "N passed, N failed".

usage: bad_input_sweep.py [--build BUILD_DIR]
"""
import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tools"))     # the pdem package
from pdem import runner  # noqa: E402

PD = """units si
atom_style hybrid sphere peri
atom_modify map array
comm_modify vel yes
lattice sc 0.001
region box block 0 4 0 4 0 4
create_box 2 box
create_atoms 1 box
set type 1 volume 1e-9
set type 1 mass 2.2e-6
set type 1 diameter 0.001
"""
PMB = "pair_style pdem/pmb 0.0030001\npair_coeff 1 1 E 22.35e9 rho 2200 s0 5e-4\n"
GOOD = PD + "pair_style pdem/pmb 0.0030001\n"
SPHERES = """units si
atom_style sphere
atom_modify map array
comm_modify vel yes
region box block 0 1 0 1 0 1 units box
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5 units box
set type 1 diameter 0.01
set type 1 density 7800
"""
# A second PD type, so that a deck that runs has every pair coefficient.
TYPE2 = "pair_coeff 2 2 E 1e9 rho 2200 s0 1e-3\n"
HM = "pair_style pdem/hertz/mindlin\npair_coeff * * E 206e9 nu 0.28\n"

CASES = [
    # pair pdem/pmb
    ("pmb: no horizon", PD + "pair_style pdem/pmb\n", "expected 'pair_style pdem/pmb <horizon>"),
    ("pmb: zero horizon", PD + "pair_style pdem/pmb 0\n", "must be a positive length"),
    ("pmb: negative horizon", PD + "pair_style pdem/pmb -1e-3\n", "must be a positive length"),
    ("pmb: text horizon", PD + "pair_style pdem/pmb wide\n", "must be a positive length"),
    # numbers too large for a double or an int once crashed the run (an uncaught std::out_of_range)
    ("pmb: horizon overflows", PD + "pair_style pdem/pmb 1e400\n", "must be a positive length, got '1e400'"),
    ("pmb: unknown keyword", PD + "pair_style pdem/pmb 0.003 fast yes\n", "unknown keyword 'fast'"),
    # a wildcard that makes a DEM sphere a PD point ended in "Too many neighbor bins"
    ("pmb: pair_coeff * * over a sphere type", PD + "create_atoms 2 single 2.5 2.5 2.5\nset type 2 diameter 0.002\n"
     "set type 2 density 7800\npair_style pdem/pmb 0.0030001\npair_coeff * * E 22.35e9 rho 2200 s0 5e-4\nrun 0\n",
     "of type 2 has mass"),
    # a horizon far beyond the body: ghosts without end (a hang on 2 ranks)
    ("pmb: horizon larger than the box", PD + "pair_style pdem/pmb 1e30\npair_coeff * * E 22.35e9 rho 2200 s0 5e-4\n"
     "run 0\n", "more than 100 times the box"),
    ("pmb: missing E", GOOD + "pair_coeff 1 1 rho 2200 s0 5e-4\n", "needs E, rho and one of s0 or G0"),
    ("pmb: zero E", GOOD + "pair_coeff 1 1 E 0 rho 2200 s0 5e-4\n", "keyword E expects a positive number"),
    ("pmb: negative rho", GOOD + "pair_coeff 1 1 E 1e9 rho -1 s0 5e-4\n", "keyword rho expects a positive number"),
    ("pmb: zero s0", GOOD + "pair_coeff 1 1 E 1e9 rho 2200 s0 0\n", "keyword s0 expects a positive number"),
    ("pmb: text G0", GOOD + "pair_coeff 1 1 E 1e9 rho 2200 G0 tough\n", "keyword G0 expects a number"),
    # A modulus near the largest double overflowed the micromodulus: NaN forces from the first step.
    ("pmb: E overflows the micromodulus", GOOD + "pair_coeff * * E 1e300 rho 2200 s0 5e-4\nrun 0\n",
     "is not a finite number: E is out of range"),
    ("pmb: dimension 2", PD.replace("units si\n", "units si\ndimension 2\n").replace("lattice sc 0.001", "lattice sq 0.001")
     .replace("region box block 0 4 0 4 0 4", "boundary p p p\nregion box block 0 4 0 4 -0.5 0.5")
     + PMB.replace("pair_coeff 1 1", "pair_coeff * *") + "run 0\n",
     "'dimension 2' is not supported"),
    ("pmb: yield above s0", GOOD + "pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 yield 2e-3\n", "must be below the critical"),
    # s0 from G0 = 10 J/m^2 at this horizon: sqrt(5 G0 / (9 K delta)), K = E/(3(1-2/4)), about 3.5e-4
    ("pmb: yield above s0 from G0", GOOD + "pair_coeff * * E 22.35e9 rho 2200 G0 10 yield 1e-2\nrun 0\n",
     "yield stretch 0.01 must be below the critical stretch"),
    ("pmb: respa", PD + PMB + "pair_coeff 2 2 E 22.35e9 rho 2200 s0 5e-4\nrun_style respa 2 2\nrun 0\n",
     "pdem/pmb does not support run_style respa"),
    ("pmb: two instances", PD + "pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/pmb 0.0030001\n"
     "pair_coeff 1 1 pdem/pmb 1 E 22.35e9 rho 2200 s0 5e-4\npair_coeff 2 2 pdem/pmb 2 E 22.35e9 rho 2200 s0 5e-4\n"
     "run 0\n", "may be used once per simulation"),
    ("pmb: Poisson ratio", GOOD + "pair_coeff 1 1 E 1e9 rho 2200 s0 1e-3 nu 0.3\n", "fixes Poisson's ratio at 1/4"),
    ("pmb: wrong mass", PD + PMB + "pair_coeff 2 2 E 22.35e9 rho 2200 s0 5e-4\nset type 1 mass 1.0\nrun 0\n",
     "has mass 1 but rho*volume"),
    ("pmb: atom style without volume", SPHERES + "pair_style pdem/pmb 0.003\npair_coeff * * E 1e9 rho 2200 s0 1e-3\nrun 0\n",
     "needs per-atom mass and volume"),
    ("pmb: type without coefficients", PD + PMB + "run 0\n", "All pair coeffs are not set"),
    # pair pdem/lps (the shared glue's checks are BondedPair's: one case each that they reach it)
    ("lps: no horizon", PD + "pair_style pdem/lps\n", "expected 'pair_style pdem/lps <horizon>"),
    ("lps: text horizon", PD + "pair_style pdem/lps wide\n", "must be a positive length"),
    ("lps: unknown influence", PD + "pair_style pdem/lps 0.003 influence cubic\n", "keyword influence expects inverse"),
    ("lps: nu 0.5", PD + "pair_style pdem/lps 0.0030001\npair_coeff 1 1 E 1e9 nu 0.5 rho 2200 s0 5e-4\n",
     "Poisson's ratio in (-1, 0.5)"),
    ("lps: missing nu", PD + "pair_style pdem/lps 0.0030001\npair_coeff 1 1 E 1e9 rho 2200 s0 5e-4\n",
     "needs E, nu, rho and s0"),
    ("lps: G0", PD + "pair_style pdem/lps 0.0030001\npair_coeff 1 1 E 1e9 nu 0.3 rho 2200 G0 10\n",
     "keyword G0 is pdem/pmb's"),
    ("lps: E overflows", PD + "pair_style pdem/lps 0.0030001\npair_coeff * * E 1e300 nu 0.3 rho 2200 s0 5e-4\nrun 0\n",
     "is not a finite number: E is out of range"),
    ("lps: horizon larger than the box", PD + "pair_style pdem/lps 1e30\npair_coeff * * E 1e9 nu 0.3 rho 2200 s0 5e-4\n"
     "run 0\n", "more than 100 times the box"),
    ("lps: wrong mass", PD + "pair_style pdem/lps 0.0030001\npair_coeff * * E 1e9 nu 0.3 rho 2200 s0 5e-4\n"
     "set type 1 mass 1.0\nrun 0\n", "has mass 1 but rho*volume"),
    ("lps: beside pdem/pmb", PD + "pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/lps 0.0030001\n"
     "pair_coeff 1 1 pdem/pmb E 22.35e9 rho 2200 s0 5e-4\npair_coeff 2 2 pdem/lps E 22.35e9 nu 0.3 rho 2200 s0 5e-4\n"
     "run 0\n", "may be used once per simulation, and not beside another bonded PD style"),
    ("lps: respa", PD + "pair_style pdem/lps 0.0030001\npair_coeff * * E 1e9 nu 0.3 rho 2200 s0 5e-4\n"
     "run_style respa 2 2\nrun 0\n", "pdem/lps does not support run_style respa"),
    # pair pdem/hertz/mindlin
    ("contact: unknown style keyword", SPHERES + "pair_style pdem/hertz/mindlin soft\n", "unknown keyword 'soft'"),
    ("contact: zero E", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 0 nu 0.3\n", "keyword E expects a positive"),
    ("contact: E overflows", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 1e400 nu 0.3\n",
     "keyword E expects a finite number"),
    ("contact: second E negative", PD + "pair_style pdem/hertz/mindlin\npair_coeff 1 2 E 70e9 -5 nu 0.25\n",
     "keyword E expects a positive number (Young's modulus, pressure units), got -5"),
    ("contact: respa", SPHERES + HM + "run_style respa 2 2\nrun 0\n", "pdem/hertz/mindlin does not support run_style respa"),
    ("contact: two instances", SPHERES + "pair_style hybrid/overlay pdem/hertz/mindlin pdem/hertz/mindlin\n"
     "pair_coeff * * pdem/hertz/mindlin 1 E 206e9 nu 0.28\npair_coeff * * pdem/hertz/mindlin 2 E 206e9 nu 0.28\n"
     "run 0\n", "may be used once per simulation"),
    ("contact: nu out of range", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 1e9 nu 0.5\n", "Poisson's ratio in (-1, 0.5)"),
    ("contact: restitution 0", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 1e9 nu 0.3 restitution 0\n", "in (0,1]"),
    ("contact: negative friction", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 1e9 nu 0.3 friction -0.1\n", ">= 0"),
    ("contact: missing value", SPHERES + "pair_style pdem/hertz/mindlin\npair_coeff * * E 1e9 nu 0.3 rolling\n", "needs a value"),
    ("contact: zero radius", SPHERES + HM + "set type 1 diameter 0.0\nrun 0\n", "contact needs both positive"),
    ("contact: no ghost velocities", SPHERES.replace("comm_modify vel yes\n", "") + HM + "run 0\n", "needs ghost velocities"),
    ("contact: atom style without radius", PD.replace("atom_style hybrid sphere peri", "atom_style peri")
     .replace("set type 1 diameter 0.001\n", "") + HM + "run 0\n", "needs sphere radius"),
    # A PD point with LAMMPS's default diameter (1 m) sent neighbor multi binning without end.
    ("contact: PD point radius beyond the horizon", PD + "pair_style hybrid/overlay pdem/pmb 0.0030001 pdem/hertz/mindlin\n"
     "pair_coeff * * pdem/pmb E 22.35e9 rho 2200 s0 5e-4\npair_coeff * * pdem/hertz/mindlin E 22.35e9 nu 0.25\n"
     "set atom 7 diameter 1.0\nneighbor 0.0001 multi\nrun 0\n", "PD type 1 has a contact radius of 0.5, beyond"),
    ("contact: fix deposit of PD points without a diameter", PD + "pair_style hybrid/overlay pdem/pmb 0.0030001 "
     "pdem/hertz/mindlin\npair_coeff * * pdem/pmb E 22.35e9 rho 2200 s0 5e-4\n"
     "pair_coeff * * pdem/hertz/mindlin E 22.35e9 nu 0.25\nregion top block 0 4 0 4 3.2 3.8\n"
     "fix d all deposit 1 1 10 12345 region top\nneighbor 0.0001 multi\nfix nve all nve\nrun 20\n",
     "PD type 1 has a contact radius of 0.5"),
    # A step of 1e300 ended in "Non-numeric atom coords" (issue #29 item 10).
    ("pmb: timestep 1e300", PD.replace("comm_modify", "boundary s s s\ncomm_modify") + PMB + "pair_coeff 2 2 E 22.35e9 rho 2200 s0 5e-4\nfix nve all nve\ntimestep 1e300\nrun 5\n",
     "timestep 1e+300 is more than 1000 times the PD stability limit"),
    ("contact: timestep 1e300", SPHERES + HM + "create_atoms 1 single 0.6 0.5 0.5 units box\nset type 1 diameter 0.01\n"
     "set type 1 density 7800\nset atom 1 vx 1\nset atom 2 vx -1\nfix nve all nve/sphere\ntimestep 1e300\nrun 5\n",
     "is more than 1000 times the contact resolution limit"),
    ("adapt: dtmax 1e300 with nothing to limit it", PD.replace("comm_modify", "boundary s s s\ncomm_modify") + PMB + "pair_coeff 2 2 E 22.35e9 rho 2200 s0 5e-4\n"
     "velocity all set 1 0 0 units box\nfix nve all nve\nfix a all pdem/adapt 1 pd off displace off dtmax 1e300\nrun 5\n",
     "none of the criteria that are on limits the time step"),
    # fix pdem/wall
    ("wall: no wall style", SPHERES + HM + "fix w all pdem/wall\n", "expected 'fix ID group pdem/wall"),
    ("wall: no material", SPHERES + HM + "fix w all pdem/wall zplane 0 NULL\n", "needs the wall's E and nu"),
    ("wall: in a periodic dimension", SPHERES + HM + "fix w all pdem/wall zplane 0 NULL E 206e9 nu 0.28\nrun 0\n",
     "a plane wall in a periodic dimension"),
    ("wall: through an atom", SPHERES.replace("comm_modify", "boundary f f f\ncomm_modify") + HM + "fix w all pdem/wall zplane 0.6 NULL E 206e9 nu 0.28\nfix nve all nve/sphere\n"
     "run 1\n", "has its centre at or beyond the lo wall zplane at 0.6"),
    ("wall: without the contact pair", SPHERES.replace("comm_modify", "boundary f f f\ncomm_modify") +
     "pair_style zero 0.01\npair_coeff * *\n"
     "fix w all pdem/wall zplane 0 NULL E 206e9 nu 0.28\nrun 0\n", "from pair style pdem/hertz/mindlin"),
    # fix pdem/adapt
    ("adapt: no N", SPHERES + HM + "fix a all pdem/adapt\n", "expected 'fix ID group pdem/adapt N"),
    ("adapt: dtmin above dtmax", SPHERES + HM + "fix a all pdem/adapt 1 dtmin 1e-6 dtmax 1e-8\n", "is larger than dtmax"),
    ("adapt: dtmin above the timestep", SPHERES + HM + "timestep 1e-8\nfix a all pdem/adapt 1 dtmin 1e-6\nrun 0\n",
     "dtmin 1e-06 is larger than dtmax 1e-08 (the deck's timestep"),
    ("adapt: timestep 0 and no dtmax", SPHERES + HM + "timestep 0\nfix a all pdem/adapt 1\nrun 0\n",
     "and that is 0: give 'dtmax t' or a positive timestep"),
    ("adapt: until negative", SPHERES + HM + "fix a all pdem/adapt 1 until -2e-6\n", "keyword until expects a number >= 0"),
    ("adapt: N overflows", SPHERES + HM + "fix a all pdem/adapt 99999999999\n", "must be a positive integer"),
    ("adapt: negative dtmin", SPHERES + HM + "fix a all pdem/adapt 1 dtmin -1\n", "keyword dtmin expects a positive"),
    ("adapt: pd safety above 1", SPHERES + HM + "fix a all pdem/adapt 1 pd 2\n", "in (0,1]"),
    ("adapt: every criterion off", SPHERES + HM + "fix a all pdem/adapt 1 pd off contact off displace off\nrun 0\n",
     "every criterion"),
    ("adapt: respa", SPHERES + HM + "run_style respa 2 2\nfix a all pdem/adapt 1\nrun 0\n", "does not support run_style respa"),
    # fix pdem/damage
    ("damage: no file", PD + PMB + "fix d all pdem/damage 10\n", "expected 'fix ID group pdem/damage N file.h5"),
    ("damage: wrong extension", PD + PMB + "fix d all pdem/damage 10 out.dat\n", "must end in .h5 or .hdf5"),
    ("damage: threshold 1", PD + PMB + "fix d all pdem/damage 10 out.h5 threshold 1\n", "in [0,1)"),
    ("damage: bad field", PD + PMB + "fix d all pdem/damage 10 out.h5 fields stress\n", "must be c_ID, f_ID or v_name"),
    ("damage: N overflows", PD + PMB + "fix d all pdem/damage 99999999999 out.h5\n", "must be a positive integer"),
    ("damage: compress level 12", PD + PMB + "fix d all pdem/damage 10 out.h5 compress 12\n",
     "keyword compress expects a deflate level 0-9"),
    ("damage: column overflows", PD + PMB + "fix d all pdem/damage 10 out.h5 fields c_s[99999999999]\n",
     "is too large"),
    ("damage: unknown compute", PD + PMB + "pair_coeff 2 2 E 1e9 rho 2200 s0 1e-3\nfix d all pdem/damage 10 out.h5 fields c_nope\nrun 0\n",
     "no compute with ID nope"),
    ("damage: atom style without x0", SPHERES + HM + "fix d all pdem/damage 10 out.h5\n", "needs the reference positions"),
    # the sidecar could not be written, or two fixes shared a file: both were silent
    ("output: sidecar path is a directory", PD + PMB + TYPE2 + "shell mkdir side.xmf\nfix d all pdem/output 10 side.h5\nrun 0\n",
     "cannot write its XDMF sidecar side.xmf"),
    ("output: two fixes on one file", PD + PMB + TYPE2 + "fix a all pdem/damage 10 same.h5\nfix b all pdem/output 20 ./same.h5\n"
     "run 0\n", "writes ./same.h5 too"),
    # HDF5's own error stack came before the message
    ("output: folder missing", PD + PMB + TYPE2 + "fix d all pdem/output 10 no/such/folder/x.h5\nrun 0\n",
     "cannot write its XDMF sidecar no/such/folder/x.xmf"),
    ("output: the HDF5 path is a directory", PD + "pair_style pdem/pmb 0.0012\npair_coeff * * E 22.35e9 rho 2200 s0 5e-4\n"
     "shell mkdir dir.h5\nfix d all pdem/output 10 dir.h5\nrun 0\n",
     "cannot create dir.h5"),
    # fix pdem/guard, compute pdem/damage/atom
    ("guard: no N", SPHERES + HM + "fix g all pdem/guard\n", "expected 'fix ID group pdem/guard N'"),
    ("guard: zero N", SPHERES + HM + "fix g all pdem/guard 0\n", "expected 'fix ID group pdem/guard N'"),
    ("guard: N overflows", SPHERES + HM + "fix g all pdem/guard 99999999999\n", "expected 'fix ID group pdem/guard N'"),
    ("damage/atom: argument", PD + PMB + "compute c all pdem/damage/atom 3\n", "it takes no arguments"),
    ("damage/atom: without pdem/pmb", SPHERES + HM + "compute c all pdem/damage/atom\nrun 0\n", "needs pair style pdem/pmb"),
    # compute pdem/fragments
    ("fragments: threshold 2", PD + PMB + "compute f all pdem/fragments damage_threshold 2\n", "in [0,1)"),
    ("fragments: min_points 0", PD + PMB + "compute f all pdem/fragments min_points 0\n", "a whole number >= 1"),
    ("fragments: min_points overflows", PD + PMB + "compute f all pdem/fragments min_points 99999999999999999999\n",
     "a whole number >= 1"),
    ("fragments: unknown keyword", PD + PMB + "compute f all pdem/fragments size 3\n", "unknown keyword 'size'"),
    ("fragments: without pdem/pmb", SPHERES + HM + "compute f all pdem/fragments\nthermo_style custom step c_f[1]\n"
     "run 0\n", "needs pair style pdem/pmb"),
    # incompatible decks, plugin file
    ("mix: stock peri/pmb with pdem damage", PD.replace("atom_style hybrid sphere peri", "atom_style peri")
     .replace("set type 1 diameter 0.001\n", "") + "pair_style peri/pmb\npair_coeff * * 1e22 0.003 5e-4 0.25\n"
     "compute c all pdem/damage/atom\nrun 0\n", "needs pair style pdem/pmb"),
    ("launcher: missing plugin file", "plugin load /nonexistent/pdemplugin-missing.so\nunits si\n", "cannot open plugin file"),
]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=str(ROOT / "build"))
    args = ap.parse_args()
    env = {"PDEM_BUILD_DIR": args.build}
    passed = failed = 0
    with tempfile.TemporaryDirectory() as tmp:
        for name, deck, expected in CASES:
            path = Path(tmp) / "in.case"
            path.write_text(deck)
            try:
                run = runner.run(path, cwd=tmp, env=env, timeout=60, check=False)
                out = run.stdout + run.stderr
                problems = []
                if run.returncode == 0:
                    problems.append("exit code 0")
                if run.returncode < 0 or "Segmentation" in out or "signal" in out.lower():
                    problems.append(f"crashed (exit {run.returncode})")
                if "ERROR" not in out and "pdem-lmp:" not in out:
                    problems.append("no ERROR line")
                if expected not in out:
                    problems.append(f"message lacks '{expected}'")
                if " nan " in out.lower() or "-nan" in out.lower():
                    problems.append("NaN in output")
                if "HDF5-DIAG" in out:
                    problems.append("HDF5's error stack in the output")
            except subprocess.TimeoutExpired:
                problems = ["hung (60 s)"]
                out = ""
            if problems:
                failed += 1
                print(f"FAIL {name}: {'; '.join(problems)}\n     {out.strip().splitlines()[-3:] if out else ''}")
            else:
                passed += 1
                line = next((l for l in out.splitlines() if "ERROR" in l or "pdem-lmp:" in l), "")
                print(f"ok   {name}: {line.strip()[:150]}")
    print(f"bad-input sweep: {len(CASES)} cases tried")
    print(f"{passed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
