#!/usr/bin/env python3
"""Tests of the tools' shared package tools/pdem on synthetic data whose answers are known: thermo
logs, launcher runs (a stand-in launcher, and the real one when the plugin is built), fix
pdem/damage HDF5 snapshots, lattice spacing and the 26-neighbour flood fill.

The log and runner tests need only the standard library; the snapshot and lattice tests need
numpy and h5py (skipped without them).
usage: test_tools_package.py [-v]
"""
import os
import stat
import subprocess
import sys
import tempfile
import unittest
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
from pdem import cases, decks, logs, runner  # noqa: E402

try:
    import h5py
    import numpy as np
except ImportError:
    h5py = np = None

# Two runs as LAMMPS logs them: a run 0 with one thermo line, then a run with a warning inside its
# table, the timing breakdown and pdem/pmb's bond line; then a third run cut short.
LOG = """LAMMPS (22 Jul 2025 - Update 4)
print "brittle-cylinder: speed ${speed} dx 0.0005"
brittle-cylinder: speed 80 dx 0.0005
pdem/pmb: built 1200 bonds, 60.0 per point, 96000 bytes = 80.0 bytes per bond
Per MPI rank memory allocation (min/avg/max) = 10.5 | 11 | 12.25 Mbytes
   Step          Time            fz
         0   0              0
Loop time of 0.001 on 2 procs for 0 steps with 20 atoms

Per MPI rank memory allocation (min/avg/max) = 20.5 | 21 | 22.5 Mbytes
   Step          Time            fz
         0   0              0
        10   1e-07          5.5
WARNING: three words
        20   2e-07          7.25
Loop time of 0.5 on 2 procs for 20 steps with 20 atoms

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0.3        | 0.4        | 0.45       |   1.0 | 80.00
Neigh   | 0.01       | 0.02       | 0.03       |   1.0 |  4.00
Other   |            | 0.05       |            |       | 10.00
brittle-cylinder: speed 160 dx 0.0005 pv no
   Step          Time            fz         c_x
        20   2e-07          7.25           1
        30   3e-07          8.5            2
"""


class ThermoLogs(unittest.TestCase):
    def test_tables(self):
        tables = logs.thermo_tables(LOG)
        self.assertEqual([t.columns for t in tables], [["Step", "Time", "fz"]] * 2 + [["Step", "Time", "fz", "c_x"]])
        self.assertEqual([len(t) for t in tables], [1, 3, 2])
        self.assertEqual([t.complete for t in tables], [True, True, False])
        self.assertEqual(tables[1].rows, [(0.0, 0.0, 0.0), (10.0, 1e-7, 5.5), (20.0, 2e-7, 7.25)])
        self.assertEqual(tables[2].column("c_x"), [1.0, 2.0])
        self.assertEqual(tables[2].dicts()[1], {"Step": 30.0, "Time": 3e-7, "fz": 8.5, "c_x": 2.0})

    def test_log_rows_and_last_table(self):
        log = logs.Log(LOG)
        self.assertEqual(log.last_table().select("Step", "c_x"), [(20.0, 1.0), (30.0, 2.0)])
        # Every table with the columns, run after run.
        self.assertEqual(log.rows("Time", "fz"), [(0.0, 0.0), (0.0, 0.0), (1e-7, 5.5), (2e-7, 7.25), (2e-7, 7.25),
                                                  (3e-7, 8.5)])
        self.assertEqual(log.rows("c_x"), [(1.0,), (2.0,)])
        self.assertEqual(len(log.dicts()), 6)
        self.assertIsNone(logs.Log("no table here\n").last_table())

    def test_loops_sections_bonds_memory(self):
        log = logs.Log(LOG)
        self.assertEqual(log.loops(), [logs.Loop(0.001, 2, 0, 20), logs.Loop(0.5, 2, 20, 20)])
        self.assertEqual(log.bonds(), (1200, 80.0))
        self.assertEqual(log.memory_mb(), [12.25, 22.5])
        sec = logs.sections(LOG)
        self.assertEqual(sec["Pair"], (0.3, 0.4, 0.45))
        self.assertEqual(sec["Neigh"], (0.01, 0.02, 0.03))
        self.assertEqual(sec["Other"][1], 0.05)
        cost = log.step_cost()
        self.assertAlmostEqual(cost["step_s"], 0.5 / 20, places=15)
        self.assertAlmostEqual(cost["pair_s"], 0.4 / 20, places=15)
        self.assertEqual((cost["steps"], cost["atoms"], cost["procs"], cost["bonds"], cost["mem_mb"]),
                         (20, 20, 2, 1200, 22.5))
        self.assertIsNone(logs.Log(LOG.split("Per MPI rank memory allocation (min/avg/max) = 20.5")[0]).step_cost())

    def test_tagged_values(self):
        # The last such line wins; the echoed print command does not count; numbers become floats.
        self.assertEqual(logs.tagged_values(LOG, "brittle-cylinder:"), {"speed": 160.0, "dx": 0.0005, "pv": "no"})
        self.assertIsNone(logs.tagged_values(LOG, "oblique-impact:"))

    def test_continued_rows(self):
        with tempfile.TemporaryDirectory() as tmp:
            log = Path(tmp) / "log.lammps"

            def write(path, rows):
                body = "".join(f"{10 * k} {t:g} {f:g}\n" for k, (t, f) in enumerate(rows))
                path.write_text(f"Step Time fz\n{body}Loop time of 1 on 1 procs for 5 steps with 3 atoms\n")

            write(log, [(0, 0), (1, 1), (2, 2), (3, 3)])
            write(Path(tmp) / "log.lammps.2", [(2, -2), (3, -3), (4, -4)])
            write(Path(tmp) / "log.lammps.4", [(9, 9)])          # no .3: not a continuation of this run
            self.assertEqual(logs.continuation_logs(log), [log, Path(tmp) / "log.lammps.2"])
            self.assertEqual(logs.continued_rows(log, ("Time", "fz")), [(0, 0), (1, 1), (2, -2), (3, -3), (4, -4)])


class StandardLibraryOnly(unittest.TestCase):
    def test_modules_for_bare_python_import_no_numpy(self):
        # examples/wave-bar/summarize.py and tools/pdem_profile.py run under a bare python3.
        code = ("import sys; sys.path.insert(0, sys.argv[1]); import pdem.logs, pdem.runner, pdem.cases, pdem.decks; "
                "bad = [m for m in ('numpy', 'h5py', 'matplotlib') if m in sys.modules]; "
                "sys.exit('imported ' + ', '.join(bad) if bad else 0)")
        res = subprocess.run([sys.executable, "-c", code, str(ROOT / "tools")], capture_output=True, text=True)
        self.assertEqual(res.returncode, 0, res.stderr)


FAKE_LAUNCHER = """#!/usr/bin/env python3
# Stands in for tools/pdem-lmp: writes a small log (to -log FILE, or to stdout with -log none) and
# exits with the status given by '-var status N'.
import sys
args = sys.argv[1:]
vars = {args[k + 1]: args[k + 2] for k in range(len(args) - 2) if args[k] == "-var"}
log = args[args.index("-log") + 1]
text = "args: " + " ".join(args) + "\\nStep Time\\n0 0\\n5 1e-6\\nLoop time of 2.0 on 1 procs for 5 steps with 7 atoms\\n"
if int(vars.get("status", 0)):
    text += "ERROR: the deck asked for it\\n"
if log == "none":
    sys.stdout.write(text)
else:
    open(log, "w").write(text)
sys.stderr.write("stderr line\\n")
sys.exit(int(vars.get("status", 0)))
"""


class Runner(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        fake = Path(self.tmp.name) / "fake-lmp"
        fake.write_text(FAKE_LAUNCHER)
        fake.chmod(fake.stat().st_mode | stat.S_IXUSR)
        self.saved, runner.LAUNCHER = runner.LAUNCHER, fake

    def tearDown(self):
        runner.LAUNCHER = self.saved
        self.tmp.cleanup()

    def test_command(self):
        cmd = runner.command("in.x", 2, {"a": 1, "b": "two"}, log="out.log", screen="none", args=["-echo", "none"])
        self.assertEqual(cmd[1:], ["-np", "2", "-in", "in.x", "-log", "out.log", "-screen", "none", "-var", "a", "1",
                                   "-var", "b", "two", "-echo", "none"])
        self.assertEqual(runner.command("in.x", 1, [("a", 3)])[1:], ["-in", "in.x", "-log", "none", "-var", "a", "3"])

    def test_run_reads_the_log_file_or_stdout(self):
        log = Path(self.tmp.name) / "log.lammps"
        res = runner.run("in.deck", variables={"x": 1}, log=log)
        self.assertEqual(res.returncode, 0)
        self.assertEqual(res.log.last_table().rows, [(0.0, 0.0), (5.0, 1e-6)])
        self.assertEqual(res.step_cost()["step_s"], 0.4)
        self.assertGreaterEqual(res.wall_s, 0.0)
        # -log none: the log is the screen output; deck text runs in a scratch folder.
        res = runner.run(text="units si\n")
        deck = Path(res.log.text.split()[2])
        self.assertEqual(deck.name, "in.deck")
        self.assertTrue(deck.parent.name.startswith("pdem-run-"))
        self.assertFalse(deck.exists())                                   # the scratch folder is gone
        self.assertEqual(res.log.loops()[0].atoms, 7)

    def test_failure_quotes_the_tail(self):
        with self.assertRaises(runner.RunError) as ctx:
            runner.run("in.deck", variables={"status": 3})
        msg = str(ctx.exception)
        self.assertIn("in.deck -log none -var status 3 failed (exit 3)", msg)
        self.assertIn("ERROR: the deck asked for it", msg)
        self.assertIn("stderr line", msg)
        res = runner.run("in.deck", variables={"status": 1}, check=False)
        self.assertEqual(res.returncode, 1)
        self.assertIsInstance(res.error(), runner.RunError)

    def test_step_cost_without_a_run(self):
        res = runner.run("in.deck", args=["-nothing"], check=False)
        res.log = logs.Log("no loop line\n")
        with self.assertRaises(runner.RunError):
            res.step_cost()


@unittest.skipUnless((Path(os.environ.get("PDEM_BUILD_DIR", ROOT / "build")) / "pdem-host.env").exists(),
                     "the plugin is not built")
class RealLauncher(unittest.TestCase):
    def test_tiny_deck(self):
        deck = ("units si\natom_style atomic\nregion box block 0 1 0 1 0 1\ncreate_box 1 box\n"
                "create_atoms 1 single 0.5 0.5 0.5 units box\nmass 1 1.0\nthermo_style custom step time\n"
                "thermo 5\nrun 10\n")
        res = runner.run(text=deck)
        self.assertEqual(res.log.last_table().column("Step"), [0.0, 5.0, 10.0])
        self.assertEqual(res.step_cost()["atoms"], 1)
        with self.assertRaises(runner.RunError) as ctx:
            runner.run(text="units si\nno_such_command\n")
        self.assertIn("Unknown command", str(ctx.exception))


class Decks(unittest.TestCase):
    def test_block_and_sphere(self):
        text = decks.pd_block_and_sphere("-1 5 -1 5 -1 9", "0 4 0 4 0 2", "2.2e-6", "0.002 0.002 0.006", "0.004")
        self.assertIn("region target block 0 4 0 4 0 2\n", text)
        self.assertIn("create_atoms 2 single 0.002 0.002 0.006 units box\n", text)
        self.assertIn("set type 1 mass 2.2e-6\n", text)


class NormalImpactTable(unittest.TestCase):
    def test_table1(self):
        # (time, z, vz, fz, plate_min_dz): the sphere starts 1 um above the touch, touches from
        # row 1 to row 3, leaves at 2 m/s.
        rows = [(0.0, 1e-3 + 1e-6, -5.0, 0.0, 0.0), (1e-6, 0.99e-3, -3.0, 100.0, -1e-6),
                (2e-6, 0.97e-3, 0.0, 300.0, -4e-6), (3e-6, 0.98e-3, 1.5, 50.0, -2e-6), (4e-6, 1.0e-3, 2.0, 0.0, 0.0)]
        q = cases.normal_impact_table1(rows)
        self.assertAlmostEqual(q["impactor_max_displacement_mm"], 0.03, places=12)
        self.assertEqual(q["impactor_rebound_velocity_m_s"], 2.0)
        self.assertAlmostEqual(q["max_contact_force_kN"], 0.3, places=12)
        self.assertAlmostEqual(q["plate_max_displacement_mm"], 4e-3, places=12)
        self.assertAlmostEqual(q["contact_time_us"], 2.0, places=9)
        self.assertTrue(q["ended"])
        with self.assertRaises(ValueError):
            cases.normal_impact_table1([r[:3] + (0.0, 0.0) for r in rows])


@unittest.skipIf(h5py is None, "needs numpy and h5py")
class Snapshots(unittest.TestCase):
    """Files written with h5py directly in fix pdem/damage's layout (not with the package's writer)."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.file = Path(self.tmp.name) / "out.h5"
        self.x0 = np.array([[0.0, 0.0, 0.0], [1e-3, 0.0, 0.0], [0.0, 1e-3, 0.0]])
        with h5py.File(self.file, "w") as h5:
            for step, time, dmg in ((200, 2e-6, 0.5), (0, 0.0, 0.0), (100, 1e-6, 0.25)):
                g = h5.create_group(f"step_{step:012d}")
                g.attrs["step"], g.attrs["time"] = step, time
                g["id"] = np.array([3, 1, 2], dtype=np.int64)
                g["type"] = np.array([1, 1, 2], dtype=np.int64)
                g["x0"] = self.x0
                g["x"] = self.x0 + step * 1e-9
                g["damage"] = np.full(3, dmg)
                g["c_fld[1]"] = np.arange(3.0) * step
        from pdem import snapshots
        self.s = snapshots

    def tearDown(self):
        self.tmp.cleanup()

    def test_read_one(self):
        last = self.s.read_snapshot(self.file)
        self.assertEqual((last["name"], last["step"], last["time"]), ("step_000000000200", 200, 2e-6))
        self.assertEqual(last["file"], str(self.file))
        self.assertEqual(last["id"].tolist(), [3, 1, 2])
        self.assertEqual(last["damage"].tolist(), [0.5] * 3)
        self.assertTrue(np.array_equal(last["x"], self.x0 + 200 * 1e-9))
        self.assertEqual(self.s.read_snapshot(self.file, "first")["step"], 0)
        for step in (100, "100", "step_000000000100"):
            self.assertEqual(self.s.read_snapshot(self.file, step)["damage"][0], 0.25)
        fld = self.s.read_snapshot(self.file, 100, ("c_fld[1]",))
        self.assertEqual(fld["c_fld[1]"].tolist(), [0.0, 100.0, 200.0])
        self.assertNotIn("x0", fld)

    def test_select_and_iterate(self):
        self.assertEqual([s["step"] for s in self.s.iter_snapshots(self.file)], [0, 100, 200])
        self.assertEqual([s["step"] for s in self.s.read_snapshots(self.file, "200,0,200")], [0, 200])
        self.assertEqual([s["step"] for s in self.s.read_snapshots(self.file, [100])], [100])
        self.assertEqual(self.s.snapshot_times(self.file),
                         [("step_000000000000", 0.0), ("step_000000000100", 1e-6), ("step_000000000200", 2e-6)])

    def test_errors(self):
        with self.assertRaisesRegex(ValueError, r"no snapshot step_000000000007 \(it has step_000000000000 \.\.\. "
                                                r"step_000000000200\)"):
            self.s.read_snapshot(self.file, 7)
        with self.assertRaisesRegex(ValueError, r"step_000000000200 has no dataset 'u' \(it has: c_fld\[1\], damage"):
            self.s.read_snapshot(self.file, "last", ("x0", "u"))
        empty = Path(self.tmp.name) / "empty.h5"
        h5py.File(empty, "w").close()
        with self.assertRaisesRegex(ValueError, "empty.h5: no snapshots"):
            self.s.read_snapshot(empty)

    def test_writer_round_trip(self):
        path = Path(self.tmp.name) / "w.h5"
        self.s.write_snapshot(path, 5, 5e-8, self.x0, [0.1, 0.2, 0.3], x=self.x0 + 1e-6, c_m=np.ones(3))
        snap = self.s.read_snapshot(path, 5, ("id", "type", "x0", "x", "u", "v", "damage", "c_m"))
        self.assertEqual(snap["id"].tolist(), [1, 2, 3])
        self.assertEqual(snap["type"].tolist(), [1, 1, 1])
        self.assertTrue(np.allclose(snap["u"], 1e-6, rtol=0, atol=1e-18))
        self.assertEqual(snap["v"].tolist(), [[0.0] * 3] * 3)
        self.assertEqual(snap["damage"].tolist(), [0.1, 0.2, 0.3])
        self.assertEqual((snap["step"], snap["time"]), (5, 5e-8))

    def test_brittle_pick_snapshot(self):
        run = Path(self.tmp.name)
        series = run / "brittle_cylinder.h5"
        final = run / "brittle_cylinder_final.h5"
        for k in range(6):
            self.s.write_snapshot(series, 100 * k, k * 1e-6, self.x0, np.zeros(3))
        self.s.write_snapshot(final, 520, 5.2e-6, self.x0, np.zeros(3))
        # E, rho and sizes for a reflection time of exactly 2 us: c_P = sqrt(E 0.75 / (0.625 rho)) = 5000 m/s.
        p = {"E": 2.5e10 / 1.2, "rho": 1000.0, "thick": 0.005, "diam": 0.02}
        self.assertAlmostEqual(cases.brittle_reflection_time(p), 2e-6, delta=1e-18)
        self.assertEqual(cases.brittle_pick_snapshot(run, p, None, True, 0.8), (final, "last", "the last state"))
        f, step, rule = cases.brittle_pick_snapshot(run, p, None, False, 1.3)      # 2.6 us
        self.assertEqual((f, step), (series, "000000000200"))
        self.assertIn("1.3 x t_refl = 2.60 us", rule)
        self.assertEqual(cases.brittle_pick_snapshot(run, p, None, False, 3.0)[:2], (final, "last"))   # 6 us
        self.assertEqual(cases.brittle_pick_snapshot(run, p, 3.4e-6, False, 0.8)[:2], (series, "000000000300"))


@unittest.skipIf(np is None, "needs numpy")
class Lattice(unittest.TestCase):
    def setUp(self):
        from pdem import lattice
        self.lat = lattice

    @staticmethod
    def grid(nx, ny, nz, dx, origin=(0.0, 0.0, 0.0)):
        i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
        return np.column_stack([i.ravel(), j.ravel(), k.ravel()]) * dx + np.asarray(origin)

    def test_spacing(self):
        dx = 7.5e-4
        x0 = self.grid(6, 5, 4, dx, origin=(-0.0123, 0.004, 0.02))
        self.assertAlmostEqual(self.lat.lattice_spacing(x0), dx, delta=1e-15)
        # A sphere centred half a spacing off the lattice in x and y, above the body: not the spacing.
        sphere = [[x0[:, 0].max() + 0.5 * dx, 0.004 + 0.5 * dx, 0.02 + 4 * dx + 0.01]]
        self.assertAlmostEqual(self.lat.lattice_spacing(np.vstack([x0, sphere])), dx, delta=1e-15)
        # One z layer: the spacing from x and y.
        self.assertAlmostEqual(self.lat.lattice_spacing(self.grid(3, 4, 1, 2e-3)), 2e-3, delta=1e-15)
        with self.assertRaises(ValueError):
            self.lat.lattice_spacing(np.array([[1.0, 2.0, 3.0]]))

    def test_layers_and_indices(self):
        x0 = self.grid(4, 3, 2, 1e-3, origin=(0.5e-3, 0.0, 0.0))
        self.assertTrue(np.allclose(self.lat.layers(x0[:, 0]), [0.5e-3, 1.5e-3, 2.5e-3, 3.5e-3], rtol=0, atol=1e-15))
        self.assertAlmostEqual(self.lat.nearest_layer(x0[:, 0], 2.1e-3), 2.5e-3, delta=1e-15)
        ijk = self.lat.lattice_indices(x0, 1e-3)
        self.assertEqual(ijk.min(axis=0).tolist(), [0, 0, 0])
        self.assertEqual(ijk.max(axis=0).tolist(), [3, 2, 1])

    def test_flood_fill(self):
        # A 9 x 5 x 3 block; marked: blob A (x 0-1), a corner-only touching cell at (2, 2, 2) of A's
        # corner (1, 1, 1), and blob B (x 5-8) separated from both by empty planes x = 3, 4.
        ijk = self.grid(9, 5, 3, 1).astype(np.int64)
        i, j, k = ijk.T
        a = (i <= 1) & (j <= 1) & (k <= 1)
        corner = (i == 2) & (j == 2) & (k == 2)
        b = (i >= 5) & (j >= 3)
        mask = a | corner | b
        seed_a = (i == 0) & (j == 0) & (k == 0)
        got = self.lat.connected_to_seed(ijk, mask, seed_a)
        self.assertEqual(got.tolist(), (a | corner).tolist())
        seed_b = (i == 8) & (j == 4) & (k == 0)
        self.assertEqual(self.lat.connected_to_seed(ijk, mask, seed_b).tolist(), b.tolist())
        self.assertEqual(self.lat.connected_to_seed(ijk, mask, seed_a | seed_b).tolist(), mask.tolist())
        # A seed outside the mask grows nothing; a cell two steps away is not a neighbour.
        self.assertFalse(self.lat.connected_to_seed(ijk, mask, (i == 4) & (j == 0) & (k == 0)).any())
        gap = a | ((i == 3) & (j == 0) & (k == 0))
        self.assertEqual(self.lat.connected_to_seed(ijk, gap, seed_a).sum(), a.sum())


if __name__ == "__main__":
    unittest.main()
