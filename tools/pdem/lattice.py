"""The simple cubic lattice of PD points (lattice sc dx): spacing, layers, lattice indices and
the 26-neighbour flood fill that groups damaged points into connected zones. Needs numpy.
"""
import numpy as np

# Coordinates that agree to 12 decimals (1e-12 m in SI) are one lattice layer: far below any
# spacing, far above the round-off of positions LAMMPS computes as index x spacing.
DECIMALS = 12


def layers(values):
    """The distinct lattice coordinates among `values` (one axis), sorted."""
    return np.unique(np.round(np.asarray(values, dtype=float), DECIMALS))


def lattice_spacing(x0):
    """Spacing of the simple cubic lattice of the reference positions x0 (N x 3): the smallest gap
    between adjacent z layers, or, where all points lie in one z layer, between adjacent x or y
    coordinates.

    z first: on the lattice every axis has the same spacing, but a point off the lattice in x
    or y (a DEM sphere aimed between lattice points, in a file written for group all) would
    shorten the smallest gap over all three axes, while such a sphere sits at least its radius
    above the body in z. x and y serve a file of a single z layer (a thin or thresholded one).
    """
    x0 = np.asarray(x0, dtype=float)
    for axes in ((2,), (0, 1)):
        gaps = [np.diff(v).min() for v in (layers(x0[:, a]) for a in axes) if len(v) > 1]
        if gaps:
            return float(min(gaps))
    raise ValueError("cannot infer the lattice spacing from fewer than two distinct coordinates; give --spacing")


def nearest_layer(values, target):
    """The lattice coordinate among `values` nearest `target` (e.g. the section plane through
    an axis: a target between two layers would catch neither in a one-spacing slab)."""
    lay = layers(values)
    return float(lay[np.argmin(np.abs(lay - target))])


def lattice_indices(x0, dx):
    """Integer lattice indices (N x 3) of the points, counted from the lowest corner."""
    x0 = np.asarray(x0, dtype=float)
    return np.rint((x0 - x0.min(axis=0)) / dx).astype(np.int64)


def connected_to_seed(ijk, mask, seed):
    """Boolean array: the points of `mask` joined to a point of `seed & mask` by steps between
    26-neighbours (cells that share a face, an edge or a corner) that stay inside `mask`.
    ijk: lattice indices (lattice_indices)."""
    ijk = np.asarray(ijk, dtype=np.int64)
    mask = np.asarray(mask, dtype=bool)
    seed = np.asarray(seed, dtype=bool) & mask
    if not seed.any():
        return np.zeros(len(ijk), dtype=bool)
    idx = ijk - ijk.min(axis=0) + 1                 # one empty cell of padding on each side
    shape = tuple(idx.max(axis=0) + 2)
    allowed = np.zeros(shape, dtype=bool)
    allowed[tuple(idx[mask].T)] = True
    reach = np.zeros(shape, dtype=bool)
    reach[tuple(idx[seed].T)] = True
    while True:
        # One 3x3x3 dilation, axis by axis: the 26-neighbourhood is the product of three 3-cells.
        grown = reach
        for axis in range(3):
            lo, hi = [slice(None)] * 3, [slice(None)] * 3
            lo[axis], hi[axis] = slice(0, -1), slice(1, None)
            shifted = grown.copy()
            shifted[tuple(lo)] |= grown[tuple(hi)]
            shifted[tuple(hi)] |= grown[tuple(lo)]
            grown = shifted
        grown &= allowed
        if np.array_equal(grown, reach):
            break
        reach = grown
    return reach[tuple(idx.T)] & mask
