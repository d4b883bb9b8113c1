#!/usr/bin/env python3
"""The XDMF sidecar of fix pdem/output opens in the readers users have: meshio's time-series
reader always (it is in tools/requirements.txt), and VTK's XDMF readers where the vtk module is
installed. Each reader must give, snapshot by snapshot, the times and the damage of the HDF5 file
itself (read with h5py), exactly: the sidecar only points into that file.

usage: xdmf_readers_check.py FILE.xmf
"""
import sys
from pathlib import Path

import h5py
import numpy as np


def from_hdf5(h5path):
    with h5py.File(h5path, "r") as f:
        names = sorted(k for k in f if k.startswith("step_"))
        return [(float(f[n].attrs["time"]), f[n]["damage"][()], f[n]["x"][()]) for n in names]


def check_meshio(xmf, truth):
    import meshio
    with meshio.xdmf.TimeSeriesReader(str(xmf)) as series:
        points, cells = series.read_points_cells()
        if series.num_steps != len(truth):
            return f"meshio: {series.num_steps} steps, the file has {len(truth)}"
        if not np.array_equal(points, truth[0][2]):
            return "meshio: the points differ from the first snapshot's x"
        if len(cells) != 1 or cells[0].type != "vertex" or len(cells[0].data) != len(points):
            return f"meshio: cells {[(c.type, len(c.data)) for c in cells]}, want one vertex per point"
        for k, (time, damage, _) in enumerate(truth):
            t, point_data, _ = series.read_data(k)
            if t != time or not np.array_equal(point_data["damage"], damage):
                return f"meshio: snapshot {k} has time {t} and other damage than the file ({time})"
    return None


def check_vtk(xmf, truth):
    try:
        import vtk
        from vtk.util.numpy_support import vtk_to_numpy
    except ImportError:
        print("vtk: not installed here, skipped")
        return None
    for reader_name in ("vtkXdmfReader", "vtkXdmf3Reader"):
        if not hasattr(vtk, reader_name):
            print(f"vtk: no {reader_name} in this build, skipped")
            continue
        reader = getattr(vtk, reader_name)()
        reader.SetFileName(str(xmf))
        reader.UpdateInformation()
        times = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
        if times is None or len(times) != len(truth):
            return f"{reader_name}: time steps {times}, want {len(truth)}"
        for (time, damage, _), t in zip(truth, times):
            reader.UpdateTimeStep(t)
            out = reader.GetOutputDataObject(0)
            grid = out if out.IsA("vtkDataSet") else out.GetBlock(0)
            got = vtk_to_numpy(grid.GetPointData().GetArray("damage"))
            if not np.array_equal(got, damage):
                return f"{reader_name}: damage at t = {t} differs from the file's"
        print(f"{reader_name}: {len(truth)} snapshots read, damage equal")
    return None


def main():
    xmf = Path(sys.argv[1])
    truth = from_hdf5(xmf.with_suffix(".h5"))
    if len(truth) < 2:
        sys.exit(f"xdmf_readers_check: {xmf} lists fewer than two snapshots")
    for check in (check_meshio, check_vtk):
        problem = check(xmf, truth)
        if problem:
            sys.exit(f"xdmf_readers_check: {problem}")
    print(f"xdmf_readers_check: {len(truth)} snapshots, meshio reads them as the HDF5 file holds them")


if __name__ == "__main__":
    main()
