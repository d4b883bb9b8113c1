#!/usr/bin/env python3
"""Tests of tools/pdem_cone_crack.py on synthetic point clouds with a known cone, written in the
HDF5 layout of fix pdem/damage (doc/fix_pdem_damage.md), and of how the brittle-cylinder
compare.py reads the logs of a run continued from restart files. Independent of LAMMPS.

usage: test_cone_crack_tool.py [-v]     (needs numpy, h5py, matplotlib)
"""
import importlib.util
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

TOOL = Path(__file__).resolve().parent.parent / "tools" / "pdem_cone_crack.py"
sys.path.insert(0, str(TOOL.parent))
from pdem import cone  # noqa: E402
from pdem.lattice import lattice_spacing  # noqa: E402
from pdem.snapshots import write_snapshot  # noqa: E402


def write_fix_file(path, snapshots):
    """snapshots: list of (step, time, x0, damage); layout of fix pdem/damage."""
    for step, time, x0, dmg in snapshots:
        write_snapshot(path, step, time, x0, dmg)


def brittle_compare():
    """examples/brittle-cylinder/compare.py as a module (an example script, not on sys.path)."""
    spec = importlib.util.spec_from_file_location(
        "brittle_compare", TOOL.parent.parent / "examples" / "brittle-cylinder" / "compare.py")
    compare = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compare)
    return compare


def run_tool(*args):
    out = subprocess.run([sys.executable, str(TOOL), *map(str, args)], capture_output=True, text=True)
    return out.returncode, out.stdout + out.stderr


class ConeGeometry(unittest.TestCase):
    def check_cone(self, alpha, ring_cells, depth_cells, dx=5e-4, shell=0.75):
        x0, dmg, truth = cone.synthetic_cone(alpha_deg=alpha, dx=dx, ring_cells=ring_cells,
                                             depth_cells=depth_cells, shell=shell)
        res = cone.measure(x0, dmg, centre=(0.0, 0.0))
        c = res["cone"]
        # Angle: the envelope of a straight band on a lattice; 2 deg covers the +-dx/2 rounding of
        # each layer's outer point over the fitted depth (>= 8 layers).
        self.assertAlmostEqual(c["angle_to_surface_deg"], alpha, delta=2.0)
        self.assertAlmostEqual(c["half_apex_angle_from_axis_deg"], 90.0 - alpha, delta=2.0)
        self.assertTrue(c["flaring"])
        self.assertGreater(c["r_squared"], 0.95)
        # Depth: the band ends at depth_cells layers.
        self.assertAlmostEqual(res["depth"], truth["depth"], delta=0.5 * dx + 1e-12)
        # Ring radius: the outer edge of the band at the surface, between the cone line and
        # shell / sin(alpha) + dx/2 outside it.
        band = truth["shell"] / np.sin(np.radians(alpha)) + 0.5 * dx
        self.assertGreaterEqual(res["ring_radius"], truth["ring"] - 0.5 * dx)
        self.assertLessEqual(res["ring_radius"], truth["ring"] + band)
        # Volume: every point above the threshold, one lattice cell each.
        self.assertAlmostEqual(res["damaged_volume"], np.count_nonzero(dmg > 0.5) * dx ** 3, delta=1e-18)
        # The spalled bottom layer is damaged but not connected to the impact site.
        bottom = x0[:, 2] < 1e-12
        self.assertEqual(res["cluster_points"], np.count_nonzero((dmg > 0.5) & ~bottom))

    def test_shallow_hertzian_cone(self):
        self.check_cone(22.0, ring_cells=5, depth_cells=8)

    def test_45_degree_cone(self):
        self.check_cone(45.0, ring_cells=4, depth_cells=10)

    def test_steep_cone(self):
        self.check_cone(65.0, ring_cells=6, depth_cells=12)

    def test_spacing_units(self):
        # The same cone on a 1 mm lattice: angles do not depend on the spacing.
        self.check_cone(30.0, ring_cells=5, depth_cells=9, dx=1e-3)

    def test_bowl_is_not_a_cone(self):
        i = np.arange(-20, 21)
        I, J, K = np.meshgrid(i, i, np.arange(15), indexing="ij")
        x0 = np.column_stack([I.ravel(), J.ravel(), K.ravel()]).astype(float) * 1e-3
        rr = np.sqrt(x0[:, 0] ** 2 + x0[:, 1] ** 2 + (x0[:, 2] - 14e-3) ** 2)
        res = cone.measure(x0, np.where(rr <= 8e-3, 1.0, 0.0), centre=(0.0, 0.0))
        self.assertFalse(res["cone"]["flaring"])
        self.assertGreater(res["cone"]["angle_to_surface_deg"], 90.0)

    def test_no_damage_at_impact_site(self):
        x0, dmg, _ = cone.synthetic_cone()
        res = cone.measure(x0, np.zeros_like(dmg), centre=(0.0, 0.0))
        self.assertEqual(res["damaged_points"], 0)
        self.assertIsNone(res["cone"])

    def test_threshold_option(self):
        # The band has damage 0.8: a threshold of 0.85 leaves only the crushed core and the spall.
        x0, dmg, _ = cone.synthetic_cone(spall=False)
        res = cone.measure(x0, dmg, threshold=0.85, centre=(0.0, 0.0))
        self.assertEqual(res["damaged_points"], np.count_nonzero(dmg > 0.85))
        self.assertLessEqual(res["depth"], 2 * 5e-4 + 1e-12)

    def test_lattice_spacing(self):
        x0, _, truth = cone.synthetic_cone(dx=7.5e-4)
        self.assertAlmostEqual(lattice_spacing(x0), 7.5e-4, delta=1e-15)


class CommandLine(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def test_self_test(self):
        rc, out = run_tool("--self-test")
        self.assertEqual(rc, 0, out)
        self.assertIn("self-test: PASS", out)

    def test_file_json_and_pictures(self):
        x0, dmg, truth = cone.synthetic_cone(alpha_deg=30.0)
        # Shift the body: the axis and surface come from the reference extent by default.
        shift = np.array([0.01, -0.02, 0.005])
        write_fix_file(self.dir / "cyl.h5", [(0, 0.0, x0 + shift, np.zeros_like(dmg)), (500, 5e-6, x0 + shift, dmg)])
        rc, out = run_tool(self.dir / "cyl.h5", "--json", self.dir / "cone.json", "--png", self.dir, "--view3d")
        self.assertEqual(rc, 0, out)
        res = json.loads((self.dir / "cone.json").read_text())
        self.assertEqual(res["snapshot"], "step_000000000500")
        self.assertAlmostEqual(res["cone"]["angle_to_surface_deg"], 30.0, delta=2.0)
        self.assertAlmostEqual(res["surface"], truth["surface"] + shift[2], delta=1e-12)
        self.assertIn("cone angle to the surface, deg", out)
        self.assertGreater((self.dir / "cyl_step_000000000500_cone.png").stat().st_size, 0)
        self.assertGreater((self.dir / "cyl_step_000000000500_3d.png").stat().st_size, 0)

    def test_thresholded_file_needs_axis_and_surface(self):
        # A 'threshold 0.0' file holds only damaged points: the reference extent is not the body's,
        # so --centre and --surface must be given; with them the result is the full file's.
        x0, dmg, truth = cone.synthetic_cone(alpha_deg=40.0, noise=0.0)
        keep = dmg > 0.0
        write_fix_file(self.dir / "full.h5", [(100, 1e-6, x0, dmg)])
        write_fix_file(self.dir / "thr.h5", [(100, 1e-6, x0[keep], dmg[keep])])
        rc1, _ = run_tool(self.dir / "full.h5", "--json", self.dir / "full.json", "--centre", "0,0",
                          "--seed-radius", 0.005)
        rc2, _ = run_tool(self.dir / "thr.h5", "--json", self.dir / "thr.json", "--centre", "0,0",
                          "--surface", truth["surface"], "--spacing", truth["dx"], "--seed-radius", 0.005)
        self.assertEqual((rc1, rc2), (0, 0))
        full = json.loads((self.dir / "full.json").read_text())
        thr = json.loads((self.dir / "thr.json").read_text())
        for key in ("ring_radius", "depth", "damaged_volume"):
            self.assertAlmostEqual(full[key], thr[key], delta=1e-12)
        self.assertAlmostEqual(full["cone"]["slope"], thr["cone"]["slope"], delta=1e-12)

    def test_all_steps(self):
        x0, dmg, _ = cone.synthetic_cone()
        write_fix_file(self.dir / "s.h5", [(0, 0.0, x0, np.zeros_like(dmg)), (10, 1e-7, x0, dmg)])
        rc, out = run_tool(self.dir / "s.h5", "--step", "all", "--centre", "0,0", "--json", self.dir / "all.json")
        self.assertEqual(rc, 0, out)
        res = json.loads((self.dir / "all.json").read_text())
        self.assertEqual(len(res), 2)
        self.assertIsNone(res[0]["cone"])
        self.assertIsNotNone(res[1]["cone"])


class BrittleCompareLogs(unittest.TestCase):
    """examples/brittle-cylinder/compare.py reads the contact force of a run continued from a
    restart file from log.lammps and log.lammps.2: the continuation repeats the steps after its
    restart file (here from t = 3), and its rows replace the first log's from there on."""

    @staticmethod
    def log(path, rows):
        lines = ["LAMMPS (22 Jul 2025)", "   Step          Time            Dt             fz"]
        lines += [f"{10 * k:10d} {t:g} 1e-08 {fz:g}" for k, (t, fz) in enumerate(rows)]
        lines += ["Loop time of 1.0 on 1 procs for 50 steps with 10 atoms", "Total wall time: 0:00:01"]
        path.write_text("\n".join(lines) + "\n")

    def test_continuation_rows_replace_the_repeated_ones(self):
        compare = brittle_compare()
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / "log.lammps"
            self.log(log, [(0, 0.0), (1, 1.0), (2, 2.0), (3, 3.0), (4, 4.0), (5, 5.0)])
            self.assertEqual(compare.thermo_rows(log), [(t, float(t)) for t in range(6)])
            self.log(Path(tmp) / "log.lammps.2", [(3, -3.0), (4, -4.0), (5, -5.0), (6, -6.0)])
            self.assertEqual(compare.thermo_rows(log), [(0, 0.0), (1, 1.0), (2, 2.0), (3, -3.0), (4, -4.0),
                                                        (5, -5.0), (6, -6.0)])
            # A third part is found only after the second (.2, .3, ...).
            self.log(Path(tmp) / "log.lammps.3", [(6, 60.0), (7, 70.0)])
            self.assertEqual(compare.thermo_rows(log)[-3:], [(5, -5.0), (6, 60.0), (7, 70.0)])


class BrittleCompareMirrorPlanes(unittest.TestCase):
    """compare.py's split of the far half's damage: on the mirror planes x = 0, y = 0 or elsewhere.
    A 9 x 9 x 9 lattice (dx 1, top layer z = 8): in the far half (z < 4) damage 0.9 on the plane
    x = 0 (9 x 4 = 36 points) and at 3 points off every mirror plane; damage 0.4 (below the
    threshold) on y = 0; damage 0.9 in the near half (not counted)."""

    def test_counts(self):
        compare = brittle_compare()
        g = np.arange(-4, 5, dtype=float)
        x0 = np.array([(x, y, z) for z in range(9) for y in g for x in g])
        dmg = np.zeros(len(x0))
        far = x0[:, 2] < 4
        dmg[far & (x0[:, 0] == 0)] = 0.9
        dmg[far & (x0[:, 1] == 0) & (x0[:, 0] != 0)] = 0.4
        for x, y, z in [(1, 2, 0), (-3, 1, 2), (2, -4, 3)]:
            dmg[(x0[:, 0] == x) & (x0[:, 1] == y) & (x0[:, 2] == z)] = 0.9
        dmg[(x0[:, 2] >= 5) & (x0[:, 0] == 2)] = 0.9
        self.assertEqual(compare.mirror_plane_split(x0, dmg, 0.5, {"ztop": 8.0, "dx": 1.0}), (36, 3))


if __name__ == "__main__":
    unittest.main()
