#!/usr/bin/env python3
"""tools/pdem_damage_extent.py on a synthetic fix pdem/damage file whose answers are known by hand.

The body: a simple cubic lattice, dx = 1 mm, sites at (i + 1/2) dx, a cylinder of radius 10 mm and
12 layers (z = 0.5 ... 11.5 mm, top face 12 mm), four plies by z: type 1 (top) layers 10-11,
type 2 layers 8-9, type 3 layers 4-7, type 4 layers 0-3. Damage:
- 1 inside the half ball of radius 4.6 mm about the impact point (0, 0, 12 mm) -> the zone;
- 1 in a blob of points at the bottom rim, not connected to it (a spall) -> in the zone by
  default (every point above the threshold), left out with connected=True (--connected);
- 0.4 in a ring around the half ball -> below the 0.5 threshold, ignored (0.3 threshold: counted).
Hand results for the connected zone (lattice points nearest the axis are at x, y = +-0.5 mm):
- depth: (12 - z)^2 <= 4.6^2 - 0.5 = 20.66 gives z >= 7.455, deepest layer 7.5, depth 12 - 7.0 = 5 mm
- radius: top layer 11.5: r^2 <= 21.16 - 0.25, largest lattice r = |(4.5, 0.5)| = 4.5277 mm
- section through the axis (layer y = +-0.5 mm): x from -4.5 to 4.5 mm, width 9 mm, depth 5 mm
- without ply 1 (top face 10 mm): depth 10 - 7 = 3 mm; top layer 9.5: r^2 <= 21.16 - 6.25,
  largest lattice r = |(3.5, 1.5)| = 3.8079 mm
Run: python3 unittest/test_damage_extent_tool.py (needs numpy, h5py, matplotlib)
"""
import json
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

import numpy as np

TOOLS = Path(__file__).resolve().parents[1] / "tools"
sys.path.insert(0, str(TOOLS))
from pdem import extent as tool  # noqa: E402
from pdem.lattice import lattice_spacing  # noqa: E402
from pdem.snapshots import read_snapshot, write_snapshot  # noqa: E402

DX = 1e-3
RHO = [1400.0, 1100.0, 1120.0, 1120.0]


def synthetic(path, threshold_ring=0.4):
    g = np.arange(-10, 10) + 0.5
    xs, ys, zs = np.meshgrid(g * DX, g * DX, (np.arange(12) + 0.5) * DX, indexing="ij")
    x0 = np.column_stack([xs.ravel(), ys.ravel(), zs.ravel()])
    x0 = x0[np.hypot(x0[:, 0], x0[:, 1]) <= 10 * DX]
    layer = np.rint(x0[:, 2] / DX - 0.5).astype(int)
    types = np.select([layer >= 10, layer >= 8, layer >= 4], [1, 2, 3], 4)
    dist = np.linalg.norm(x0 - [0.0, 0.0, 12 * DX], axis=1)
    damage = np.where(dist <= 4.6 * DX, 1.0, 0.0)
    damage[(dist > 4.6 * DX) & (dist <= 6.0 * DX)] = threshold_ring
    blob = (layer == 0) & (x0[:, 0] > 7 * DX) & (np.abs(x0[:, 1]) < 2 * DX)
    damage[blob] = 1.0
    for step, scale in ((0, 0.0), (100, 1.0)):
        write_snapshot(path, step, step * 1e-8, x0, damage * scale, type=types.astype(np.int64), x=x0 + scale * 1e-5)
    return x0, types, damage, blob, dist


class LaminateCompare(unittest.TestCase):
    """examples/laminated-plate/compare.py on the synthetic body: with no damage in either file
    (step 0), the Fig. 20 row "more on ply 2" must fail (0 against 0 shows nothing), not pass as
    an infinite ratio; with damage in both (step 100, the same file twice) the ratio is exactly 1."""

    def test_more_on_ply2_needs_damage(self):
        compare = TOOLS.parent / "examples" / "laminated-plate" / "compare.py"
        with tempfile.TemporaryDirectory() as tmp:
            f = Path(tmp) / "synthetic.h5"
            synthetic(f)
            for step, verdict, ratio in (("0", "FAIL", "xnan"), ("100", "FAIL", "x1.000")):
                out = subprocess.run([sys.executable, str(compare), str(f), str(f), "--step", step],
                                     capture_output=True, text=True)
                line = next(ln for ln in out.stdout.splitlines() if ln.startswith("more on ply 2"))
                self.assertEqual(line.split()[-1], verdict, line)
                self.assertIn(ratio, line)
                self.assertEqual(out.returncode, 1)


class DamageExtent(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.file = Path(cls.tmp.name) / "synthetic.h5"
        cls.x0, cls.types, cls.damage, cls.blob, cls.dist = synthetic(cls.file)
        cls.snap = read_snapshot(cls.file)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_last_snapshot_and_spacing(self):
        self.assertEqual(self.snap["step"], 100)
        self.assertAlmostEqual(lattice_spacing(self.snap["x0"]), DX, places=12)
        first = read_snapshot(self.file, 0)
        self.assertEqual(tool.measure(first)["damaged"], 0)
        self.assertEqual(tool.measure(first)["depth"], 0.0)

    def test_depth_width_and_connected_zone(self):
        m = tool.measure(self.snap, rho=RHO, connected=True)
        self.assertAlmostEqual(m["top"], 12 * DX, places=12)
        self.assertAlmostEqual(m["depth"], 5 * DX, places=12)
        self.assertAlmostEqual(m["radius"], np.hypot(4.5, 0.5) * DX, places=12)
        self.assertAlmostEqual(m["width"], 2 * np.hypot(4.5, 0.5) * DX, places=12)
        ball = self.dist <= 4.6 * DX
        self.assertEqual(m["damaged"], int(ball.sum()))
        self.assertEqual(m["damaged_all"], int(ball.sum() + self.blob.sum()))
        self.assertAlmostEqual(m["volume"], ball.sum() * DX ** 3, places=15)
        # Section: the layer y = -0.5 or +0.5 mm (both are nearest the centre); top layer r^2 = x^2 + 0.25 <= 20.91, so |x| <= 4.5: span 9 mm; depth as in 3D.
        self.assertAlmostEqual(abs(m["section_y"]), 0.5 * DX, places=12)
        self.assertAlmostEqual(m["section_width"], 9 * DX, places=12)
        self.assertAlmostEqual(m["section_depth"], 5 * DX, places=12)

    def test_per_ply(self):
        m = tool.measure(self.snap, rho=RHO, connected=True)
        ball = self.dist <= 4.6 * DX
        total_mass = 0.0
        for p in m["plies"]:
            t = p["type"]
            inply = ball & (self.types == t)
            self.assertEqual(p["points"], int((self.types == t).sum()))
            self.assertEqual(p["damaged"], int(inply.sum()))
            self.assertAlmostEqual(p["mass"], inply.sum() * DX ** 3 * RHO[t - 1], places=15)
            radial = np.hypot(self.x0[:, 0], self.x0[:, 1])
            self.assertAlmostEqual(p["radius"], radial[inply].max() if inply.any() else 0.0, places=12)
            total_mass += p["mass"]
        self.assertAlmostEqual(m["mass"], total_mass, places=15)
        by_type = {p["type"]: p for p in m["plies"]}
        self.assertEqual(by_type[4]["damaged"], 0)                    # the blob is not connected
        self.assertAlmostEqual(by_type[1]["top_layer_radius"], np.hypot(4.5, 0.5) * DX, places=12)
        self.assertAlmostEqual(by_type[2]["top_layer_radius"], np.hypot(3.5, 1.5) * DX, places=12)
        self.assertAlmostEqual(by_type[1]["z_top"], 12 * DX, places=12)
        self.assertAlmostEqual(by_type[3]["z_bottom"], 4 * DX, places=12)

    def test_all_points_and_threshold(self):
        m = tool.measure(self.snap)                                   # default: every damaged point
        self.assertFalse(m["connected"])
        self.assertEqual(m["damaged"], m["damaged_all"])
        self.assertEqual(m["damaged"], int((self.dist <= 4.6 * DX).sum() + self.blob.sum()))
        self.assertAlmostEqual(m["depth"], 12 * DX, places=12)       # the blob reaches the bottom
        radial = np.hypot(self.x0[:, 0], self.x0[:, 1])
        self.assertAlmostEqual(m["radius"], radial[self.blob].max(), places=12)
        by_type = {p["type"]: p for p in m["plies"]}
        self.assertEqual(by_type[4]["damaged"], int(self.blob.sum()))
        low = tool.measure(self.snap, threshold=0.3, connected=True)  # the 0.4 ring joins the zone
        ring = self.dist <= 6.0 * DX
        self.assertEqual(low["damaged"], int(ring.sum()))

    def test_drop_top_ply(self):
        self.assertEqual(tool.top_ply_type(self.snap), 1)
        m = tool.measure(self.snap, drop_types=[1], connected=True)
        self.assertAlmostEqual(m["top"], 10 * DX, places=12)
        self.assertAlmostEqual(m["depth"], 3 * DX, places=12)
        self.assertEqual([p["type"] for p in m["plies"]], [2, 3, 4])
        self.assertEqual(m["points"], int((self.types != 1).sum()))
        ball = (self.dist <= 4.6 * DX) & (self.types != 1)
        self.assertEqual(m["damaged"], int(ball.sum()))
        self.assertAlmostEqual(m["radius"], np.hypot(3.5, 1.5) * DX, places=12)

    def test_command_line_table_json_and_pictures(self):
        out = Path(self.tmp.name) / "png"
        js = Path(self.tmp.name) / "m.json"
        run = subprocess.run([sys.executable, str(TOOLS / "pdem_damage_extent.py"), str(self.file), "--drop-top-ply", "--connected",
                              "--rho", ",".join(map(str, RHO)), "--png", str(out), "--json", str(js)],
                             capture_output=True, text=True, check=True)
        self.assertIn("depth 3.000 mm", run.stdout)
        self.assertIn(f"radius {np.hypot(3.5, 1.5):.3f} mm", run.stdout)
        self.assertIn("dropped type(s) 1", run.stdout)
        for name in ("synthetic_drop1_section.png", "synthetic_drop1_top.png"):
            self.assertGreater((out / name).stat().st_size, 1000, name)
        self.assertAlmostEqual(json.loads(js.read_text())["depth"], 3 * DX, places=12)
        bad = subprocess.run([sys.executable, str(TOOLS / "pdem_damage_extent.py"), str(self.file), "--step", "7"],
                             capture_output=True, text=True)
        self.assertNotEqual(bad.returncode, 0)
        self.assertIn("no snapshot step_000000000007", bad.stderr)


if __name__ == "__main__":
    unittest.main()
