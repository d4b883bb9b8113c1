"""Measurements of example decks that more than one script needs: the examples' compare.py and
the studies in tools/ (accuracy_cost.py) read the same quantities from the same runs.
Standard library only at import; the snapshot readers import h5py when called.
"""
import math
from pathlib import Path

from .logs import Log
from .snapshots import snapshot_times

# ---- examples/normal-impact (the paper's case 1, Table 1) -----------------------------------

NORMAL_IMPACT_TOUCH_GAP = 1e-6    # in.normal_impact places the sphere this far (m) above its first touch


def normal_impact_rows(log):
    """Rows (time, z_ball, vz_ball, fz_ball, plate_min_dz) of the log's last thermo table."""
    table = Log.read(log).last_table()
    return [r[1:6] for r in table.rows] if table else []


def normal_impact_table1(rows):
    """Table 1's quantities from the rows of normal_impact_rows (a dict; ValueError without contact)."""
    contact = [k for k, r in enumerate(rows) if r[3] > 0.0]
    if not contact:
        raise ValueError("the sphere never touched the plate (no contact force in the log)")
    first, last = contact[0], contact[-1]
    # The deck starts the sphere 1 um above the height where it touches the plate: the touching
    # height is known exactly, whatever the thermo interval (a sampled one would be late by up to
    # one interval's travel, ~4% of the penetration at 1 us).
    z_touch = rows[0][1] - NORMAL_IMPACT_TOUCH_GAP
    during = rows[first:last + 1]
    return {
        "impactor_max_displacement_mm": (z_touch - min(r[1] for r in during)) * 1e3,
        "impactor_rebound_velocity_m_s": rows[-1][2] if last < len(rows) - 1 else max(r[2] for r in rows),
        "max_contact_force_kN": max(r[3] for r in during) / 1e3,
        "plate_max_displacement_mm": -min(r[4] for r in during) * 1e3,
        "contact_time_us": (rows[last][0] - rows[first][0]) * 1e6,
        "ended": last < len(rows) - 1,
    }


# ---- examples/brittle-cylinder (the paper's case 3) -----------------------------------------

def brittle_parameters(log):
    """The run parameters in.brittle_cylinder prints ('brittle-cylinder: speed ... dx ...')."""
    p = Log.read(log).tagged("brittle-cylinder:")
    if p is None:
        raise ValueError(f"{log} has no 'brittle-cylinder:' line (not a log of in.brittle_cylinder?)")
    return p


def brittle_reflection_time(p):
    """Earliest return of a P wave reflected by the far face or the side to the impact point."""
    c_p = math.sqrt(p["E"] * 0.75 / (1.25 * 0.5 * p["rho"]))    # nu = 1/4 (bond-based PD)
    return min(2.0 * p["thick"], p["diam"]) / c_p


def brittle_pick_snapshot(run, p, time, last, factor):
    """(file, step label, rule) of the state to measure in a run folder: the last state (`last`),
    the snapshot nearest `time`, or by default the last snapshot at or before `factor` x the
    reflection time (published.json 'measure_at')."""
    run = Path(run)
    final = run / "brittle_cylinder_final.h5"
    series = run / "brittle_cylinder.h5"
    if last:
        return (final if final.exists() else series), "last", "the last state"
    limit = time if time is not None else factor * brittle_reflection_time(p)
    named = snapshot_times(series)
    if time is not None:
        k = min(range(len(named)), key=lambda i: abs(named[i][1] - time))
        return series, named[k][0][5:], f"nearest to t = {time * 1e6:g} us"
    rule = f"last snapshot at or before {factor:g} x t_refl = {limit * 1e6:.2f} us"
    if final.exists() and max(t for _, t in snapshot_times(final)) <= limit:
        return final, "last", rule
    before = [k for k, (_, t) in enumerate(named) if t <= limit * (1 + 1e-9)]
    return series, named[before[-1] if before else 0][0][5:], rule
