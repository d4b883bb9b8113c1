"""Deck text shared by the benchmark scripts (tools/bench_contact.py, tools/bench_suite.py).
Standard library only."""


def pd_block_and_sphere(box, block, point_mass, sphere, diameter):
    """The start of a deck: a PD block of simple cubic lattice points (lattice sc 1 mm, type 1,
    contact radius dx/2, volume dx^3, mass `point_mass`) in region `block`, and one steel sphere
    (type 2) of `diameter` at `sphere` ("x y z", m), in a box `box` (regions in lattice units).
    Values are given as the deck should print them."""
    return f"""
units si
atom_style hybrid sphere peri
atom_modify map array
boundary s s s
comm_modify vel yes
neighbor 0.0001 multi
lattice sc 0.001
region box block {box}
region target block {block}
create_box 2 box
# size-aware binning: PD points and the sphere in separate collections
neigh_modify collection/type 2 1 2
create_atoms 1 region target
set type 1 diameter 0.001
set type 1 volume 1e-9
set type 1 mass {point_mass}
create_atoms 2 single {sphere} units box
set type 2 diameter {diameter}
set type 2 density 7833
set type 2 volume 1.0
"""
