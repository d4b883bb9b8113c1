"""The HDF5 files of fix pdem/damage (doc/fix_pdem_damage.md): one group per snapshot,
/step_000000000100 (12-digit step), with attributes step and time and datasets id, type, x0, x,
u, v, damage, mass, volume and the deck's fields (e.g. c_fld[1]). h5py is imported by the
functions that open files.

A snapshot is read as a dict: the asked datasets as numpy arrays, plus step (int), time (float),
name (the group's name) and file (the path as given).
"""
DATASETS = ("id", "type", "x0", "x", "damage")


def step_name(step):
    """The group name of a step: 100 or '100' -> 'step_000000000100'; a group name is kept."""
    step = str(step).strip()
    return step if step.startswith("step_") else f"step_{int(step):012d}"


def snapshot_names(h5):
    """The snapshot groups of an open file, in step order."""
    return sorted(n for n in h5 if n.startswith("step_"))


def select_names(names, steps, path=""):
    """The names chosen from `names` by `steps`: 'last' (or None), 'first', 'all', a step, a
    comma-separated list of steps, or a list of them (sorted, without repeats). ValueError when
    the file has no snapshots or lacks a chosen one."""
    if not names:
        raise ValueError(f"{path}: no snapshots")
    if steps is None or steps == "last":
        return names[-1:]
    if steps == "first":
        return names[:1]
    if steps == "all":
        return list(names)
    if isinstance(steps, (int, str)):
        steps = str(steps).split(",")
    wanted = sorted({step_name(s) for s in steps})
    missing = [w for w in wanted if w not in set(names)]
    if missing:
        raise ValueError(f"{path}: no snapshot {', '.join(missing)} (it has {names[0]} ... {names[-1]})")
    return wanted


def _read(h5, name, datasets, path):
    g = h5[name]
    for key in datasets:
        if key not in g:
            raise ValueError(f"{path}: {name} has no dataset '{key}' (it has: {', '.join(sorted(g))})")
    snap = {key: g[key][()] for key in datasets}
    snap.update(step=int(g.attrs["step"]), time=float(g.attrs["time"]), name=name, file=str(path))
    return snap


def iter_snapshots(path, steps="all", datasets=DATASETS):
    """The chosen snapshots one at a time (a long file need not fit in memory at once)."""
    import h5py
    with h5py.File(path, "r") as h5:
        for name in select_names(snapshot_names(h5), steps, path):
            yield _read(h5, name, datasets, path)


def read_snapshots(path, steps="all", datasets=DATASETS):
    return list(iter_snapshots(path, steps, datasets))


def read_snapshot(path, step="last", datasets=DATASETS):
    """One snapshot: step 'last' (default), 'first', or a step number."""
    if step == "all" or "," in str(step):
        raise ValueError(f"{path}: one snapshot wanted, not '{step}'")
    return read_snapshots(path, step, datasets)[0]


def snapshot_times(path):
    """(name, time) of every snapshot of the file, in step order."""
    import h5py
    with h5py.File(path, "r") as h5:
        return [(n, float(h5[n].attrs["time"])) for n in snapshot_names(h5)]


def write_snapshot(path, step, time, x0, damage, **datasets):
    """Append one snapshot in fix pdem/damage's layout (for synthetic files): id 1..N, type 1,
    x = x0, u = x - x0 and v = 0 unless given; further datasets (fields) as named."""
    import h5py
    import numpy as np
    x0 = np.asarray(x0, dtype=float)
    n = len(x0)
    data = {"id": np.arange(1, n + 1, dtype=np.int64), "type": np.ones(n, dtype=np.int64), "x0": x0,
            "x": x0, "v": np.zeros_like(x0), "damage": np.asarray(damage, dtype=float)}
    data.update(datasets)
    data.setdefault("u", np.asarray(data["x"], dtype=float) - x0)
    with h5py.File(path, "a") as h5:
        g = h5.create_group(step_name(step))
        g.attrs["step"] = int(step)
        g.attrs["time"] = float(time)
        for key, value in data.items():
            g[key] = value
