#!/usr/bin/env python3
"""tools/pdem_profile.py and the plugin's section timers, on examples/sphere-on-plate (PD plate,
steel sphere, both pair styles, HDF5 output).

Checked:
- the windowed deck runs exactly the asked steps after a warm-up (the deck's own run is 800);
- every plugin section the deck exercises is reported: the row and list loops and the contact
  sections every step (setup included: steps + 1 calls), the HDF5 output at each of its steps;
- the plugin's sections fit inside LAMMPS's: pdem/pmb and the contact style are part of Pair, so
  their sum cannot exceed Pair's by more than the set-up evaluation that only the plugin counts;
- without PDEM_PROFILE the plugin prints no table (the timers cost nothing when off).
Run: python3 unittest/test_profile_tool.py (needs the built plugin: PDEM_BUILD_DIR or build/)
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROFILE = ROOT / "tools" / "pdem_profile.py"
DECK = ROOT / "examples" / "sphere-on-plate" / "in.sphere_plate"


class ProfileTool(unittest.TestCase):
    def test_window_and_sections(self):
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / "kept.log"
            out = subprocess.run([sys.executable, str(PROFILE), str(DECK), "--steps", "40", "--warmup", "10",
                                  "--outdir", tmp, "--keep-log", str(log)],
                                 capture_output=True, text=True, check=True).stdout
            text = log.read_text()
        self.assertRegex(out, r"in\.sphere_plate: 40 steps on 1 ranks")
        # Two runs: the warm-up and the window, each with its own plugin table.
        self.assertEqual(len(re.findall(r"^PDEM profile", text, re.M)), 2)
        rows = {m.group(1).strip(): (float(m.group(2)), int(m.group(3)))
                for m in re.finditer(r"^  ([a-z0-9 ]+?)\s+([0-9.]+)\s+[0-9.]+\s+[0-9. ]+?\s+[0-9.]+\s+(\d+)$", out, re.M)}
        for section in ("pmb rows", "pmb list", "contact pairs", "contact candidates"):
            self.assertIn(section, rows, out)
            self.assertEqual(rows[section][1], 41, f"{section}: one call per step and one at setup\n{out}")
        # fix pdem/damage writes every 100 steps: the window (steps 10-50) holds none.
        self.assertNotIn("hdf5 output", rows, out)
        pair = re.search(r"^Pair\s+([0-9.]+)", out, re.M)
        self.assertIsNotNone(pair, out)
        # The plugin's totals include the set-up evaluation (41 calls for 40 steps), which LAMMPS's
        # loop timer leaves out, and which is slower than a step (first touch of the arrays): 25%
        # over Pair is allowed; a section counted twice, or time outside Pair, would exceed it.
        inside = sum(rows[s][0] for s in ("pmb rows", "pmb list", "contact pairs", "contact candidates"))
        self.assertLessEqual(inside, float(pair.group(1)) * 1.25 + 0.05, out)
        self.assertGreater(rows["pmb rows"][0] + rows["pmb list"][0], 0.0, out)

    def test_output_section_counts_snapshots(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = subprocess.run([sys.executable, str(PROFILE), str(DECK), "--steps", "200", "--var", "outdir", tmp,
                                  "--outdir", tmp], capture_output=True, text=True, check=True).stdout
        rows = {m.group(1).strip(): int(m.group(2))
                for m in re.finditer(r"^  ([a-z0-9 ]+?)\s+[0-9.]+\s+[0-9.]+\s+[0-9. ]+?\s+[0-9.]+\s+(\d+)$", out, re.M)}
        # Snapshots at steps 0 (setup), 100 and 200.
        self.assertEqual(rows.get("hdf5 output"), 3, out)

    def test_no_table_without_the_variable(self):
        env = {k: v for k, v in os.environ.items() if k != "PDEM_PROFILE"}
        with tempfile.TemporaryDirectory() as tmp:
            res = subprocess.run([str(ROOT / "tools" / "pdem-lmp"), "-in", str(DECK), "-var", "steps", "5",
                                  "-var", "outdir", tmp, "-log", "none"],
                                 cwd=tmp, capture_output=True, text=True, env=env, check=True)
        self.assertIn("Loop time", res.stdout)
        self.assertNotIn("PDEM profile", res.stdout)


if __name__ == "__main__":
    unittest.main()
